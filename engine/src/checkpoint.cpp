#include "tandemtune/engine/checkpoint.hpp"

#include <fcntl.h>
#include <fmt/format.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>

#include "tandemtune/core/internal/hash.hpp"
#include "tandemtune/core/text.hpp"
#include "tandemtune/engine/file_io.hpp"

namespace tandemtune {
namespace {

constexpr std::string_view kHeaderPrefix = "tandemtune checkpoint ";

// splitmix64's finaliser: every input bit reaches every output bit.
std::uint64_t Mix(std::uint64_t z) {
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
  return z ^ (z >> 31);
}

}  // namespace

std::string RecordChecksum(std::string_view key, std::string_view record) {
  return fmt::format("{:016x}", Mix(Fnv1a(record, Fnv1a("\n", Fnv1a(key)))));
}

bool IsCheckpointHeader(std::string_view first_line) {
  return first_line.starts_with(kHeaderPrefix);
}

std::string CheckpointHeader(std::string_view key) {
  return fmt::format("{}v2 key={}", kHeaderPrefix, key);
}

ParsedCheckpoint ParseCheckpoint(std::string_view all, std::string_view key) {
  ParsedCheckpoint parsed;
  const std::size_t end = all.find('\n');
  const std::string_view first = all.substr(0, end);
  if (!IsCheckpointHeader(first)) return parsed;
  if (first != CheckpointHeader(key)) {
    parsed.kind = ParsedCheckpoint::Kind::kOtherRun;
    return parsed;
  }
  parsed.kind = ParsedCheckpoint::Kind::kOurs;
  std::size_t line = 1;
  // A last line without its newline was torn by a kill while it was written: not a record.
  for (std::size_t start = end + 1, stop;
       end != std::string_view::npos && (stop = all.find('\n', start)) != std::string_view::npos;
       start = stop + 1) {
    ++line;
    const std::string_view text = all.substr(start, stop - start);
    const std::size_t hash = text.rfind(" #");
    if (hash != std::string_view::npos && text.size() - hash == 18 &&
        text.substr(hash + 2) == RecordChecksum(key, text.substr(0, hash))) {
      parsed.records.emplace_back(text.substr(0, hash));
    } else if (parsed.dropped++ == 0) {
      parsed.first_dropped_line = line;
    }
  }
  return parsed;
}

CheckpointFile::~CheckpointFile() {
  if (fd_ >= 0) ::close(fd_);
}

Status CheckpointFile::Open(const std::string& path, const std::string& key, bool fresh,
                            std::size_t max_bytes) {
  path_ = path;
  key_ = key;
  records_.clear();
  dropped_ = first_dropped_line_ = 0;
  const std::string header = CheckpointHeader(key);
  const std::string kind = NodeKind(path);
  if (!kind.empty()) {
    if (kind != "a regular file") {
      return Status::Invalid(
          fmt::format("{}: is {}, not a checkpoint; move it away or choose another output",
                      EchoPath(path), kind));
    }
    std::string all;
    if (Status problem = ReadFileBounded(path, max_bytes, "this command's checkpoint", &all);
        !problem.ok()) {
      return problem.WithContext(EchoPath(path));
    }
    ParsedCheckpoint parsed = ParseCheckpoint(all, key);
    switch (parsed.kind) {
      case ParsedCheckpoint::Kind::kNotACheckpoint:
        return Status::Invalid(fmt::format(
            "{}: exists and is not a tandemtune checkpoint; move it away or choose another output",
            EchoPath(path)));
      case ParsedCheckpoint::Kind::kOtherRun:
        if (!fresh) {
          return Status::Invalid(fmt::format(
              "{}: a checkpoint of another run (other scenario, grid, options or version); rerun "
              "with {} to discard it",
              EchoPath(path), Field("fresh")));
        }
        break;
      case ParsedCheckpoint::Kind::kOurs:
        if (fresh) break;  // --fresh starts afresh from a checkpoint of this run too
        records_ = std::move(parsed.records);
        dropped_ = parsed.dropped;
        first_dropped_line_ = parsed.first_dropped_line;
        break;
    }
  }
  std::string content = header + "\n";
  for (const std::string& r : records_) {
    content += fmt::format("{} #{}\n", r, RecordChecksum(key, r));
  }
  if (Status problem = WriteFileAtomic(path, content); !problem.ok()) return problem;
  fd_ = ::open(path.c_str(), O_WRONLY | O_APPEND | O_NOFOLLOW | O_CLOEXEC);
  if (fd_ < 0)
    return Status::Failed(
        fmt::format("{}: cannot append: {}", EchoPath(path), std::strerror(errno)));
  return {};
}

Status CheckpointFile::Append(std::string_view record) {
  if (fd_ < 0) return {};
  std::string line = fmt::format("{} #{}\n", record, RecordChecksum(key_, record));
  std::string_view rest = line;
  while (!rest.empty()) {
    const ssize_t n = ::write(fd_, rest.data(), rest.size());
    if (n < 0) {
      if (errno == EINTR) continue;
      return Status::Failed(
          fmt::format("{}: cannot append: {}", Echo(path_), std::strerror(errno)));
    }
    rest.remove_prefix(static_cast<std::size_t>(n));
  }
  return {};
}

void CheckpointFile::Remove() {
  if (fd_ >= 0) ::close(fd_);
  fd_ = -1;
  ::unlink(path_.c_str());
}

}  // namespace tandemtune
