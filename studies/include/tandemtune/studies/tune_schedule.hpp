// End-to-end schedule optimisation and the comparison of schedule forms (docs/optimize.md, "Tuning
// the schedule itself"). The two-stage schedule (a table, then a fit) is the start; NLopt
// (derivative-free, bounded) then moves the form's parameters to minimise the closed-loop objective
// summed over the design masses, with no table in between. Both are then flown at held-out masses
// and compared with the per-mass optimum there.
#pragma once

#include <functional>
#include <limits>
#include <optional>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "tandemtune/core/status.hpp"
#include "tandemtune/engine/csv_tables.hpp"
#include "tandemtune/engine/jobs.hpp"
#include "tandemtune/fit/schedule_model.hpp"
#include "tandemtune/optimize/refine.hpp"

namespace tandemtune {

/// The closed-loop objective of a schedule of `gain`: at each mass, one point (its Monte Carlo
/// samples flying the schedule at the mass each is told, docs/robust.md).
struct ScheduleObjective {
  Scenario base;
  const ParameterInfo* gain = nullptr;
  std::vector<double> masses;  ///< [kg]
};

/// The objective at each mass [m, or m·s]: +inf where the run is not ok or the schedule's gain is
/// not a valid value of `gain`. Sets *stopped (and returns early) when `stop` asks. With
/// `constraints`, tuning.constraint.* at each mass (tuning_limits.hpp) there too.
std::vector<double> EvaluateSchedule(const ScheduleObjective& objective,
                                     const ScheduleModel& schedule, int threads, StopToken stop,
                                     bool* stopped,
                                     std::vector<ConstraintValues>* constraints = nullptr);

/// Each constraint's largest g over the masses, and its value there (NaN where none has one).
ConstraintValues WorstOver(const std::vector<ConstraintValues>& per_mass);

/// A schedule's standing against tuning.constraint.* at the design masses: "" without
/// constraints, "met", "active: NAME" (its g within 0.1 % of its limit at some mass) or
/// "broken: NAME".
std::string ConstraintStanding(const TuningParams& tuning, const ConstraintValues& worst);

struct DirectTuneOptions {
  int max_evals = 400;     ///< evaluations of the summed objective (each one run per mass)
  double xtol_rel = 1e-4;  ///< NLopt's relative tolerance on the parameters
  /// The parameters' scale [the gain's unit] (form_fit.hpp's FormParameters are all in it): each
  /// moves within ± scale of its start, with a first step of scale / 20.
  double scale = 100.0;
  int threads = 1;
  StopToken stop;
  std::function<void(int evals, double best)> on_eval;  ///< after each evaluation
};

struct DirectTuneResult {
  ScheduleModel model;  ///< the best schedule found (the start when nothing was better)
  /// With tuning.constraint.*: each constraint's worst over the design masses at `model` and at
  /// the start; a schedule that breaks one is no result (best stays +inf until one meets them).
  ConstraintValues constraints, start_constraints;
  double start = std::numeric_limits<double>::infinity();  ///< Σ objective of the start
  double best = std::numeric_limits<double>::infinity();   ///< Σ objective of `model`, ≤ start
  std::vector<double> start_per_mass, best_per_mass;
  int evals = 0;
  std::string nlopt_result;  ///< "XTOL_REACHED", "MAXEVAL_REACHED", …
  Status status;             ///< ok, or interrupted: no result
};

/// Minimises Σ_m objective(m, schedule(m)) over the schedule's FormParameters from `start`
/// (LN_SBPLX, bounded); never worse than the start, deterministic. With tuning.constraint.*,
/// subject to each constraint's worst over the masses ≤ its limit (LN_COBYLA, NLopt's inequality
/// constraints).
DirectTuneResult TuneScheduleDirect(const ScheduleObjective& objective, const ScheduleModel& start,
                                    const DirectTuneOptions& options);

/// One row of the comparison: a form, two-stage or direct, on the design and the held-out masses.
struct FormComparisonRow {
  std::string form;         ///< "ts", "analytic", "poly:2", "lut:3"
  std::string stage;        ///< "two-stage" or "direct"
  std::string constraints;  ///< ConstraintStanding at the design masses ("" without any)
  int parameters = 0;
  double design_sum = 0.0;         ///< Σ objective over the design masses [m]
  std::vector<double> validation;  ///< objective at each validation mass [m]
  double validation_median = 0.0;  ///< [m]
  double median_ratio = 0.0;       ///< median over the validation masses of objective / optimum
  double worst_ratio = 0.0;        ///< the largest such ratio
  double worst_at = 0.0;           ///< where [kg]
  int evals = 0;                   ///< direct: evaluations of the sum; two-stage: 0
};

/// The per-mass optimum at the validation masses (a table job over `gains`) and each schedule
/// flown there: the rows' validation fields, given their design fields.
struct ComparisonInputs {
  ScheduleObjective validation;  ///< the held-out masses
  std::vector<double> gains;     ///< the gain grid of the per-mass optimum
  RefineOptions refine;
};
struct ValidationOptima {
  std::vector<double> masses, gain_opt, err_opt;
  std::vector<RowStatus> status;
  /// ok; invalid: the held-out masses and gains make no table grid; or interrupted.
  Status outcome;
};
ValidationOptima FindValidationOptima(const ComparisonInputs& inputs, const JobContext& context);

/// What makes a comparison mean less than it says, one line each: design or held-out masses outside
/// the table's masses (the two-stage schedule extrapolates there), a gain grid that misses the
/// table's optima, and, with `optima`, each held-out optimum at an end of the grid (the grid cannot
/// contain it: a ratio below 1 is against a bound, not the optimum). `gain` names the grid's unit.
std::vector<std::string> ComparisonWarnings(const std::vector<double>& table_masses,
                                            const std::vector<double>& table_gains,
                                            const ComparisonInputs& inputs,
                                            const std::vector<double>& design_masses,
                                            const ParameterInfo& gain,
                                            const ValidationOptima* optima);
/// Fills `row`'s validation fields from the schedule's objective at the validation masses.
void CompareWithOptima(const std::vector<double>& objective, const ValidationOptima& optima,
                       FormComparisonRow* row);

/// The form to fly (docs/optimize.md, "Which form to fly"): among the rows with a finite objective
/// at every held-out mass, those within `max_error` (acceptance.max_error) at all of them if any
/// are, the one with the smallest worst ratio to the optimum; a row within 2 % of that worst ratio
/// with fewer parameters is preferred (fewest first), as it generalises with less to fit.
struct FormRecommendation {
  std::size_t row = 0;            ///< into the rows; rows.size() when none has a finite objective
  bool within_max_error = false;  ///< the recommended row meets max_error at every held-out mass
  double worst = 0.0;             ///< its largest objective over the held-out masses [m, or m·s]
  std::string why;                ///< one sentence, in the rows' own numbers
};
FormRecommendation RecommendForm(const std::vector<FormComparisonRow>& rows, double max_error,
                                 MetricKind metric);

/// validation.csv: per row and held-out mass, the schedule's objective and the optimum's.
std::string ComparisonValidationCsv(const std::vector<FormComparisonRow>& rows,
                                    const ValidationOptima& optima);
/// The same as columns: ComparisonValidationCsv is its Text().
CsvTable ComparisonValidationTable(const std::vector<FormComparisonRow>& rows,
                                   const ValidationOptima& optima);

/// comparison.csv: one row per form and stage.
std::string ComparisonCsv(const std::vector<FormComparisonRow>& rows);
/// The same as columns: ComparisonCsv is its Text().
CsvTable ComparisonTable(const std::vector<FormComparisonRow>& rows);
/// The markdown table of the rows (objectives in mm, or mm·s for the IAE), with a heading line.
std::string ComparisonMarkdown(const std::vector<FormComparisonRow>& rows, MetricKind metric);

/// The forms of a comma-separated list ("ts,analytic,poly:2,lut:3"), each once; the problem names
/// the field `forms`.
Status ParseFormList(std::string_view text, std::vector<FormSpec>* forms);

/// `tune-schedule` as one call: every form fitted to an adaptation table of one gain over
/// payload.mass (two-stage), tuned end to end on the objective summed over the design masses,
/// both compared at the held-out masses with the per-mass optimum there, and the form to fly.
struct TuneScheduleJob {
  Scenario scenario;          ///< the scenario the table was tuned for
  std::string scenario_file;  ///< its file as the user named it; "": the embedded scenario
  std::string table_file;     ///< the table's name in messages, the report and the provenance
  std::string table_text;     ///< its bytes
  std::vector<FormSpec> forms = {{ScheduleForm::kTs, 0},
                                 {ScheduleForm::kAnalytic, 0},
                                 {ScheduleForm::kPoly, 2},
                                 {ScheduleForm::kLut, 3}};
  std::optional<std::vector<double>> design_masses;    ///< [kg]; default: the table's
  std::optional<std::vector<double>> validate_masses;  ///< [kg]; default: between design masses
  /// The gain grid of the per-mass optimum, a list or LO:STEP:HI in the table's gain's unit and
  /// checked as that gain; default 40:10:210 when the gain is follower.p_z, else required.
  std::optional<std::string> gains;
  int rules = 6;        ///< of the ts form
  int max_evals = 400;  ///< evaluations of the summed objective per form
  JobContext context;   ///< threads, stop, distributor; progress: one stage per form's tuning
  /// Told each line of what is being done ("per-mass optimum at 3 held-out masses", each form's
  /// outcome), as it is done.
  std::function<void(const std::string&)> on_progress;

  /// Every input checked without running anything (the table read, the masses and the gains
  /// against it, the memory of the optimum's grid), naming the field that is wrong.
  Status Validate() const;
};

/// The files of a tune-schedule folder beside its figures: comparison.csv, report.md,
/// validation.csv, plot.json, recommended.json and .hpp, and per form its two-stage and direct
/// model ("poly2.direct.json").
std::vector<std::string> TuneScheduleFiles(const std::vector<FormSpec>& forms);

struct TuneScheduleJobResult {
  Status status;                      ///< ok, invalid (a form the table cannot carry), interrupted
  std::vector<std::string> warnings;  ///< a gain grid stopping short, ComparisonWarnings
  std::vector<FormComparisonRow> rows;
  FormRecommendation recommendation;
  CsvTable comparison, validation;  ///< comparison.csv and validation.csv as columns
  /// Every file of the folder but report.md and the figures: (name, text).
  std::vector<std::pair<std::string, std::string>> files;
  std::string markdown;     ///< the comparison's table (ComparisonMarkdown)
  std::string report;       ///< report.md up to the form to fly
  std::string what_to_fly;  ///< its last section, "\n## What to fly\n\n…"

  /// report.md, saying `figures_problem` when it is why no figure was drawn.
  std::string Report(std::string_view figures_problem) const;
  /// What the terminal shows at the end: the comparison and the form to fly.
  std::string Summary(std::string_view figures_problem) const;
};

/// Runs the job of a valid request (Validate); writes nothing.
TuneScheduleJobResult RunTuneScheduleJob(const TuneScheduleJob& job);

}  // namespace tandemtune
