// What the long-running subcommands (sweep, table, validate, run) share: grid flags, thread count,
// interruption (SIGINT, SIGTERM; in the test build also the fault hooks), progress on a terminal,
// the MPI-aware checkpoint (docs/reliability.md) and the timing summary file.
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

#include "tandemtune/checkpoint.hpp"
#include "tandemtune/grid.hpp"
#include "tandemtune/stop.hpp"

namespace tandemtune::cli {

/// docs/optimize.md's default grid.
inline constexpr const char* kDefaultMasses = "0:0.25:5";
inline constexpr const char* kDefaultGains = "40:5:210";

/// Parses one axis flag ("--masses", payload.mass, "0:0.25:5") into values, or InputError
/// "--masses: range step must be > 0 (got 0)".
std::vector<double> ParseAxisFlag(const std::string& flag, std::string_view key,
                                  const std::string& text);

/// --threads: "" → OpenMP's default; otherwise a whole number ≥ 1.
int ParseThreads(const std::optional<std::string>& text);

/// Set by SIGINT/SIGTERM (and, in the test build, the fault hooks). The engines start no new point
/// once it is set, and a run in flight stops at its next output sample.
class Interruption {
 public:
  Interruption();   ///< installs the signal handlers
  ~Interruption();  ///< restores the previous ones
  StopToken token() const;
  /// Counts a computed point for the fault hooks.
  void CountPoint();
  bool requested() const;
  /// The exit code for the signal received: 130 for SIGINT (and the fault hook), 143 for SIGTERM.
  int exit_code() const;
};

/// A one-line progress display on stderr, shown only when stderr is a terminal.
class Progress {
 public:
  Progress(std::string label, std::size_t total, std::size_t already_done,
           std::string unit = "points");
  void Advance();  ///< one more done; redraws at most ten times a second
  void Set(std::size_t done);
  void Finish();

 private:
  void Draw(bool force);
  std::string label_, unit_;
  std::size_t total_, done_, start_done_;
  bool enabled_;
  std::chrono::steady_clock::time_point start_, last_draw_;
};

/// The checkpoint beside an output (pipeline's CheckpointFile), shared across MPI ranks: rank 0
/// reads and writes the file and sends the others its records (or its refusal). Records that fail
/// their checksum are dropped with a warning on stderr.
class Checkpoint {
 public:
  /// `max_records`: the records a complete checkpoint of this command holds (the read bound).
  Checkpoint(std::string path, std::string key, bool fresh, std::size_t max_records);
  const std::vector<std::string>& records() const { return records_; }
  void Append(const std::string& record);  ///< one line, without the newline
  void Remove();                           ///< after success
  const std::string& path() const { return path_; }
  /// Warns once about records the stages refused as impossible (`first` gives the first reason).
  void WarnRefused(std::size_t count, const std::string& first) const;

 private:
  std::string path_;
  CheckpointFile file_;
  std::vector<std::string> records_;
};

/// Writes `<out>.summary.json` (timings and counts, never results) atomically.
void WriteSummary(const std::string& out, const nlohmann::json& summary);

/// A column name for a swept parameter: its key and its unit, e.g. "follower.d_z_rpm_s_per_N".
std::string ColumnName(const ParameterInfo& param);

}  // namespace tandemtune::cli
