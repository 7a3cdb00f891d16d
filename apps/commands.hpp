// The subcommands of the one CLI. Each registers its flags on a CLI11 subcommand and returns the
// action that runs it; main() owns parsing, error reporting and exit codes.
#pragma once

#include <CLI/CLI.hpp>
#include <functional>

namespace tandemtune::cli {

using Action = std::function<int()>;

Action RegisterScenarioCommand(CLI::App& app);
Action RegisterSimulateCommand(CLI::App& app);
Action RegisterSweepCommand(CLI::App& app);
Action RegisterTableCommand(CLI::App& app);

}  // namespace tandemtune::cli
