// What the long-running subcommands share: the axis and thread flags, interruption (SIGINT,
// SIGTERM; in the test build also the fault hooks: fault_hooks.cpp), a progress bar on a terminal,
// and what a pipeline job needs from the command line.
#pragma once

#include <chrono>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "tandemtune/core/status.hpp"
#include "tandemtune/core/stop.hpp"
#include "tandemtune/engine/jobs.hpp"
#include "tandemtune/engine/progress.hpp"

namespace tandemtune::cli {

/// Parses one axis flag ("--masses", payload.mass, "0:0.25:5") into values, or InputError
/// "--masses: range step must be > 0 (got 0)"; a range that stops short warns.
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
  /// The exit code for the signal received: 130 for SIGINT (and the fault hook), 143 for SIGTERM.
  int exit_code() const;
};

/// A one-line progress display on stderr, shown only when stderr is a terminal (rank 0).
class Progress final : public ProgressSink {
 public:
  void Begin(std::string_view label, std::size_t total, std::size_t done,
             std::string_view unit) override;
  void Advance() override {
    ++done_;
    Draw(false);
  }
  void End() override;

 private:
  void Draw(bool force);
  std::string label_, unit_;
  std::size_t total_ = 0, done_ = 0, start_done_ = 0;
  bool enabled_ = false;
  std::chrono::steady_clock::time_point start_, last_draw_;
};

/// Everything a job run from the command line needs besides its inputs.
struct JobRunner {
  Interruption interruption;
  Progress progress;
  JobContext Context(int threads);
  /// Says how far an interrupted job got (the status' message) and that the same command resumes
  /// it; the exit code (130, 143).
  int Stopped(const Status& interrupted) const;
};

}  // namespace tandemtune::cli
