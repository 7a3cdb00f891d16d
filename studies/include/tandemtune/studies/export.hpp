// `export` as one call: a schedule's files (fit/exporters.hpp: a C++ header of the schedule, a
// MATLAB .fis, a fuzzylite .fll) and the follower's whole law as flight code
// (controller_export.hpp), each named after the schedule, with its NaN outputs and, when given,
// the acceptance outcome of its validation. The texts are returned; the front end writes them.
#pragma once

#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "tandemtune/core/scenario.hpp"
#include "tandemtune/core/status.hpp"
#include "tandemtune/fit/exporters.hpp"
#include "tandemtune/fit/schedule_model.hpp"

namespace tandemtune {

struct ExportJob {
  ScheduleSet model;       ///< the schedule (read by the front end)
  std::string model_file;  ///< its name in messages
  /// The summary of the model's validation (validate's .summary.json) and its text: the exports
  /// name its outcome, once it is checked to be this model's. None: not validated.
  std::optional<std::string> acceptance_file;
  std::string acceptance_text;
  std::optional<std::string> name;  ///< a C identifier; default: DefaultScheduleName
  bool single_precision = false;    ///< the C++ header and the controller in float
  std::vector<NanOutputArg> nan_outputs;
  bool header = false, fis = false, fll = false, controller = false;  ///< the files to export
  Scenario scenario;       ///< with a controller: the scenario whose law it is
  double rate_hz = 250.0;  ///< the controller's sample rate [Hz]

  /// At least one file to export, and the name; naming the field. The model is checked by the
  /// export itself.
  Status Validate() const;
};

struct ExportJobResult {
  Status status;  ///< ok, or invalid naming the field
  /// ("controller", text), ("header", …), ("fis", …), ("fll", …): those asked for, in this order.
  std::vector<std::pair<std::string, std::string>> files;
  std::vector<std::string> warnings;  ///< a controller rate below RecommendedControllerRate
};

ExportJobResult RunExportJob(const ExportJob& job);

}  // namespace tandemtune
