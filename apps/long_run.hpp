// What the long-running subcommands (sweep, table) share: grid flags, thread count, interruption
// (SIGINT, SIGTERM, and a deterministic fault hook for tests), progress on a terminal, checkpoints
// (SPEC §7) and the timing summary file.
#pragma once

#include <atomic>
#include <chrono>
#include <cstdint>
#include <cstdio>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "tandemtune/grid.hpp"

namespace tandemtune::cli {

/// SPEC §6's default grid.
inline constexpr const char* kDefaultMasses = "0:0.25:5";
inline constexpr const char* kDefaultGains = "40:5:210";

/// Parses one axis flag ("--masses", payload.mass, "0:0.25:5") into values, or InputError
/// "--masses: range step must be > 0 (got 0)".
std::vector<double> ParseAxisFlag(const std::string& flag, std::string_view key,
                                  const std::string& text);

/// --threads: "" → OpenMP's default; otherwise a whole number ≥ 1.
int ParseThreads(const std::optional<std::string>& text);

/// Set by SIGINT/SIGTERM, or by the fault hook TANDEMTUNE_FAULT_STOP_AFTER=N after N computed
/// points. The engine starts no new point once it is set. A second hook for tests,
/// TANDEMTUNE_FAULT_PAUSE_AFTER=N, waits after N points until a real signal arrives.
class Interruption {
 public:
  Interruption();   ///< installs the signal handlers
  ~Interruption();  ///< restores the previous ones
  const std::atomic<bool>* flag() const;
  /// Counts a computed point for the fault hook.
  void CountPoint();
  bool requested() const;
  /// The exit code for the signal received: 130 for SIGINT (and the fault hook), 143 for SIGTERM.
  int exit_code() const;
};

/// A one-line progress display on stderr, shown only when stderr is a terminal.
class Progress {
 public:
  Progress(std::string label, std::size_t total, std::size_t already_done);
  void Advance();  ///< one more done; redraws at most ten times a second
  void Finish();

 private:
  void Draw(bool force);
  std::string label_;
  std::size_t total_, done_, start_done_;
  bool enabled_;
  std::chrono::steady_clock::time_point start_, last_draw_;
};

/// The checkpoint beside an output (`<out>.checkpoint`): a key line, then one record a line, each
/// flushed as it is written, so a kill loses at most the point in flight. Records are text with
/// numbers as %.17g; a torn last line is dropped on reading.
class Checkpoint {
 public:
  /// Opens `path`: keeps the records of a checkpoint with the same key, refuses one with another
  /// key (InputError, unless `fresh`), starts an empty one otherwise. Rewrites the file so that it
  /// holds exactly the valid records, then appends.
  Checkpoint(std::string path, std::string key, bool fresh);
  ~Checkpoint();
  const std::vector<std::string>& records() const { return records_; }
  void Append(const std::string& record);  ///< one line, without the newline
  void Remove();                           ///< after success
  const std::string& path() const { return path_; }

 private:
  void Open(const std::string& key, bool fresh);
  std::string path_;
  std::vector<std::string> records_;
  std::FILE* file_ = nullptr;
};

/// A 16-hex-digit FNV-1a hash of `text`: the checkpoint key of everything that determines a result.
std::string HashKey(std::string_view text);

/// Writes `<out>.summary.json` (timings and counts, never results) atomically.
void WriteSummary(const std::string& out, const nlohmann::json& summary);

/// A column name for a swept parameter: its key and its unit, e.g. "follower.d_z_rpm_s_per_N".
std::string ColumnName(const ParameterInfo& param);

}  // namespace tandemtune::cli
