// Acceptance (docs/model.md §12): a validated schedule judged against the user's absolute limits
// (acceptance.*), value by value and overall, with the relative comparison with the per-value
// optimum kept as a flag beside it. The validation job (jobs.hpp) fills it; validate, run, the
// study and the robust report state it, in words and in their summary JSON.
#pragma once

#include <cmath>
#include <cstddef>
#include <limits>
#include <span>
#include <string>
#include <vector>

#include "tandemtune/core/scenario.hpp"
#include "tandemtune/engine/csv_tables.hpp"
#include "tandemtune/fit/schedule_model.hpp"
#include "tandemtune/optimize/sweep.hpp"

namespace tandemtune {

/// Why the schedule's case at one value fails the limits: "" when it passes. Phrases joined by
/// "; ": its nominal run's status when not ok, the judged error over acceptance.max_error, Monte
/// Carlo samples that do not end ok (also where the aggregate stays finite), the envelope's growth
/// over acceptance.max_growth (where the last quarter's peak exceeds 1 % of max_error), a growing
/// mode at hover. `schedule` is the case's point (its error, samples and nominal metrics).
std::string AcceptanceReasons(const ValidationRow& row, const PointResult& schedule,
                              const Scenario& scenario);

struct AcceptanceFailure {
  double by = 0.0;      ///< the value [the scheduling variable's unit]
  std::string reasons;  ///< AcceptanceReasons
};

/// The validation's verdict.
struct AcceptanceSummary {
  bool passed = false;     ///< every value inside the schedule's domain passed, and one was judged
  std::size_t judged = 0;  ///< values inside the domain
  std::size_t passed_values = 0;
  std::size_t outside = 0;          ///< values outside the domain: reported, not judged
  std::size_t untrusted_hover = 0;  ///< judged values whose hover linearisation cannot be judged
  std::size_t near_optimum = 0;     ///< judged values flagged near the optimum
  std::size_t compared = 0;         ///< judged values with an optimum inside the gain range
  std::vector<AcceptanceFailure> failures;
  double worst_error = std::numeric_limits<double>::quiet_NaN();  ///< the largest judged error
  double worst_error_at = std::numeric_limits<double>::quiet_NaN();
  std::string judged_label;  ///< what max_error is compared with (AggregatedMetricLabel)
  std::string unit;          ///< its unit, "m" or "m*s"
  AcceptanceParams limits;
  double domain_min = 0.0, domain_max = 0.0;
  std::string by_unit;  ///< the scheduling variable's
  /// The validated schedule's ModelHash, so that an export can check that a verdict is its
  /// model's.
  std::string model_hash;
};

/// The hash a verdict names its model by: HashText of its model file's text (ModelToJson, or
/// SetToJson for a set, which for one gain is the same file).
std::string ModelHash(const ScheduleModel& model);
std::string ModelHash(const ScheduleSet& set);

AcceptanceSummary SummarizeAcceptance(std::span<const ValidationRow> rows, const Scenario& scenario,
                                      const ScheduleSet& set);

/// The summary as the JSON object of `"acceptance": {...}` in the summary files: passed, the
/// counts, the limits with their units, what was judged, the worst error and each failure.
std::string AcceptanceJson(const AcceptanceSummary& summary);

/// Reads back what AcceptanceJson wrote, from a summary file's text (`validate.csv.summary.json`,
/// `run.summary.json`): "" or why not, one line ("no \"acceptance\" object", "acceptance.passed:
/// expected true or false"). Only the counts, the domain and the model hash are read.
std::string ParseAcceptanceSummary(std::string_view summary_json, AcceptanceSummary* out);

/// One sentence of it: "passed at all 49 masses inside the schedule's domain" or "FAILED at 3 of
/// 49 masses inside the schedule's domain".
std::string AcceptanceHeadline(const AcceptanceSummary& summary, const std::string& what);

}  // namespace tandemtune
