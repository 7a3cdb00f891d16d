// What every subcommand shares: the error type that maps to exit code 2, reading inputs, writing
// outputs atomically (SPEC §7), and loading the scenario with its command-line overrides.
#pragma once

#include <optional>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "tandemtune/scenario.hpp"

namespace tandemtune::cli {

/// Exit codes (docs/cli.md).
inline constexpr int kExitOk = 0;
inline constexpr int kExitInternal = 1;   ///< an unexpected failure (a bug, or the disk)
inline constexpr int kExitUsage = 2;      ///< bad command line or bad input: nothing written
inline constexpr int kExitRunFailed = 3;  ///< the run ended diverged or failed (results written)

/// Bad command line or bad input: one line naming the input and what is wrong; exit code 2.
class InputError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// The whole file, or InputError "<path>: cannot read: <reason>".
std::string ReadTextFile(const std::string& path);

/// Checks before any work that `path` can be written: its folder exists and is writable, it is not
/// a folder, and it is none of `inputs`. Throws InputError "<flag>: ..." otherwise.
void CheckOutputPath(const std::string& flag, const std::string& path,
                     const std::vector<std::string>& inputs);

/// Writes `content` to a temporary file beside `path`, then renames it over `path`: an interrupted
/// or failed write leaves the previous file as it was.
void WriteFileAtomic(const std::string& path, const std::string& content);

/// The embedded default scenario, then the YAML file (if any), then the overrides in order
/// ("key", "value"), each checked against the schema; the result is validated as a whole.
/// `flag_names` gives the flag to name in errors for each override (e.g. "--mass").
struct Override {
  std::string flag;   ///< how the user gave it: "--mass", "--set"
  std::string key;    ///< schema key
  std::string value;  ///< text
};
Scenario LoadScenario(const std::optional<std::string>& scenario_path,
                      const std::vector<Override>& overrides);

/// Splits "key=value" from --set; InputError when there is no '='.
Override ParseSetOption(const std::string& text);

}  // namespace tandemtune::cli
