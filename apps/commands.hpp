// The subcommands of the one CLI. Each registers its flags on a CLI11 subcommand and returns the
// action that runs it; main() owns parsing, error reporting and exit codes.
#pragma once

#include <CLI/CLI.hpp>
#include <functional>
#include <string>

#include "tandemtune/ts_model.hpp"

namespace tandemtune::cli {

using Action = std::function<int()>;

/// Reads a model file given with --model; InputError "<path>: <what is wrong>".
TsModel LoadModel(const std::string& path);
/// Parses the text of the model file at `path`; InputError "<path>: <what is wrong>".
TsModel ParseModel(const std::string& path, const std::string& text);

Action RegisterScenarioCommand(CLI::App& app);
Action RegisterSimulateCommand(CLI::App& app);
Action RegisterSweepCommand(CLI::App& app);
Action RegisterTableCommand(CLI::App& app);
Action RegisterFitCommand(CLI::App& app);
Action RegisterExportCommand(CLI::App& app);
Action RegisterValidateCommand(CLI::App& app);
Action RegisterRunCommand(CLI::App& app);
Action RegisterPlotCommand(CLI::App& app);
Action RegisterBenchCommand(CLI::App& app);

}  // namespace tandemtune::cli
