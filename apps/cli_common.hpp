// What every subcommand shares: the error type that maps to exit code 2, reading inputs with the
// library's size bounds, checking a command's inputs and outputs together before any work, writing
// outputs atomically (docs/reliability.md), and loading the scenario with its command-line
// overrides. The read and memory limits are the library's (file_io.hpp).
#pragma once

#include <optional>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

#include "tandemtune/core/scenario.hpp"
#include "tandemtune/core/status.hpp"
#include "tandemtune/core/text.hpp"
#include "tandemtune/engine/distributor.hpp"
#include "tandemtune/engine/file_io.hpp"
#include "tandemtune/engine/scenario_inputs.hpp"

namespace CLI {
class App;
}  // namespace CLI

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
/// The same for a library check that returns "" or its problem: InputError.
void OrThrow(const std::string& problem);

/// The file given with `flag`, at most `kind.limit` bytes (`kind.what` names it in the message), or
/// InputError "<path>: cannot read: <reason>" ("<flag>: empty path" for an empty path).
std::string ReadInput(const std::string& flag, const std::string& path, InputKind kind);

/// Throws InputError with the plan's first problem (file_io.hpp).
void CheckPlan(const IoPlan& plan);
/// CheckPlan of a command's one output `path` (given with `flag`) and its `--scenario`, if any.
void CheckOutput(const std::string& flag, const std::string& path,
                 const std::optional<std::string>& scenario);

/// Writes `content` atomically (file_io.hpp); under MPI only rank 0 writes. A failure here is the
/// disk's, not the input's: std::runtime_error.
void WriteOutput(const std::string& path, std::string_view content);

/// InputError when `bytes`, the estimated memory of `what`, exceeds kMemoryLimitBytes.
void CheckMemory(const std::string& what, double bytes);

/// The folder a command writes (`--out DIR`, file_io.hpp): PlanOutputFolder, or InputError; created
/// once every check has passed (InputError when it cannot be), for good or, as an OutputFolder,
/// removed again unless Keep() is called (refused or interrupted work leaves nothing behind).
std::string CheckOutputFolder(const std::string& out, const std::vector<std::string>& files,
                              IoPlan& plan);
void CreateOutputFolder(const std::string& out);
class OutputFolder : public tandemtune::OutputFolder {
 public:
  explicit OutputFolder(const std::string& out) { OrThrow(Create(out)); }
};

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

/// The embedded default scenario, then the YAML file (if any), then the overrides in order
/// (scenario_inputs.hpp), or InputError.
using Override = ScenarioOverride;
Scenario LoadScenario(const std::optional<std::string>& scenario_path,
                      const std::vector<Override>& overrides);

/// Splits "key=value" from --set; InputError when there is no '='.
Override ParseSetOption(const std::string& text);

/// --samples N and --seed S (docs/robust.md): monte_carlo.samples and monte_carlo.seed, applied
/// after --set like any dedicated flag.
struct MonteCarloFlags {
  std::optional<std::string> samples, seed;
  void Register(CLI::App* cmd);
};

/// LoadScenario of `--scenario`, the `--set key=value` texts in order, then `more` (the command's
/// own flags), then --samples/--seed.
Scenario LoadScenario(const std::optional<std::string>& scenario_path,
                      const std::vector<std::string>& sets, const MonteCarloFlags& monte_carlo = {},
                      const std::vector<Override>& more = {});

}  // namespace tandemtune::cli
