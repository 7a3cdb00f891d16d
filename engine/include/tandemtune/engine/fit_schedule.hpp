// The schedule fitted from an adaptation table, as `fit` and `run` both do it: the table read back
// (csv_tables.hpp), its at_bound rows left out unless asked to keep them, the provenance recorded,
// and per gain of the table one schedule of the asked form fitted (ts_fit.hpp, form_fit.hpp), named
// after the table's input and that gain.
#pragma once

#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "tandemtune/core/scenario.hpp"
#include "tandemtune/core/status.hpp"
#include "tandemtune/core/uncertainty.hpp"
#include "tandemtune/engine/progress.hpp"
#include "tandemtune/fit/schedule_model.hpp"
#include "tandemtune/fit/ts_fit.hpp"

namespace tandemtune {

struct FitScheduleRequest {
  std::string table_file;              ///< recorded in the provenance
  std::string table_text;              ///< the table's bytes
  std::string scenario_file;           ///< "" when not known
  const Scenario* scenario = nullptr;  ///< the scenario the table was tuned for; nullptr: unknown
  TsFitOptions options;                ///< the ts form's
  FormSpec form;                       ///< ts, analytic (needs `scenario`), poly:N or lut:N
  bool keep_at_bound = false;
  ProgressSink* progress = nullptr;  ///< told of each finished Ceres start; nullptr: none

  /// The fit's options that need no table (TsFitOptions::ValidateSmoothing, field `smoothing`). The
  /// rules and the form are checked against the table by FitSchedule.
  Status Validate() const;
};

struct FitScheduleResult {
  Status status;                      ///< ok, or invalid: one line naming the table and the problem
  ScheduleSet set;                    ///< one schedule per gain of the table, in its column order
  std::vector<std::string> warnings;  ///< skipped rows, at_bound rows
};

/// `tandemtune fit`: the request checked (Validate), its table read and each gain's schedule
/// fitted.
FitScheduleResult FitSchedule(FitScheduleRequest request);

/// The console summary of a fitted schedule (`tandemtune fit`): rules, points, domain, the
/// training and leave-one-out errors and Ceres' work, ending in a newline.
std::string FitReport(const ScheduleModel& model, std::string_view table_name);

/// The fixed gain a schedule is validated against: `text` in the gain's unit, or for P_Z 200 rpm/N
/// when not given; *fixed, or invalid: the model's keys are no scenario keys, or what is wrong
/// with the value (field fixed).
Status ParseFixedGain(const ScheduleModel& model, const std::optional<std::string>& text,
                      double* fixed);

/// "" or the warning that `scenario` (field scenario) is not the one the model was fitted for (its
/// provenance's hash differs): the schedule is then validated off its design point.
std::string DesignPointWarning(const ScheduleModel& model, const Scenario& scenario);

/// Every gain of `set` as the closed loop flies it (uncertainty.hpp): each output key's parameter
/// and its schedule's Evaluate. It refers to `set`, which must outlive it.
GainSchedule FlownSchedule(const ScheduleSet& set);

}  // namespace tandemtune
