// What the subcommands share: exit codes and the error type of exit code 2, a library's Status as
// the CLI ends, inputs read with the library's size bounds, a command's inputs and outputs checked
// together before any work and written atomically (docs/reliability.md), the scenario loaded with
// its command-line overrides, the CLI's spellings of the libraries' fields, interruption (SIGINT,
// SIGTERM; in the test build the fault hooks of fault_hooks.cpp), a progress bar on a terminal, the
// plotting scripts, and each subcommand's registration. Libraries own the limits (file_io.hpp).
#pragma once

#include <CLI/CLI.hpp>
#include <chrono>
#include <functional>
#include <optional>
#include <span>
#include <stdexcept>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "tandemtune/core/scenario.hpp"
#include "tandemtune/core/status.hpp"
#include "tandemtune/core/stop.hpp"
#include "tandemtune/core/text.hpp"
#include "tandemtune/engine/distributor.hpp"
#include "tandemtune/engine/file_io.hpp"
#include "tandemtune/engine/jobs.hpp"
#include "tandemtune/engine/progress.hpp"
#include "tandemtune/engine/scenario_inputs.hpp"
#include "tandemtune/fit/schedule_model.hpp"
#include "tandemtune/studies/figures.hpp"

namespace tandemtune::cli {

/// Exit codes (docs/cli.md).
inline constexpr int kExitOk = 0;
inline constexpr int kExitInternal = 1;     ///< an unexpected failure (a bug, or the disk)
inline constexpr int kExitUsage = 2;        ///< bad command line or bad input: nothing written
inline constexpr int kExitRunFailed = 3;    ///< the run ended diverged or failed (results written)
inline constexpr int kExitNotAccepted = 4;  ///< validate, run: the schedule failed the acceptance

/// The ranks this process shares its work with: MPI's when an MPI launcher started it (main sets
/// it), else one process. Rank 0 speaks and writes for all.
Distributor& World();
void SetWorld(Distributor* world);

/// Bad command line or bad input: one line naming the input and what is wrong; exit code 2.
class InputError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// A library's outcome as the CLI's: InputError when invalid, std::runtime_error when the work
/// failed (the disk, a tool it runs); nothing when ok. An interruption is the caller's to handle.
void OrThrow(const Status& status);

/// Throws InputError "<prefix><message>" unless `problem` is ok (a parser's status).
void ThrowIfProblem(std::string_view prefix, const Status& problem);

class Interruption;
/// A job's Status as this tool ends: -1 (go on) when ok; when interrupted, "tandemtune: <command>
/// interrupted; nothing written" on stderr and the signal's exit code; else as OrThrow.
int StoppedExit(const Status& status, std::string_view command, const Interruption& interruption);

/// The file given with `flag`, at most `kind.limit` bytes (`kind.what` names it in the message), or
/// InputError "<path>: cannot read: <reason>" ("<flag>: empty path" for an empty path).
std::string ReadInput(const std::string& flag, const std::string& path, InputKind kind);

/// Parses the text of the model file at `path`, of one gain or several; InputError "<path>: <what
/// is wrong>".
ScheduleSet ParseModelSet(const std::string& path, const std::string& text);

/// The inputs and outputs given, (flag, path), checked as one plan (OrThrow of IoPlan::Check).
using FlagPaths = std::vector<std::pair<std::string, std::optional<std::string>>>;
void CheckFilePlan(const FlagPaths& inputs, const FlagPaths& outputs);
/// The inputs given, (flag, path), and the folder `out` (`--out`) with `files` in it and, unless
/// `no_figures`, the figures `figures` names, checked as one plan (OrThrow of IoPlan::Check); the
/// folder's path.
std::string CheckFolderPlan(const FlagPaths& inputs, const std::string& out,
                            const std::vector<std::string>& files, bool no_figures,
                            std::span<const char* const> figures);

/// A command's output folder (`--out DIR`, file_io.hpp), created once every check has passed
/// (InputError when it cannot be) and removed again unless Keep() is called: refused or
/// interrupted work leaves nothing behind.
class OutputFolder : public tandemtune::OutputFolder {
 public:
  explicit OutputFolder(const std::string& out) { OrThrow(Create(out)); }
};

/// Writes `content` atomically (file_io.hpp); under MPI only rank 0 writes. A failure here is the
/// disk's, not the input's: std::runtime_error.
void WriteOutput(const std::string& path, std::string_view content);
/// Each (name, text) of a job written into `dir`, in order (WriteOutput).
void WriteFiles(const std::string& dir,
                const std::vector<std::pair<std::string, std::string>>& files);

/// The CLI's names of the fields the libraries name in their messages (text.hpp's Field): its
/// flags. Every message of a library reaches the terminal through Spelled.
const Spellings& CliSpellings();
/// CliSpellings().Spell(text).
std::string Spelled(std::string_view text);

/// Prints `line` and a newline on stdout at once.
void Say(const std::string& line);
/// One line "tandemtune: warning: <text>" (rank 0 only), for each of `texts`.
void Warn(const std::string& text);
void Warn(const std::vector<std::string>& texts);

/// --samples N and --seed S (docs/robust.md): monte_carlo.samples and monte_carlo.seed, applied
/// after --set like any dedicated flag.
struct MonteCarloFlags {
  std::optional<std::string> samples, seed;
  void Register(CLI::App* cmd);
};

/// The embedded default scenario, then `--scenario`, the `--set key=value` texts in order, `more`
/// (the command's own flags), then --samples/--seed (scenario_inputs.hpp), or InputError.
using Override = ScenarioOverride;
Scenario LoadScenario(const std::optional<std::string>& scenario_path,
                      const std::vector<std::string>& sets, const MonteCarloFlags& monte_carlo = {},
                      const std::vector<Override>& more = {});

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

/// scripts/<script> on a folder (figures.hpp's RunFigureScript; under MPI only rank 0 draws): the
/// figures/… lines it prints. A refused input is an InputError, another failure a runtime_error.
DrawnFigures RunFolderScript(const char* script, const std::string& dir);
/// RunFolderScript(script, dir) (no figures when `skip`), a script's failure (not an input it
/// refuses) turned into a warning and DrawnFigures::problem: a run's results stand when only its
/// figures fail, and its report says so.
DrawnFigures DrawOrSay(const char* script, const std::string& dir, bool skip = false);

/// A subcommand: registers its flags on a CLI11 subcommand and returns the action that runs it;
/// main() owns parsing, error reporting and exit codes.
using Action = std::function<int()>;
Action RegisterScenarioCommand(CLI::App& app);
Action RegisterSimulateCommand(CLI::App& app);
Action RegisterSweepCommand(CLI::App& app);
Action RegisterTableCommand(CLI::App& app);
Action RegisterFitCommand(CLI::App& app);
Action RegisterExportCommand(CLI::App& app);
Action RegisterValidateCommand(CLI::App& app);
Action RegisterAnalyzeCommand(CLI::App& app);
Action RegisterRunCommand(CLI::App& app);
Action RegisterPlotCommand(CLI::App& app);
Action RegisterBenchCommand(CLI::App& app);
Action RegisterTuneScheduleCommand(CLI::App& app);
Action RegisterCalibrateCommand(CLI::App& app);
Action RegisterSilCommand(CLI::App& app);

}  // namespace tandemtune::cli
