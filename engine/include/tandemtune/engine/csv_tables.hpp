// The CSV tables of the pipeline, writers beside the reader (docs/cli.md): the sweep, the
// adaptation table and the validation, each with one header row, units in the column names and
// numbers in the shortest form that reads back to the same double. A table is "the best value of
// gain G for each value of the scheduling variable S": its columns are named after the two keys
// (`mass_kg` and `pz_…_rpm_per_N` for the default payload.mass and follower.p_z).
#pragma once

#include <limits>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "tandemtune/core/scenario.hpp"
#include "tandemtune/core/status.hpp"
#include "tandemtune/optimize/grid.hpp"
#include "tandemtune/optimize/sweep.hpp"
#include "tandemtune/optimize/table.hpp"

namespace tandemtune {

/// How a parameter's values are named in a column: a stem and a unit, "mass" and "kg",
/// "pz" and "rpm_per_N", or the key itself for the others ("follower.d_z", "rpm_s_per_N").
struct ColumnName {
  std::string stem, unit;
  /// "mass_kg"; "follower.d_z_rpm_s_per_N"; the stem alone for a dimensionless parameter.
  std::string Plain() const;
  /// "pz_opt_rpm_per_N" for With("opt").
  std::string With(std::string_view what) const;
};
ColumnName ColumnOf(const ParameterInfo& param);

/// A double for a result file: the shortest text that reads back to the same double ("0.7");
/// "" for a non-number.
std::string Cell(double v);

/// The lines of a CSV text (a trailing carriage return removed), its cells with the surrounding
/// spaces removed, and a cell as a finite number (ok, or invalid with "empty", "expected a number,
/// got 'x'").
std::vector<std::string_view> CsvLines(std::string_view csv);
std::vector<std::string_view> CsvCells(std::string_view line);
Status CsvNumber(std::string_view cell, double* value);

/// One column of a result table, typed, named as its file's header names it.
struct CsvColumn {
  enum class Kind {
    kNumber,   ///< a double in its shortest form; a NaN is written "nan"
    kCell,     ///< a double as Cell writes it: an empty cell where it is not finite
    kInteger,  ///< a count or an integer parameter's value
    kText,     ///< a word, a name, a path
  };
  std::string name;
  Kind kind = Kind::kNumber;
  std::vector<double> numbers;     ///< every kind but kText: one per row
  std::vector<std::string> texts;  ///< kText: one per row
  /// Row `row`'s cell as the file writes it.
  std::string CellAt(std::size_t row) const;
};

/// A result file as its columns, in order: what the Python module hands over as arrays, and
/// Text(), the file's bytes (one header row, then one line per row).
struct CsvTable {
  std::vector<CsvColumn> columns;
  /// A new column at the end.
  CsvColumn& Add(std::string name, CsvColumn::Kind kind);
  /// A new column of `param`'s values, as FormatValue writes them: a choice's names as text, an
  /// integer parameter's as integers, a real one's as numbers.
  CsvColumn& AddValues(std::string name, const ParameterInfo& param);
  /// Appends `value` to `column` as the parameter's column made by AddValues holds it.
  static void AppendValue(CsvColumn& column, const ParameterInfo& param, double value);
  std::size_t Rows() const;
  std::string Text() const;
};

/// The unit suffix of a metric's columns: "m", or "m_s" for the IAE.
std::string MetricColumnUnit(MetricKind metric);

/// One row per grid point in grid order: the first two axes, the error err_<unit> (the tuning
/// metric, over the samples as the objective aggregates them), the status, every metric, then one
/// column per further axis; with weights (HasWeights) the objective in a column of its own at the
/// end.
std::string SweepCsv(const SweepGrid& grid, std::span<const PointResult> points,
                     const TuningParams& tuning);
/// The same as columns: SweepCsv is its Text().
CsvTable SweepTable(const SweepGrid& grid, std::span<const PointResult> points,
                    const TuningParams& tuning);

/// The adaptation table of a table grid (axis 0 the scheduling variable, axis 1 the gain): S, the
/// grid optimum and its error, the refined optimum and its error, the refinement's evaluations,
/// the status and NLopt's result; with weights the objective at both optima at the end.
std::string TableCsv(const SweepGrid& grid, std::span<const TableRow> rows,
                     const TuningParams& tuning);
/// The same as columns: TableCsv is its Text().
CsvTable AdaptationTableColumns(const SweepGrid& grid, std::span<const TableRow> rows,
                                const TuningParams& tuning);

/// One row of a validation: at one value of S, the fixed gain, the schedule's and the per-value
/// optimum, each with its metric.
/// A case's tuning metric over its Monte Carlo samples (docs/robust.md); NaN without them.
struct SampleSpread {
  int samples = 0;
  double median = std::numeric_limits<double>::quiet_NaN();
  double p95 = std::numeric_limits<double>::quiet_NaN();
  double worst = std::numeric_limits<double>::quiet_NaN();
};

/// What the closed loop linearised at hover says of a case (docs/model.md §12): no growing mode,
/// one, or a linearisation that cannot be judged (analyze.hpp's ModeSummary::trusted).
enum class HoverVerdict { kStable, kUnstable, kUntrusted };
const char* ToString(HoverVerdict verdict);  ///< "stable", "unstable", "untrusted"

struct ValidationRow {
  double by = 0.0;
  double fixed = 0.0, err_fixed = 0.0;  ///< the errors (PointResult::error) [m, or m·s]
  double schedule = 0.0, err_schedule = 0.0;
  double opt = 0.0, err_opt = 0.0;  ///< NaN when the row has no optimum
  /// The objectives where they differ from the errors (HasWeights), else NaN [the objective's].
  double objective_fixed = std::numeric_limits<double>::quiet_NaN();
  double objective_schedule = std::numeric_limits<double>::quiet_NaN();
  double objective_opt = std::numeric_limits<double>::quiet_NaN();
  RowStatus opt_status = RowStatus::kFailed;
  SampleSpread fixed_samples, schedule_samples, opt_samples;  ///< Monte Carlo only
  // The schedule's case against the acceptance limits (docs/model.md §12).
  bool in_domain = true;  ///< inside the schedule's domain; outside it is reported, not judged
  RunStatus status_schedule = RunStatus::kFailed;                     ///< its nominal run's
  double growth_schedule = std::numeric_limits<double>::quiet_NaN();  ///< (M59) [-]
  HoverVerdict hover = HoverVerdict::kUntrusted;
  double hover_rightmost = std::numeric_limits<double>::quiet_NaN();  ///< [1/s]
  /// The relative flag: the schedule's error within acceptance.relative_ratio of the optimum's or
  /// within relative_floor of it; false without an optimum inside the gain range.
  bool near_opt = false;
  bool passed = false;
  std::string reasons;  ///< why not, "" when passed: phrases joined by "; " (no commas)
  /// A schedule of several gains: the second and later gains in each case, in the grid's axis
  /// order (fixed: the scenario's own value; opt: NaN without an optimum). Empty for one gain.
  std::vector<double> more_fixed, more_schedule, more_opt;
};
/// The validation table: the values, each case's gain and error (its objective apart where the
/// objective has weights), the optimum's status, with Monte Carlo the samples' spreads, and the
/// schedule's acceptance: its run's status, growth, the hover verdict, the relative flag, pass,
/// fail or outside (the schedule's domain), and why; for a schedule of several gains, then each
/// further gain's fixed, scheduled and optimal value.
std::string ValidationCsv(const SweepGrid& grid, std::span<const ValidationRow> rows,
                          const TuningParams& tuning);
/// The same as columns: ValidationCsv is its Text().
CsvTable ValidationTable(const SweepGrid& grid, std::span<const ValidationRow> rows,
                         const TuningParams& tuning);

/// An adaptation table read back: the CSV `TableCsv` writes (rows whose status is not ok/at_bound
/// skipped with a warning), or a two-column form such as the article's `mass_kg,pz_opt_rpm_per_N`.
/// The first column names the scheduling variable, the column `<gain>_opt_<unit>` the gain.
struct AdaptationTable {
  const ParameterInfo* input = nullptr;   ///< the scheduling variable
  const ParameterInfo* output = nullptr;  ///< the gain
  std::vector<double> by;                 ///< the scheduling variable, strictly ascending
  std::vector<double> gains;              ///< the gain's optimum
  /// A table of several gains: the further gains, in the table's column order, and their optima.
  std::vector<const ParameterInfo*> more_outputs;
  std::vector<std::vector<double>> more_gains;
  /// Rows whose status is at_bound: the optimum lies at or beyond an end of the gain range, so the
  /// gain is a bound of the optimum, not the optimum.
  std::vector<bool> at_bound;
  std::vector<std::string> warnings;  ///< one line per skipped row
};

/// Parses the CSV text. Ok, or invalid with one line ("line 4: mass_kg: expected a number, got
/// 'x'").
/// Refused: no parameter's column first, no optimum column, non-finite or empty numbers in a used
/// row, values outside the parameters' valid ranges, the first column not strictly ascending,
/// fewer than 3 usable rows.
Status ParseAdaptationTable(std::string_view csv, AdaptationTable* table);

/// Removes the at_bound rows (unless `keep`) and returns the one-line warning about them ("" when
/// there are none): how many, their values, and whether they were excluded or kept.
std::string HandleAtBoundRows(AdaptationTable* table, bool keep);

}  // namespace tandemtune
