#include "tandemtune/engine/csv_tables.hpp"

#include <fmt/format.h>

#include <array>
#include <algorithm>
#include <charconv>
#include <cmath>
#include <limits>

#include "tandemtune/core/text.hpp"

namespace tandemtune {

std::vector<std::string_view> CsvLines(std::string_view csv) {
  std::vector<std::string_view> lines;
  for (std::size_t start = 0; start < csv.size();) {
    std::size_t end = csv.find('\n', start);
    if (end == std::string_view::npos) end = csv.size();
    std::string_view line = csv.substr(start, end - start);
    if (!line.empty() && line.back() == '\r') line.remove_suffix(1);
    lines.push_back(line);
    start = end + 1;
  }
  return lines;
}

std::vector<std::string_view> CsvCells(std::string_view line) {
  std::vector<std::string_view> cells;
  std::size_t start = 0;
  while (true) {
    const std::size_t comma = line.find(',', start);
    std::string_view cell = line.substr(start, comma - start);
    while (!cell.empty() && cell.front() == ' ') cell.remove_prefix(1);
    while (!cell.empty() && cell.back() == ' ') cell.remove_suffix(1);
    cells.push_back(cell);
    if (comma == std::string_view::npos) break;
    start = comma + 1;
  }
  return cells;
}

Status CsvNumber(std::string_view cell, double* value) {
  const auto [ptr, ec] = std::from_chars(cell.data(), cell.data() + cell.size(), *value);
  if (cell.empty()) return Status::Invalid("empty");
  if (ec != std::errc() || ptr != cell.data() + cell.size()) {
    return Status::Invalid(fmt::format("expected a number, got '{}'", Echo(cell)));
  }
  if (!std::isfinite(*value))
    return Status::Invalid(fmt::format("must be a finite number (got {})", Echo(cell)));
  return {};
}

namespace {

// A unit as it appears in a column name: "rpm/N" → "rpm_per_N", "N*s/m" → "N_s_per_m".
std::string UnitColumn(std::string_view unit) {
  std::string out;
  for (char c : unit) {
    if (c == '*') {
      out += '_';
    } else if (c == '/') {
      out += "_per_";
    } else if (c == '^' || c == ' ') {
      continue;
    } else {
      out += c;
    }
  }
  return out == "-" ? std::string() : out;
}

}  // namespace

ColumnName ColumnOf(const ParameterInfo& param) {
  const bool short_stem = param.key == "payload.mass" || param.key == "follower.p_z";
  return {short_stem ? ShortName(param.key) : std::string(param.key), UnitColumn(param.unit)};
}

std::string ColumnName::Plain() const {
  return unit.empty() ? stem : stem + "_" + unit;
}

std::string ColumnName::With(std::string_view what) const {
  return unit.empty() ? fmt::format("{}_{}", stem, what)
                      : fmt::format("{}_{}_{}", stem, what, unit);
}

std::string Cell(double v) {
  return std::isfinite(v) ? fmt::format("{}", v) : "";
}

std::string MetricColumnUnit(MetricKind metric) {
  return metric == MetricKind::kIae ? "m_s" : "m";
}

std::string CsvColumn::CellAt(std::size_t row) const {
  switch (kind) {
    case Kind::kNumber:
      return fmt::format("{}", numbers[row]);
    case Kind::kCell:
      return Cell(numbers[row]);
    case Kind::kInteger:
      // As FormatValue: beyond what a long long holds, the double it is.
      if (std::abs(numbers[row]) < 9.2e18) {
        return fmt::format("{}", static_cast<long long>(numbers[row]));
      }
      return fmt::format("{}", numbers[row]);
    case Kind::kText:
      break;
  }
  return texts[row];
}

CsvColumn& CsvTable::Add(std::string name, CsvColumn::Kind kind) {
  CsvColumn& c = columns.emplace_back();
  c.name = std::move(name);
  c.kind = kind;
  return c;
}

CsvColumn& CsvTable::AddValues(std::string name, const ParameterInfo& param) {
  return Add(std::move(name), param.type == ParamType::kChoice    ? CsvColumn::Kind::kText
                              : param.type == ParamType::kInteger ? CsvColumn::Kind::kInteger
                                                                  : CsvColumn::Kind::kNumber);
}

void CsvTable::AppendValue(CsvColumn& column, const ParameterInfo& param, double value) {
  if (column.kind == CsvColumn::Kind::kText) {
    column.texts.push_back(FormatValue(param, value));
  } else {
    column.numbers.push_back(value);
  }
}

std::size_t CsvTable::Rows() const {
  if (columns.empty()) return 0;
  const CsvColumn& c = columns.front();
  return c.kind == CsvColumn::Kind::kText ? c.texts.size() : c.numbers.size();
}

std::string CsvTable::Text() const {
  std::string csv;
  for (std::size_t j = 0; j < columns.size(); ++j) {
    if (j > 0) csv += ',';
    csv += columns[j].name;
  }
  csv += '\n';
  const std::size_t rows = Rows();
  for (std::size_t i = 0; i < rows; ++i) {
    for (std::size_t j = 0; j < columns.size(); ++j) {
      if (j > 0) csv += ',';
      csv += columns[j].CellAt(i);
    }
    csv += '\n';
  }
  return csv;
}

namespace {
using Kind = CsvColumn::Kind;
}  // namespace

CsvTable SweepTable(const SweepGrid& grid, std::span<const PointResult> points,
                    const TuningParams& tuning) {
  const MetricKind metric = tuning.metric;
  const bool weighted = HasWeights(tuning);
  const auto& axes = grid.axes();
  const std::string unit = MetricColumnUnit(metric);
  CsvTable t;
  t.Add(ColumnOf(*axes[0].param).Plain(), Kind::kNumber);
  t.Add(ColumnOf(*axes[1].param).Plain(), Kind::kNumber);
  t.Add("err_" + unit, Kind::kCell);
  t.Add("status", Kind::kText);
  for (const char* name : {"peak_abs_m", "max_m", "min_m", "rms_m", "iae_m_s", "final_m"}) {
    t.Add(name, Kind::kCell);
  }
  const std::size_t first_axis = t.columns.size();
  for (std::size_t a = 2; a < axes.size(); ++a) {
    t.AddValues(ColumnOf(*axes[a].param).Plain(), *axes[a].param);
  }
  // Monte Carlo (docs/robust.md): err_ holds the error over the samples, the metric columns the
  // nominal model's run, and these the samples' summary.
  const bool monte_carlo =
      std::any_of(points.begin(), points.end(), [](const PointResult& p) { return p.samples > 0; });
  const bool effort = std::any_of(points.begin(), points.end(), [](const PointResult& p) {
    return !std::isnan(p.metrics.effort);
  });
  const bool tilt = std::any_of(points.begin(), points.end(),
                                [](const PointResult& p) { return !std::isnan(p.metrics.tilt); });
  if (effort)
    t.Add("effort_rpm_per_s", Kind::kCell);       // the nominal run's, with tuning.effort_weight
  if (tilt) t.Add("tilt_peak_rad", Kind::kCell);  // ... with tuning.tilt_weight
  if (monte_carlo) {
    t.Add("samples", Kind::kInteger);
    t.Add("samples_ok", Kind::kInteger);
    for (const char* what : {"mean", "median", "p95", "worst"}) {
      t.Add(fmt::format("err_{}_{}", what, unit), Kind::kCell);
    }
  }
  if (weighted) t.Add("objective", Kind::kCell);  // w_m J + w_e E + w_t tilt (M56), in J's unit
  std::vector<std::size_t> at(axes.size());
  for (std::size_t i = 0; i < grid.size(); ++i) {
    grid.Coordinates(i, at.data());
    const PointResult& r = points[i];
    const Metrics& m = r.metrics;
    std::vector<CsvColumn>& c = t.columns;
    c[0].numbers.push_back(axes[0].values[at[0]]);
    c[1].numbers.push_back(axes[1].values[at[1]]);
    c[2].numbers.push_back(r.error);
    c[3].texts.emplace_back(ToString(r.status));
    std::size_t j = 4;
    for (double v : {m.peak_abs, m.max, m.min, m.rms, m.iae, m.final_value}) {
      c[j++].numbers.push_back(v);
    }
    for (std::size_t a = 2; a < axes.size(); ++a) {
      CsvTable::AppendValue(c[first_axis + a - 2], *axes[a].param, axes[a].values[at[a]]);
    }
    j = first_axis + axes.size() - 2;
    if (effort) c[j++].numbers.push_back(m.effort);
    if (tilt) c[j++].numbers.push_back(m.tilt);
    if (monte_carlo) {
      for (double v : {static_cast<double>(r.samples), static_cast<double>(r.samples_ok),
                       r.sample_mean, r.sample_median, r.sample_p95, r.sample_worst}) {
        c[j++].numbers.push_back(v);
      }
    }
    if (weighted) c[j++].numbers.push_back(r.objective);
  }
  return t;
}

std::string SweepCsv(const SweepGrid& grid, std::span<const PointResult> points,
                     const TuningParams& tuning) {
  return SweepTable(grid, points, tuning).Text();
}

CsvTable AdaptationTableColumns(const SweepGrid& grid, std::span<const TableRow> rows,
                                const TuningParams& tuning) {
  const bool weighted = HasWeights(tuning);
  const ColumnName by = ColumnOf(*grid.axes()[0].param), gain = ColumnOf(*grid.axes()[1].param);
  const std::string err = MetricColumnUnit(tuning.metric);
  CsvTable t;
  t.Add(by.Plain(), Kind::kNumber);
  t.Add(gain.With("grid"), Kind::kCell);
  t.Add("err_grid_" + err, Kind::kCell);
  t.Add(gain.With("opt"), Kind::kCell);
  t.Add("err_opt_" + err, Kind::kCell);
  t.Add("evals", Kind::kInteger);
  t.Add("status", Kind::kText);
  t.Add("nlopt_result", Kind::kText);
  // docs/optimize.md: a table of several gains appends each further gain's grid and refined value.
  const std::size_t more = grid.axes().size() - 2;
  for (std::size_t a = 0; a < more; ++a) {
    const ColumnName g = ColumnOf(*grid.axes()[2 + a].param);
    t.Add(g.With("grid"), Kind::kCell);
    t.Add(g.With("opt"), Kind::kCell);
  }
  if (weighted) {  // (M56), in J's unit
    t.Add("objective_grid", Kind::kCell);
    t.Add("objective_opt", Kind::kCell);
  }
  // docs/optimize.md, "Constraints": the one that holds the optimum, and each set one's value.
  const bool constrained = HasConstraints(tuning);
  const std::array<double, kConstraints> limits = ConstraintLimits(tuning);
  static constexpr const char* kValues[kConstraints] = {"tilt_opt_rad", "rotor_rate_opt_rpm_per_s",
                                                        "phase_margin_opt_deg"};
  if (constrained) {
    t.Add("active_constraint", Kind::kText);
    for (std::size_t i = 0; i < kConstraints; ++i) {
      if (limits[i] > 0.0) t.Add(kValues[i], Kind::kNumber);
    }
  }
  constexpr double kNone = std::numeric_limits<double>::quiet_NaN();
  for (const TableRow& r : rows) {
    const bool numbers = HasOptimum(r.status);
    std::vector<CsvColumn>& c = t.columns;
    c[0].numbers.push_back(r.by);
    std::size_t j = 1;
    for (double v : {r.gain_grid, r.error_grid, r.gain_opt, r.error_opt}) {
      c[j++].numbers.push_back(numbers ? v : kNone);
    }
    c[j++].numbers.push_back(r.evals);
    c[j++].texts.emplace_back(ToString(r.status));
    c[j++].texts.emplace_back(numbers ? r.nlopt_name : "");
    for (std::size_t a = 0; a < more; ++a) {
      const bool known = numbers && a < r.more_grid.size() && a < r.more_opt.size();
      c[j++].numbers.push_back(known ? r.more_grid[a] : kNone);
      c[j++].numbers.push_back(known ? r.more_opt[a] : kNone);
    }
    if (weighted) {
      c[j++].numbers.push_back(numbers ? r.err_grid : kNone);
      c[j++].numbers.push_back(numbers ? r.err_opt : kNone);
    }
    if (constrained) {
      c[j++].texts.emplace_back(numbers ? ToString(r.active) : "");
      for (std::size_t i = 0; i < kConstraints; ++i) {
        if (limits[i] > 0.0) c[j++].numbers.push_back(numbers ? r.constraints.value[i] : kNone);
      }
    }
  }
  return t;
}

std::string TableCsv(const SweepGrid& grid, std::span<const TableRow> rows,
                     const TuningParams& tuning) {
  return AdaptationTableColumns(grid, rows, tuning).Text();
}

const char* ToString(HoverVerdict verdict) {
  switch (verdict) {
    case HoverVerdict::kStable:
      return "stable";
    case HoverVerdict::kUnstable:
      return "unstable";
    case HoverVerdict::kUntrusted:
      break;
  }
  return "untrusted";
}

CsvTable ValidationTable(const SweepGrid& grid, std::span<const ValidationRow> rows,
                         const TuningParams& tuning) {
  const ColumnName by = ColumnOf(*grid.axes()[0].param), gain = ColumnOf(*grid.axes()[1].param);
  const std::string err = MetricColumnUnit(tuning.metric);
  const bool weighted = HasWeights(tuning);
  // Monte Carlo (docs/robust.md): each case's median, 95th percentile and worst over the samples.
  const bool monte_carlo = std::any_of(
      rows.begin(), rows.end(), [](const ValidationRow& r) { return r.fixed_samples.samples > 0; });
  CsvTable t;
  t.Add(by.Plain(), Kind::kNumber);
  t.Add(gain.With("fixed"), Kind::kNumber);
  t.Add("err_fixed_" + err, Kind::kCell);
  t.Add(gain.With("schedule"), Kind::kNumber);
  t.Add("err_schedule_" + err, Kind::kCell);
  t.Add(gain.With("opt"), Kind::kCell);
  t.Add("err_opt_" + err, Kind::kCell);
  t.Add("opt_status", Kind::kText);
  if (monte_carlo) {
    for (const char* c : {"fixed", "schedule", "opt"}) {
      for (const char* what : {"median", "p95", "worst"}) {
        t.Add(fmt::format("err_{}_{}_{}", c, what, err), Kind::kCell);
      }
    }
  }
  if (weighted) {
    for (const char* c : {"objective_fixed", "objective_schedule", "objective_opt"}) {
      t.Add(c, Kind::kCell);
    }
  }
  // docs/model.md §12: the schedule's case against the acceptance limits.
  t.Add("status_schedule", Kind::kText);
  t.Add("growth_schedule", Kind::kCell);
  for (const char* c : {"hover_schedule", "near_opt", "acceptance", "acceptance_reason"}) {
    t.Add(c, Kind::kText);
  }
  // A schedule of several gains: each further gain's three values at the end, in axis order.
  for (std::size_t a = 2; a < grid.axes().size(); ++a) {
    const ColumnName more = ColumnOf(*grid.axes()[a].param);
    t.Add(more.With("fixed"), Kind::kNumber);
    t.Add(more.With("schedule"), Kind::kNumber);
    t.Add(more.With("opt"), Kind::kCell);
  }
  for (const ValidationRow& row : rows) {
    std::vector<CsvColumn>& c = t.columns;
    std::size_t j = 0;
    for (double v :
         {row.by, row.fixed, row.err_fixed, row.schedule, row.err_schedule, row.opt, row.err_opt}) {
      c[j++].numbers.push_back(v);
    }
    c[j++].texts.emplace_back(ToString(row.opt_status));
    if (monte_carlo) {
      for (const SampleSpread* s : {&row.fixed_samples, &row.schedule_samples, &row.opt_samples}) {
        for (double v : {s->median, s->p95, s->worst}) c[j++].numbers.push_back(v);
      }
    }
    if (weighted) {
      for (double v : {row.objective_fixed, row.objective_schedule, row.objective_opt}) {
        c[j++].numbers.push_back(v);
      }
    }
    std::string reasons = row.reasons;
    std::replace(reasons.begin(), reasons.end(), ',', ';');  // one cell
    c[j++].texts.emplace_back(ToString(row.status_schedule));
    c[j++].numbers.push_back(row.growth_schedule);
    c[j++].texts.emplace_back(ToString(row.hover));
    c[j++].texts.emplace_back(std::isfinite(row.err_opt) && row.opt_status == RowStatus::kOk
                                  ? (row.near_opt ? "yes" : "no")
                                  : "");
    c[j++].texts.emplace_back(!row.in_domain ? "outside" : row.passed ? "pass" : "fail");
    c[j++].texts.push_back(std::move(reasons));
    for (std::size_t k = 0; k < row.more_schedule.size(); ++k) {
      c[j++].numbers.push_back(row.more_fixed[k]);
      c[j++].numbers.push_back(row.more_schedule[k]);
      c[j++].numbers.push_back(row.more_opt[k]);
    }
  }
  return t;
}

std::string ValidationCsv(const SweepGrid& grid, std::span<const ValidationRow> rows,
                          const TuningParams& tuning) {
  return ValidationTable(grid, rows, tuning).Text();
}

Status ParseAdaptationTable(std::string_view csv, AdaptationTable* out) {
  AdaptationTable table;
  const std::vector<std::string_view> lines = CsvLines(csv);
  if (lines.empty() || lines[0].empty()) return Status::Invalid("line 1: expected a header row");
  const std::vector<std::string_view> header = CsvCells(lines[0]);
  // The scheduling variable is the first column; the gain, the parameter whose optimum column is
  // there.
  // A table of several gains (docs/optimize.md) has one optimum column per gain, in its order.
  long status_col = -1;
  std::vector<std::size_t> gain_cols;
  std::vector<const ParameterInfo*> outputs;
  for (const ParameterInfo& p : ScenarioParameters()) {
    if (p.type == ParamType::kChoice) continue;
    if (header[0] == ColumnOf(p).Plain()) table.input = &p;
  }
  for (std::size_t i = 1; i < header.size(); ++i) {
    for (const ParameterInfo& p : ScenarioParameters()) {
      if (p.type != ParamType::kChoice && header[i] == ColumnOf(p).With("opt")) {
        gain_cols.push_back(i);
        outputs.push_back(&p);
        break;
      }
    }
  }
  if (!outputs.empty()) table.output = outputs.front();
  for (std::size_t i = 1; i < outputs.size(); ++i) {
    table.more_outputs.push_back(outputs[i]);
    table.more_gains.emplace_back();
  }
  const long gain_col = gain_cols.empty() ? -1 : static_cast<long>(gain_cols.front());
  for (std::size_t i = 0; i < header.size(); ++i) {
    if (header[i] == "status") status_col = static_cast<long>(i);
  }
  if (table.input == nullptr) {
    return Status::Invalid(
        fmt::format("line 1: the first column '{}' names no scenario parameter (as 'mass_kg' does)",
                    Echo(header[0])));
  }
  if (table.output == nullptr) {
    return Status::Invalid("line 1: no column of a parameter's optimum (as 'pz_opt_rpm_per_N')");
  }
  const std::string in_name = ColumnOf(*table.input).Plain();
  const std::string out_name = ColumnOf(*table.output).With("opt");
  for (std::size_t i = 1; i < lines.size(); ++i) {
    if (lines[i].empty()) continue;
    const std::vector<std::string_view> cells = CsvCells(lines[i]);
    const std::size_t line = i + 1;
    if (cells.size() != header.size()) {
      return Status::Invalid(
          fmt::format("line {}: has {} cells, the header {}", line, cells.size(), header.size()));
    }
    double by = 0.0, gain = 0.0;
    if (Status p = CsvNumber(cells[0], &by); !p.ok()) {
      return p.WithContext(fmt::format("line {}: {}", line, in_name));
    }
    if (status_col >= 0) {
      const std::string_view status = cells[static_cast<std::size_t>(status_col)];
      if (status != "ok" && status != "at_bound") {
        table.warnings.push_back(fmt::format("line {}: {} {} {} has status '{}'; skipped", line,
                                             ShortName(table.input->key), by, table.input->unit,
                                             Echo(status)));
        continue;
      }
    }
    if (Status p = CheckValue(*table.input, by); !p.ok()) {
      return p.WithContext(fmt::format("line {}: {}", line, in_name));
    }
    if (Status p = CsvNumber(cells[static_cast<std::size_t>(gain_col)], &gain); !p.ok()) {
      return p.WithContext(fmt::format("line {}: {}", line, out_name));
    }
    if (Status p = CheckValue(*table.output, gain); !p.ok()) {
      return p.WithContext(fmt::format("line {}: {}", line, out_name));
    }
    if (!table.by.empty() && !(by > table.by.back())) {
      return Status::Invalid(
          fmt::format("line {}: {}: values must be strictly ascending ({} after {})", line, in_name,
                      by, table.by.back()));
    }
    for (std::size_t k = 1; k < gain_cols.size(); ++k) {
      double more = 0.0;
      const std::string column = ColumnOf(*outputs[k]).With("opt");
      if (Status p = CsvNumber(cells[gain_cols[k]], &more); !p.ok()) {
        return p.WithContext(fmt::format("line {}: {}", line, column));
      }
      if (Status p = CheckValue(*outputs[k], more); !p.ok()) {
        return p.WithContext(fmt::format("line {}: {}", line, column));
      }
      table.more_gains[k - 1].push_back(more);
    }
    table.by.push_back(by);
    table.gains.push_back(gain);
    table.at_bound.push_back(status_col >= 0 &&
                             cells[static_cast<std::size_t>(status_col)] == "at_bound");
  }
  if (table.by.size() < 3) {
    return Status::Invalid(fmt::format("needs at least 3 usable rows (has {})", table.by.size()));
  }
  *out = std::move(table);
  return {};
}

std::string HandleAtBoundRows(AdaptationTable* table, bool keep) {
  std::vector<double> bound;
  AdaptationTable kept;
  kept.input = table->input;
  kept.output = table->output;
  kept.more_outputs = table->more_outputs;
  kept.more_gains.resize(table->more_gains.size());
  for (std::size_t i = 0; i < table->by.size(); ++i) {
    if (table->at_bound[i]) bound.push_back(table->by[i]);
    if (table->at_bound[i] && !keep) continue;
    kept.by.push_back(table->by[i]);
    kept.gains.push_back(table->gains[i]);
    for (std::size_t k = 0; k < kept.more_gains.size(); ++k) {
      kept.more_gains[k].push_back(table->more_gains[k][i]);
    }
    kept.at_bound.push_back(table->at_bound[i]);
  }
  if (bound.empty()) return {};
  std::string values;
  for (std::size_t i = 0; i < bound.size() && i < 8; ++i) {
    values += fmt::format("{}{}", i == 0 ? "" : ", ", bound[i]);
  }
  if (bound.size() > 8) values += ", ...";
  kept.warnings = std::move(table->warnings);
  if (!keep) *table = std::move(kept);
  return fmt::format(
      "{} {} at_bound ({} {}): the optimum lies at or beyond an end of the gain range, so the "
      "gain there is only a bound; {}",
      bound.size(), bound.size() == 1 ? "row is" : "rows are", values, table->input->unit,
      keep ? fmt::format("kept ({})", Field("keep_at_bound"))
           : fmt::format("excluded ({} keeps them)", Field("keep_at_bound")));
}

}  // namespace tandemtune
