// What every subcommand shares: the error type that maps to exit code 2, reading inputs with a size
// bound, checking a command's inputs and outputs together before any work, writing outputs
// atomically (docs/reliability.md, docs/reliability.md), the memory bound, and loading the scenario
// with its command-line overrides.
#pragma once

#include <cstddef>
#include <optional>
#include <stdexcept>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "tandemtune/core/scenario.hpp"
#include "tandemtune/core/text.hpp"
#include "tandemtune/engine/distributor.hpp"
#include "tandemtune/engine/file_io.hpp"

namespace CLI {
class App;
}  // namespace CLI

namespace tandemtune::cli {

/// Exit codes (docs/cli.md).
inline constexpr int kExitOk = 0;
inline constexpr int kExitInternal = 1;   ///< an unexpected failure (a bug, or the disk)
inline constexpr int kExitUsage = 2;      ///< bad command line or bad input: nothing written
inline constexpr int kExitRunFailed = 3;  ///< the run ended diverged or failed (results written)
/// validate and run: the schedule failed the acceptance limits (docs/model.md §12); every file is
/// written and the verdict says why.
inline constexpr int kExitNotAccepted = 4;

// The read limits per kind of input (InputKind) and the memory limit (kMemoryLimitBytes) are
// the library's (file_io.hpp), shared with the Python module.

/// The ranks this process shares its work with: MPI's when an MPI launcher started it (main sets
/// it), else one process. Rank 0 speaks and writes for all.
Distributor& World();
void SetWorld(Distributor* world);

/// Bad command line or bad input: one line naming the input and what is wrong; exit code 2.
class InputError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// The file given with `flag`, at most `kind.limit` bytes (`kind.what` names it in the message), or
/// InputError "<path>: cannot read: <reason>" ("<flag>: empty path" for an empty path).
std::string ReadInput(const std::string& flag, const std::string& path, InputKind kind);

/// Throws InputError with the plan's first problem (file_io.hpp).
void CheckPlan(const IoPlan& plan);

/// Writes `content` atomically (file_io.hpp); under MPI only rank 0 writes. A failure here is the
/// disk's, not the input's: std::runtime_error.
void WriteOutput(const std::string& path, std::string_view content);

/// InputError when `bytes`, the estimated memory of `what`, exceeds kMemoryLimitBytes.
void CheckMemory(const std::string& what, double bytes);

/// The folder a command writes (`--out DIR` of run, tune-schedule, calibrate): InputError for an
/// empty path or an existing path that is not a folder; when the folder exists, each of `files`
/// in it is added to `plan` as an output (so that none is an input).
std::string CheckOutputFolder(const std::string& out, const std::vector<std::string>& files,
                              IoPlan& plan);
/// Creates the folder (and its parents) once every check has passed; InputError when it cannot be
/// created or is not writable.
void CreateOutputFolder(const std::string& out);

/// CreateOutputFolder in a scope: unless Keep() is called, the folders it created are removed
/// again (when still empty) as the scope ends, so that refused or interrupted work leaves nothing.
class OutputFolder {
 public:
  explicit OutputFolder(const std::string& out);
  ~OutputFolder();
  OutputFolder(const OutputFolder&) = delete;
  OutputFolder& operator=(const OutputFolder&) = delete;
  void Keep() { keep_ = true; }

 private:
  std::vector<std::string> created_;  ///< innermost first
  bool keep_ = false;
};

/// The CLI's names of the fields the libraries name in their messages (text.hpp's Field): its
/// flags. Every message of a library reaches the terminal through Spelled.
const Spellings& CliSpellings();
/// CliSpellings().Spell(text).
std::string Spelled(std::string_view text);

/// Prints one warning line "tandemtune: warning: <text>" (rank 0 only).
void Warn(const std::string& text);

/// The embedded default scenario, then the YAML file (if any), then the overrides in order
/// ("key", "value"), each checked against the schema; the result is validated as a whole.
struct Override {
  std::string flag;   ///< how the user gave it: "--mass", "--set"
  std::string key;    ///< schema key
  std::string value;  ///< text
};
Scenario LoadScenario(const std::optional<std::string>& scenario_path,
                      const std::vector<Override>& overrides);

/// Splits "key=value" from --set; InputError when there is no '='.
Override ParseSetOption(const std::string& text);

/// --samples N and --seed S (docs/robust.md): monte_carlo.samples and monte_carlo.seed, applied
/// after --set like any dedicated flag.
struct MonteCarloFlags {
  std::optional<std::string> samples, seed;
  void Register(CLI::App* cmd);
  void AddTo(std::vector<Override>& overrides) const;
};

/// LoadScenario of `--scenario`, the `--set key=value` texts in order, then --samples/--seed.
Scenario LoadScenario(const std::optional<std::string>& scenario_path,
                      const std::vector<std::string>& sets, const MonteCarloFlags& monte_carlo);

}  // namespace tandemtune::cli
