// The schedule fitted from an adaptation table, as `fit` and `run` both do it: the table read back
// (tables.hpp), its at_bound rows left out unless asked to keep them, the provenance recorded, the
// TS model fitted (ts_fit.hpp) with the table's input and output named in the model.
#pragma once

#include <string>
#include <vector>

#include "tandemtune/scenario.hpp"
#include "tandemtune/ts_fit.hpp"
#include "tandemtune/ts_model.hpp"

namespace tandemtune {

struct FitScheduleRequest {
  std::string table_file;              ///< recorded in the provenance
  std::string table_text;              ///< the table's bytes
  std::string scenario_file;           ///< "" when not known
  const Scenario* scenario = nullptr;  ///< the scenario the table was tuned for; nullptr: unknown
  TsFitOptions options;                ///< its progress callback is called as the fit goes
  bool keep_at_bound = false;
};

struct FitScheduleResult {
  std::string error;  ///< "" or one line naming the table and the problem
  TsModel model;
  std::vector<std::string> warnings;  ///< skipped rows, at_bound rows
};

FitScheduleResult FitSchedule(FitScheduleRequest request);

}  // namespace tandemtune
