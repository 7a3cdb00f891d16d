// The subcommands of the one CLI. Each registers its flags on a CLI11 subcommand and returns the
// action that runs it; main() owns parsing, error reporting and exit codes.
#pragma once

#include <CLI/CLI.hpp>
#include <functional>
#include <string>

#include "tandemtune/scenario.hpp"
#include "tandemtune/ts_fit.hpp"
#include "tandemtune/ts_model.hpp"

namespace tandemtune::cli {

using Action = std::function<int()>;

/// Reads a model file given with --model; InputError "<path>: <what is wrong>".
TsModel LoadModel(const std::string& path);
/// Parses the text of the model file at `path`; InputError "<path>: <what is wrong>".
TsModel ParseModel(const std::string& path, const std::string& text);

/// What `fit` and `run` fit a schedule from: an adaptation table's text and the file it is (or
/// will be) in, the scenario it was tuned for (its file name and values) when known.
struct FitRequest {
  std::string table_file;
  std::string table_text;
  std::string scenario_file;           ///< "" when not known
  const Scenario* scenario = nullptr;  ///< nullptr when not known
  TsFitOptions options;
  bool keep_at_bound = false;
};
/// Parses the table (warnings on stderr), leaves out its at_bound rows unless asked to keep them
/// (saying so), records the provenance and fits, with a progress bar on a terminal. InputError
/// "<table>: ..." when the table or the fit fails.
TsModel FitSchedule(FitRequest request);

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
