// Files as the pipeline reads and writes them (docs/reliability.md): inputs read with a size bound
// checked before reading; outputs written only to regular files, through a temporary created with
// mkstemp in the destination's folder, fsynced and renamed over the target; and every path a
// command writes compared, as a file, with every path it reads. Errors come back as a Status of
// one line (failed where the system refuses, invalid where the path is no fit); nothing here
// prints.
#pragma once

#include <cstddef>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "tandemtune/core/status.hpp"

namespace tandemtune {

/// The most a file of each kind may hold (both front ends read with these bounds); larger ones are
/// refused before they are read [bytes].
inline constexpr std::size_t kScenarioBytes = std::size_t{1} << 20;
inline constexpr std::size_t kModelBytes = std::size_t{1} << 20;
inline constexpr std::size_t kTableBytes = std::size_t{64} << 20;
/// A kind of input file: its size limit and how messages name it. Both front ends read each kind
/// with these.
struct InputKind {
  std::size_t limit;
  const char* what;
};
inline constexpr InputKind kScenarioInput{kScenarioBytes, "a scenario"};
inline constexpr InputKind kModelInput{kModelBytes, "a model file"};
inline constexpr InputKind kTableInput{kTableBytes, "an adaptation table"};
inline constexpr InputKind kTargetInput{kTableBytes, "a target file"};
inline constexpr InputKind kSummaryInput{kModelBytes, "a validation summary"};
/// A PX4 ULog flight log (binary; PX4's own run to hundreds of MB) and the CSV mapping its fields.
inline constexpr std::size_t kULogBytes = std::size_t{512} << 20;
inline constexpr InputKind kULogInput{kULogBytes, "a ULog flight log"};
inline constexpr InputKind kULogMappingInput{kModelBytes, "a ULog mapping"};
/// The most memory a job may plan to use; larger jobs are refused up front [bytes].
inline constexpr double kMemoryLimitBytes = 2.0 * (1u << 30);

/// What a path names, so that two paths can be compared as files: the same device and inode when
/// both exist (hard links, symlinks and "./" spellings included), else the same canonical path.
struct FileIdentity {
  bool exists = false;
  unsigned long long device = 0;
  unsigned long long inode = 0;
  std::string canonical;  ///< absolute, symlinks resolved as far as they exist
  bool SameFileAs(const FileIdentity& other) const;
};
FileIdentity IdentifyFile(const std::string& path);

/// The kind of file system node at `path` as a phrase ("a regular file", "a folder", "a character
/// device", "a FIFO", "a socket", "a block device", "a symlink to a missing file"), following
/// symlinks; "" when nothing is there.
std::string NodeKind(const std::string& path);

/// Reads the file at `path`, at most `limit` bytes. A regular file larger than `limit` is refused
/// from its size before a byte is read; any other readable node (a pipe, a character device) is
/// read up to limit + 1 bytes. `what` names the kind of file in the message ("a scenario").
/// Ok and sets *text, or what is wrong, without the path: failed with the system's complaint
/// ("cannot read: No such file or directory"), invalid for a file that is no input ("is a folder,
/// not a file", "is larger than 1 MiB, the limit for a scenario").
Status ReadFileBounded(const std::string& path, std::size_t limit, std::string_view what,
                       std::string* text);

/// An output written atomically. Open creates `.<name>.tandemtune-<pid>-XXXXXX` with mkstemp
/// (O_EXCL: a planted symlink is never followed) in the destination's folder, after removing the
/// stale temporaries of the same output left by processes that no longer run; Commit fsyncs it,
/// renames it over the destination and fsyncs the folder. The destination must be a regular file
/// or not exist; a symlink to a regular file is followed (its target is replaced, the link kept).
/// Destroyed before Commit, it removes the temporary. Every call returns ok, or one line naming the
/// path and the reason: invalid for a destination that is no regular file (or an empty path),
/// failed for what the system refuses.
class AtomicFileWriter {
 public:
  AtomicFileWriter() = default;
  ~AtomicFileWriter();
  AtomicFileWriter(const AtomicFileWriter&) = delete;
  AtomicFileWriter& operator=(const AtomicFileWriter&) = delete;

  Status Open(const std::string& path);
  Status Write(std::string_view bytes);
  /// Empties the temporary, to write it again from its start.
  Status Rewind();
  Status Commit();
  const std::string& temporary() const { return temporary_; }

 private:
  void Discard();
  int fd_ = -1;
  std::string path_, target_, temporary_;
};

/// Open, Write(content), Commit in one call.
Status WriteFileAtomic(const std::string& path, std::string_view content);

/// Several outputs, all or none as far as a file system allows: every temporary is opened and
/// written before the first is renamed, so a path that cannot be written leaves every destination
/// as it was. Each entry is (path, content); ok or the first problem, as AtomicFileWriter's.
Status WriteFilesAtomic(const std::vector<std::pair<std::string, std::string>>& files);

/// The stale temporaries `path`'s writers left behind (processes that no longer run), removed; the
/// number removed. Called by AtomicFileWriter::Open.
std::size_t RemoveStaleTemporaries(const std::string& path);

/// The inputs a command reads and the outputs it writes, all checked together before any work:
/// each output must have a non-empty path, an existing writable folder, be a regular file or not
/// exist yet (a symlink to a regular file counts as its target), and be neither an input nor
/// another output, compared as files. `label` names the flag in messages ("--out"); `note` says how
/// a derived path came about ("the checkpoint of --out").
class IoPlan {
 public:
  void AddInput(std::string label, std::string path);
  void AddOutput(std::string label, std::string path, std::string note = "");
  /// Ok, or invalid with the first problem as one line: "--out: /dev/null is a character device,
  /// not a regular file; outputs are written only to regular files".
  Status Check() const;

 private:
  struct Entry {
    std::string label, path, note;
  };
  std::vector<Entry> inputs_, outputs_;
};

/// The folder a command writes into, named by the field `out`: invalid when its path is empty or
/// names something other than a folder; when the folder exists, each of `files` in it is added to
/// `plan` as an output (so that none is an input or another output).
Status PlanOutputFolder(const std::string& dir, const std::vector<std::string>& files,
                        IoPlan* plan);

/// A folder created (with its parents) once every check has passed. Unless Keep() is called, the
/// folders Create made are removed again (when still empty) when it is destroyed, so that refused
/// or interrupted work leaves nothing behind.
class OutputFolder {
 public:
  OutputFolder() = default;
  ~OutputFolder();
  OutputFolder(const OutputFolder&) = delete;
  OutputFolder& operator=(const OutputFolder&) = delete;
  /// Invalid (field out) when the folder cannot be created or is not writable.
  Status Create(const std::string& dir);
  void Keep() { keep_ = true; }

 private:
  std::vector<std::string> created_;  ///< innermost first
  bool keep_ = false;
};

}  // namespace tandemtune
