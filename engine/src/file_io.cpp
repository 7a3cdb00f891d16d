#include "tandemtune/engine/file_io.hpp"

#include <dirent.h>
#include <fcntl.h>
#include <fmt/format.h>
#include <signal.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <charconv>
#include <cstring>
#include <filesystem>
#include <memory>

#include "tandemtune/core/text.hpp"

namespace tandemtune {
namespace fs = std::filesystem;
namespace {

std::string Errno(int error) {
  return std::strerror(error);
}

std::string KindOf(mode_t mode) {
  if (S_ISREG(mode)) return "a regular file";
  if (S_ISDIR(mode)) return "a folder";
  if (S_ISCHR(mode)) return "a character device";
  if (S_ISBLK(mode)) return "a block device";
  if (S_ISFIFO(mode)) return "a FIFO";
  if (S_ISSOCK(mode)) return "a socket";
  return "not a regular file";
}

std::string SizeText(std::size_t bytes) {
  if (bytes >= (1u << 20) && bytes % (1u << 20) == 0) return fmt::format("{} MiB", bytes >> 20);
  if (bytes >= (1u << 10) && bytes % (1u << 10) == 0) return fmt::format("{} KiB", bytes >> 10);
  return fmt::format("{} bytes", bytes);
}

// The folder and the file name of a path ("." for a bare name).
std::pair<std::string, std::string> Split(const std::string& path) {
  const fs::path p(path);
  return {p.has_parent_path() ? p.parent_path().string() : std::string("."), p.filename().string()};
}

// The file an output path writes: the path itself, or a symlink's target when that is a regular
// file. Ok and *target, or why the path cannot be an output (invalid; failed when it cannot be
// inspected).
Status ResolveOutput(const std::string& path, std::string* target) {
  struct stat link {};
  if (::lstat(path.c_str(), &link) != 0) {
    if (errno == ENOENT) {
      *target = path;
      return {};
    }
    return Status::Failed(fmt::format("cannot inspect: {}", Errno(errno)));
  }
  if (S_ISLNK(link.st_mode)) {
    struct stat st {};
    if (::stat(path.c_str(), &st) != 0) return Status::Invalid("is a symlink to a missing file");
    if (!S_ISREG(st.st_mode)) {
      return Status::Invalid(
          fmt::format("is a symlink to {}, not a regular file; outputs are written only to "
                      "regular files",
                      KindOf(st.st_mode)));
    }
    std::error_code ec;
    const fs::path resolved = fs::canonical(path, ec);
    if (ec) return Status::Failed(fmt::format("cannot resolve the symlink: {}", ec.message()));
    *target = resolved.string();
    return {};
  }
  if (S_ISDIR(link.st_mode)) return Status::Invalid("is a folder, not a file");
  if (!S_ISREG(link.st_mode)) {
    return Status::Invalid(
        fmt::format("is {}, not a regular file; outputs are written only to regular files",
                    KindOf(link.st_mode)));
  }
  *target = path;
  return {};
}

bool ProcessIsGone(long pid) {
  return pid > 0 && ::kill(static_cast<pid_t>(pid), 0) != 0 && errno == ESRCH;
}

}  // namespace

bool FileIdentity::SameFileAs(const FileIdentity& other) const {
  if (exists && other.exists) return device == other.device && inode == other.inode;
  return canonical == other.canonical;
}

FileIdentity IdentifyFile(const std::string& path) {
  FileIdentity id;
  struct stat st {};
  if (::stat(path.c_str(), &st) == 0) {
    id.exists = true;
    id.device = st.st_dev;
    id.inode = st.st_ino;
  }
  std::error_code ec;
  const fs::path canonical = fs::weakly_canonical(fs::absolute(path, ec), ec);
  id.canonical = ec ? path : canonical.string();
  return id;
}

std::string NodeKind(const std::string& path) {
  struct stat link {};
  if (::lstat(path.c_str(), &link) != 0) return {};
  struct stat st {};
  if (S_ISLNK(link.st_mode) && ::stat(path.c_str(), &st) != 0) return "a symlink to a missing file";
  if (!S_ISLNK(link.st_mode)) st = link;
  return KindOf(st.st_mode);
}

Status ReadFileBounded(const std::string& path, std::size_t limit, std::string_view what,
                       std::string* text) {
  const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC | O_NOCTTY);
  if (fd < 0) return Status::Failed(fmt::format("cannot read: {}", Errno(errno)));
  struct Closer {
    int fd;
    ~Closer() { ::close(fd); }
  } closer{fd};
  struct stat st {};
  if (::fstat(fd, &st) != 0) return Status::Failed(fmt::format("cannot read: {}", Errno(errno)));
  if (S_ISDIR(st.st_mode)) return Status::Invalid("is a folder, not a file");
  const Status too_large =
      Status::Invalid(fmt::format("is larger than {}, the limit for {}", SizeText(limit), what));
  if (S_ISREG(st.st_mode) && static_cast<unsigned long long>(st.st_size) > limit) return too_large;
  std::string out;
  const std::size_t expected =
      S_ISREG(st.st_mode) ? static_cast<std::size_t>(st.st_size) : std::size_t{64} << 10;
  out.resize(std::min(limit, expected) + 1);
  std::size_t used = 0;
  while (true) {
    if (used == out.size()) {
      if (used > limit) break;
      out.resize(std::min(limit + 1, 2 * out.size()));
    }
    const ssize_t n = ::read(fd, out.data() + used, out.size() - used);
    if (n < 0) {
      if (errno == EINTR) continue;
      return Status::Failed(fmt::format("cannot read: {}", Errno(errno)));
    }
    if (n == 0) break;
    used += static_cast<std::size_t>(n);
  }
  if (used > limit) return too_large;
  out.resize(used);
  *text = std::move(out);
  return {};
}

std::size_t RemoveStaleTemporaries(const std::string& path) {
  const auto [folder, name] = Split(path);
  const std::string prefix = "." + name + ".tandemtune-";
  DIR* dir = ::opendir(folder.c_str());
  if (dir == nullptr) return 0;
  std::size_t removed = 0;
  while (const dirent* entry = ::readdir(dir)) {
    const std::string_view entry_name(entry->d_name);
    if (!entry_name.starts_with(prefix)) continue;
    // ".<name>.tandemtune-<pid>-XXXXXX": the writer's process id, then mkstemp's six characters.
    const std::string_view rest = entry_name.substr(prefix.size());
    long pid = 0;
    const auto [end, ec] = std::from_chars(rest.data(), rest.data() + rest.size(), pid);
    if (ec != std::errc() || end == rest.data() + rest.size() || *end != '-' ||
        rest.data() + rest.size() - end != 7 || !ProcessIsGone(pid)) {
      continue;
    }
    const std::string stale = folder + "/" + std::string(entry_name);
    struct stat st {};
    if (::lstat(stale.c_str(), &st) == 0 && S_ISREG(st.st_mode) && ::unlink(stale.c_str()) == 0) {
      ++removed;
    }
  }
  ::closedir(dir);
  return removed;
}

AtomicFileWriter::~AtomicFileWriter() {
  Discard();
}

void AtomicFileWriter::Discard() {
  if (fd_ >= 0) ::close(fd_);
  fd_ = -1;
  if (!temporary_.empty()) ::unlink(temporary_.c_str());
  temporary_.clear();
}

Status AtomicFileWriter::Open(const std::string& path) {
  Discard();
  path_ = path;
  if (path.empty()) return Status::Invalid("empty path");
  if (Status problem = ResolveOutput(path, &target_); !problem.ok()) {
    return problem.WithContext(EchoPath(path));
  }
  RemoveStaleTemporaries(target_);
  const auto [folder, name] = Split(target_);
  std::string pattern = fmt::format("{}/.{}.tandemtune-{}-XXXXXX", folder, name, ::getpid());
  const int fd = ::mkstemp(pattern.data());
  if (fd < 0)
    return Status::Failed(
        fmt::format("{}: cannot create a temporary file: {}", EchoPath(path), Errno(errno)));
  fd_ = fd;
  temporary_ = pattern;
  // mkstemp creates 0600; a result file gets the usual 0666 less the umask.
  const mode_t mask = ::umask(0);
  ::umask(mask);
  ::fchmod(fd_, 0666 & ~mask);
  return {};
}

Status AtomicFileWriter::Write(std::string_view bytes) {
  if (fd_ < 0) return Status::Failed(fmt::format("{}: not open for writing", EchoPath(path_)));
  while (!bytes.empty()) {
    const ssize_t n = ::write(fd_, bytes.data(), bytes.size());
    if (n < 0) {
      if (errno == EINTR) continue;
      const int error = errno;
      Discard();
      return Status::Failed(fmt::format("{}: write failed: {}", EchoPath(path_), Errno(error)));
    }
    bytes.remove_prefix(static_cast<std::size_t>(n));
  }
  return {};
}

Status AtomicFileWriter::Rewind() {
  if (fd_ < 0) return Status::Failed(fmt::format("{}: not open for writing", EchoPath(path_)));
  if (::ftruncate(fd_, 0) != 0 || ::lseek(fd_, 0, SEEK_SET) != 0) {
    const int error = errno;
    Discard();
    return Status::Failed(fmt::format("{}: write failed: {}", EchoPath(path_), Errno(error)));
  }
  return {};
}

Status AtomicFileWriter::Commit() {
  if (fd_ < 0) return Status::Failed(fmt::format("{}: not open for writing", EchoPath(path_)));
  if (::fsync(fd_) != 0 || ::close(fd_) != 0) {
    const int error = errno;
    fd_ = -1;
    Discard();
    return Status::Failed(fmt::format("{}: write failed: {}", EchoPath(path_), Errno(error)));
  }
  fd_ = -1;
  // The destination may have changed since Open: never rename over anything but a regular file.
  std::string target;
  if (Status problem = ResolveOutput(path_, &target); !problem.ok() || target != target_) {
    Discard();
    return Status::Failed(
        fmt::format("{}: {}", EchoPath(path_),
                    problem.ok() ? "changed while it was being written" : problem.message()));
  }
  if (::rename(temporary_.c_str(), target_.c_str()) != 0) {
    const int error = errno;
    Discard();
    return Status::Failed(fmt::format("{}: cannot replace: {}", EchoPath(path_), Errno(error)));
  }
  temporary_.clear();
  const int dir = ::open(Split(target_).first.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
  if (dir >= 0) {
    ::fsync(dir);
    ::close(dir);
  }
  return {};
}

Status WriteFileAtomic(const std::string& path, std::string_view content) {
  AtomicFileWriter writer;
  Status problem = writer.Open(path);
  if (problem.ok()) problem = writer.Write(content);
  if (problem.ok()) problem = writer.Commit();
  return problem;
}

Status WriteFilesAtomic(const std::vector<std::pair<std::string, std::string>>& files) {
  std::vector<std::unique_ptr<AtomicFileWriter>> writers;
  for (const auto& [path, content] : files) {
    writers.push_back(std::make_unique<AtomicFileWriter>());
    Status problem = writers.back()->Open(path);
    if (problem.ok()) problem = writers.back()->Write(content);
    if (!problem.ok()) return problem;  // the writers remove their temporaries
  }
  for (const std::unique_ptr<AtomicFileWriter>& w : writers) {
    if (Status problem = w->Commit(); !problem.ok()) return problem;
  }
  return {};
}

void IoPlan::AddInput(std::string label, std::string path) {
  inputs_.push_back({std::move(label), std::move(path), {}});
}

void IoPlan::AddOutput(std::string label, std::string path, std::string note) {
  outputs_.push_back({std::move(label), std::move(path), std::move(note)});
}

Status IoPlan::Check() const {
  const auto named = [](const Entry& e) {
    return e.note.empty() ? EchoPath(e.path) : fmt::format("{} ({})", EchoPath(e.path), e.note);
  };
  std::vector<FileIdentity> inputs, outputs;
  for (const Entry& in : inputs_) inputs.push_back(IdentifyFile(in.path));
  for (std::size_t i = 0; i < outputs_.size(); ++i) {
    const Entry& out = outputs_[i];
    if (out.path.empty()) return Status::Invalid(fmt::format("{}: empty path", out.label));
    std::string target;
    if (Status problem = ResolveOutput(out.path, &target); !problem.ok()) {
      return Status::Invalid(fmt::format("{}: {} {}", out.label, named(out), problem.message()));
    }
    const std::string folder = Split(target).first;
    std::error_code ec;
    if (!fs::is_directory(folder, ec)) {
      return Status::Invalid(
          fmt::format("{}: folder {} does not exist", out.label, EchoPath(folder)));
    }
    if (::access(folder.c_str(), W_OK) != 0) {
      return Status::Invalid(
          fmt::format("{}: folder {} is not writable", out.label, EchoPath(folder)));
    }
    outputs.push_back(IdentifyFile(out.path));
    for (std::size_t j = 0; j < inputs_.size(); ++j) {
      if (outputs[i].SameFileAs(inputs[j])) {
        return Status::Invalid(fmt::format("{}: {} is also the input {}; choose another output",
                                           out.label, named(out), inputs_[j].label));
      }
    }
    for (std::size_t j = 0; j < i; ++j) {
      if (outputs[i].SameFileAs(outputs[j])) {
        return Status::Invalid(
            fmt::format("{}: {} is also the output {}", out.label, named(out),
                        outputs_[j].note.empty()
                            ? outputs_[j].label
                            : fmt::format("{} ({})", outputs_[j].label, outputs_[j].note)));
      }
    }
  }
  return {};
}

Status PlanOutputFolder(const std::string& dir, const std::vector<std::string>& files,
                        IoPlan* plan) {
  if (dir.empty()) return Status::InvalidField("out", "empty path");
  std::error_code ec;
  if (fs::exists(dir, ec) && !fs::is_directory(dir, ec)) {
    return Status::InvalidField("out", fmt::format("{} exists and is not a folder", EchoPath(dir)));
  }
  if (fs::is_directory(dir, ec)) {
    for (const std::string& name : files)
      plan->AddOutput(Field("out"), (fs::path(dir) / name).string());
  }
  return {};
}

Status OutputFolder::Create(const std::string& dir) {
  std::error_code ec;
  fs::path p = fs::absolute(dir, ec).lexically_normal();
  if (!p.has_filename()) p = p.parent_path();  // "dir/" names dir
  for (; !fs::exists(p, ec) && p != p.parent_path(); p = p.parent_path()) {
    created_.push_back(p.string());
  }
  fs::create_directories(dir, ec);
  Status status;
  if (ec) {
    status = Status::InvalidField("out",
                                  fmt::format("cannot create {}: {}", EchoPath(dir), ec.message()));
  } else if (::access(dir.c_str(), W_OK) != 0) {
    status = Status::InvalidField("out", fmt::format("{} is not writable", EchoPath(dir)));
  }
  if (!status.ok()) created_.clear();  // what could not be made is not undone
  return status;
}

OutputFolder::~OutputFolder() {
  if (keep_) return;
  std::error_code ec;
  for (const std::string& p : created_) fs::remove(p, ec);  // only if empty
}

}  // namespace tandemtune
