// The schedule fitted from an adaptation table, as `fit` and `run` both do it: the table read back
// (tables.hpp), its at_bound rows left out unless asked to keep them, the provenance recorded, the
// TS model fitted (ts_fit.hpp) with the table's input and output named in the model.
#pragma once

#include <string>
#include <string_view>
#include <vector>

#include "tandemtune/progress.hpp"
#include "tandemtune/scenario.hpp"
#include "tandemtune/ts_fit.hpp"
#include "tandemtune/ts_model.hpp"

namespace tandemtune {

struct FitScheduleRequest {
  std::string table_file;              ///< recorded in the provenance
  std::string table_text;              ///< the table's bytes
  std::string scenario_file;           ///< "" when not known
  const Scenario* scenario = nullptr;  ///< the scenario the table was tuned for; nullptr: unknown
  TsFitOptions options;
  bool keep_at_bound = false;
  ProgressSink* progress = nullptr;  ///< told of each finished Ceres start; nullptr: none
};

struct FitScheduleResult {
  std::string error;  ///< "" or one line naming the table and the problem
  TsModel model;
  std::vector<std::string> warnings;  ///< skipped rows, at_bound rows
};

FitScheduleResult FitSchedule(FitScheduleRequest request);

/// The console summary of a fitted schedule (`tandemtune fit`): rules, points, domain, the
/// training and leave-one-out errors and Ceres' work, ending in a newline.
std::string FitReport(const TsModel& model, std::string_view table_name);

/// "" or the warning that `scenario` is not the one the model was fitted for (its provenance's
/// hash differs), naming `flag`: the schedule is then validated off its design point.
std::string DesignPointWarning(const TsModel& model, const Scenario& scenario,
                               std::string_view flag);

}  // namespace tandemtune
