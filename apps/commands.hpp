// The subcommands of the one CLI. Each registers its flags on a CLI11 subcommand and returns the
// action that runs it; main() owns parsing, error reporting and exit codes.
#pragma once

#include <CLI/CLI.hpp>
#include <functional>
#include <optional>
#include <string>

#include "tandemtune/core/scenario.hpp"
#include "tandemtune/engine/fit_schedule.hpp"
#include "tandemtune/fit/schedule_model.hpp"
#include "tandemtune/fit/ts_fit.hpp"
#include "tandemtune/optimize/refine.hpp"

namespace tandemtune::cli {

using Action = std::function<int()>;

/// Parses the text of the model file at `path`, of one gain or several; InputError "<path>: <what
/// is wrong>".
ScheduleSet ParseModelSet(const std::string& path, const std::string& text);

/// The fixed gain a schedule is compared with (--fixed, in the unit of the model's gain; default
/// 200 rpm/N when the gain is follower.p_z, else required); InputError otherwise.
double ParseFixedGain(const ScheduleModel& model, const std::optional<std::string>& text);

/// The table flags' tolerances, checked: InputError "--xtol: must be > 0 (got 0)".
void CheckRefineFlags(const RefineOptions& refine);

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
