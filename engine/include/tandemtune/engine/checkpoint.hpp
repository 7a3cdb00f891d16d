// The checkpoint file beside a long command's output (`<out>.checkpoint`, docs/optimize.md): the
// line "tandemtune checkpoint v2 key=<key>", then one record a line, "<record> #<checksum>", where
// the checksum is a 64-bit hash of the key and the record's bytes. A record is evidence, not truth:
// one whose checksum fails (a torn last line, an edit) is dropped on reading and its work redone.
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include "tandemtune/core/status.hpp"

namespace tandemtune {

/// The checksum of one record under a run key: 16 hex digits.
std::string RecordChecksum(std::string_view key, std::string_view record);

/// True when `first_line` is the header of some tandemtune checkpoint (any version or key).
bool IsCheckpointHeader(std::string_view first_line);

/// The header line of a checkpoint of run `key`.
std::string CheckpointHeader(std::string_view key);

/// What a checkpoint's text holds for run `key`: the records whose checksums hold, in file order.
struct ParsedCheckpoint {
  enum class Kind { kOurs, kOtherRun, kNotACheckpoint };
  Kind kind = Kind::kNotACheckpoint;
  std::vector<std::string> records;
  std::size_t dropped = 0;  ///< lines whose checksum failed (a torn last line is not one)
  std::size_t first_dropped_line = 0;  ///< 1-based
};
ParsedCheckpoint ParseCheckpoint(std::string_view text, std::string_view key);

class CheckpointFile {
 public:
  CheckpointFile() = default;
  ~CheckpointFile();
  CheckpointFile(const CheckpointFile&) = delete;
  CheckpointFile& operator=(const CheckpointFile&) = delete;

  /// Opens `path` for run `key`. A checkpoint with the same key keeps its records whose checksums
  /// hold (none when `fresh`); one with another key is refused unless `fresh`; a file that is not
  /// recognisably a tandemtune checkpoint is always refused (`fresh` never deletes it). The file is
  /// rewritten atomically to hold exactly the records kept, then opened for appending (never
  /// through a symlink). At most `max_bytes` are read. Ok, or one line starting with the path:
  /// invalid for a file that is no checkpoint of this run, failed where the system refuses.
  Status Open(const std::string& path, const std::string& key, bool fresh, std::size_t max_bytes);

  const std::vector<std::string>& records() const { return records_; }
  /// How many lines were dropped for a failed checksum, and the first one's line number.
  std::size_t dropped() const { return dropped_; }
  std::size_t first_dropped_line() const { return first_dropped_line_; }

  /// Appends one record (no newline inside) with its checksum and flushes it to the file; ok, or
  /// failed with the system's complaint.
  Status Append(std::string_view record);
  /// Closes and deletes the file (after success).
  void Remove();
  const std::string& path() const { return path_; }

 private:
  std::string path_, key_;
  std::vector<std::string> records_;
  std::size_t dropped_ = 0, first_dropped_line_ = 0;
  int fd_ = -1;
};

}  // namespace tandemtune
