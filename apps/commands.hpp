// The subcommands of the one CLI. Each registers its flags on a CLI11 subcommand and returns the
// action that runs it; main() owns parsing, error reporting and exit codes.
#pragma once

#include <CLI/CLI.hpp>
#include <functional>
#include <string>

#include "tandemtune/engine/fit_schedule.hpp"
#include "tandemtune/fit/schedule_model.hpp"

namespace tandemtune::cli {

using Action = std::function<int()>;

/// Parses the text of the model file at `path`, of one gain or several; InputError "<path>: <what
/// is wrong>".
ScheduleSet ParseModelSet(const std::string& path, const std::string& text);

/// The pipeline's FitSchedule with its warnings on stderr and a progress bar on a terminal;
/// InputError "<table>: ..." when the table or the fit fails.
ScheduleSet FitScheduleOrThrow(FitScheduleRequest request);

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
