#include "tandemtune/engine/jobs.hpp"

#include <fmt/format.h>

#include <chrono>
#include <cmath>
#include <limits>
#include <nlohmann/json.hpp>

#include "stages.hpp"
#include "tandemtune/core/internal/hash.hpp"
#include "tandemtune/core/scenario_yaml.hpp"
#include "tandemtune/core/spectrum.hpp"
#include "tandemtune/core/text.hpp"
#include "tandemtune/core/uncertainty.hpp"
#include "tandemtune/core/version.hpp"
#include "tandemtune/engine/analyze.hpp"
#include "tandemtune/engine/fit_schedule.hpp"

namespace tandemtune {
namespace {

double Seconds(std::chrono::steady_clock::time_point since) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - since).count();
}

// Everything that determines the result files, for the store's key (docs/reliability.md).
std::string Key(const std::string& command, const GridJob& job, const std::string& extra) {
  return HashText(fmt::format("tandemtune {} {}\n{}{}{}", kVersion, command,
                              ScenarioToYaml(job.base), job.grid.Describe(), extra));
}

std::string RefineKey(const RefineOptions& r) {
  return fmt::format("refine {} {:.17g} {:.17g} {}\n", static_cast<int>(r.algorithm), r.xtol_abs,
                     r.ftol_abs, r.max_evals);
}

stages::Context MakeContext(ResultStore& store, const JobContext& c, JobSummary* summary) {
  return stages::Context{store,
                         c.distributor != nullptr ? *c.distributor : OneProcess(),
                         c.stop,
                         c.progress,
                         &c.on_point,
                         c.threads,
                         &summary->warnings};
}

void CountSweep(const stages::PointStage& stage, double wall, JobSummary* s) {
  s->computed_points = stage.computed;
  s->resumed_points = stage.resumed;
  s->rhs_evals = stage.rhs_evals;
  s->sweep_wall_s = wall;
}

}  // namespace

double JobMemoryBytes(std::size_t points) {
  // A PointResult (~80 bytes), its record held as text (~200) and its CSV row (~200), with room
  // for the containers' slack.
  return 640.0 * static_cast<double>(points);
}

Status CheckMemory(std::string_view what, double bytes, double limit) {
  if (bytes <= limit) return {};
  return Status::Invalid(
      fmt::format("{}: needs an estimated {:.1f} GiB of memory, more than the limit of {:.0f} GiB "
                  "(docs/reliability.md); split it into smaller runs",
                  what, bytes / (1u << 30), limit / (1u << 30)));
}

std::string SweepJobKey(const GridJob& job) {
  return Key("sweep", job, "");
}

std::size_t SweepJobRecords(const GridJob& job) {
  return job.grid.size();
}

SweepJobResult RunSweepJob(const GridJob& job, ResultStore& store, const JobContext& context) {
  SweepJobResult result;
  JobSummary& s = result.summary;
  for (const std::string& w : store.warnings()) s.warnings.push_back(w);
  stages::Context c = MakeContext(store, context, &s);
  const auto start = std::chrono::steady_clock::now();
  stages::PointStage stage = stages::Sweep(job.base, job.grid, "sweep", c);
  CountSweep(stage, Seconds(start), &s);
  s.wall_s = s.sweep_wall_s;
  s.total = job.grid.size();
  s.done = stage.resumed + stage.computed;
  s.interrupted = stage.interrupted;
  result.points = std::move(stage.points);
  if (!s.interrupted) result.csv = SweepCsv(job.grid, result.points, job.base.tuning);
  return result;
}

std::string TableJobKey(const GridJob& job, const RefineOptions& refine) {
  return Key("table", job, RefineKey(refine));
}

std::size_t TableJobRecords(const GridJob& job) {
  return job.grid.size() + job.grid.axes()[0].values.size();
}

TableJobResult RunTableJob(const GridJob& job, const RefineOptions& refine, ResultStore& store,
                           const JobContext& context) {
  TableJobResult result;
  JobSummary& s = result.summary;
  for (const std::string& w : store.warnings()) s.warnings.push_back(w);
  stages::Context c = MakeContext(store, context, &s);
  const std::size_t rows = job.grid.axes()[0].values.size();
  s.total = job.grid.size() + rows;
  const auto start = std::chrono::steady_clock::now();
  stages::PointStage sweep = stages::Sweep(job.base, job.grid, "sweep ", c);
  CountSweep(sweep, Seconds(start), &s);
  s.done = sweep.resumed + sweep.computed;
  result.points = std::move(sweep.points);
  if (sweep.interrupted) {
    s.interrupted = true;
    return result;
  }
  stages::RowStage refined = stages::Refine(job.base, job.grid, result.points, refine, c);
  s.done = job.grid.size() + refined.resumed + refined.refined;
  s.resumed_rows = refined.resumed;
  s.refine_wall_s = refined.wall_s;
  s.wall_s = Seconds(start);
  result.rows = std::move(refined.rows);
  if (refined.interrupted) {
    s.interrupted = true;
    return result;
  }
  for (const TableRow& r : result.rows) s.refine_evals += r.evals;
  result.csv = TableCsv(job.grid, result.rows, job.base.tuning);
  result.sweep_csv = SweepCsv(job.grid, result.points, job.base.tuning);
  return result;
}

std::string DefaultValidationRange(double lo, double hi) {
  const double step = (hi - lo) / 50.0;
  return fmt::format("{}:{}:{}", lo + step, step, hi);
}

Status PrepareValidation(const ScheduleSet& set, const std::optional<std::string>& fixed,
                         GridRequest* grid, ValidateOptions* options) {
  const ScheduleModel& model = set.gains.front();
  if (Status s = ParseFixedGain(model, fixed, &options->fixed); !s.ok()) return s;
  grid->table = true;
  grid->expect_by = FindParameter(model.input_key);
  grid->expect_gain = FindParameter(model.output_key);
  grid->default_masses = DefaultValidationRange(model.domain_min, model.domain_max);
  grid->expect_more_gains.clear();
  for (std::size_t k = 1; k < set.gains.size(); ++k) {  // a schedule of several gains
    grid->expect_more_gains.push_back(FindParameter(set.gains[k].output_key));
  }
  return {};
}

std::string ValidateJobKey(const GridJob& job, const std::string& model_text,
                           const ValidateOptions& options) {
  return Key(
      "validate", job,
      fmt::format("validate {:.17g}\n{}{}", options.fixed, model_text, RefineKey(options.refine)));
}

std::size_t ValidateJobRecords(const GridJob& job) {
  // A row and the fixed-gain and schedule runs per value; with Monte Carlo the optimum's too.
  const std::size_t per_value = IsMonteCarlo(job.base) ? 4 : 3;
  return job.grid.size() + per_value * job.grid.axes()[0].values.size();
}

namespace {

// The validation's lines (ValidateJobResult::verdict): the acceptance verdict, the values outside
// the domain, the relative flag, the at_bound rows, the samples' spread, the fixed gain.
std::string ValidationVerdict(const ValidateJobResult& result, const GridJob& job,
                              const ScheduleModel& model, const ValidateOptions& options) {
  const SweepAxis& by_axis = job.grid.axes()[0];
  const SweepAxis& gain_axis = job.grid.axes()[1];
  const std::string unit(by_axis.param->unit);
  const bool masses = by_axis.param->key == "payload.mass";
  const std::string what = masses ? "masses" : "values", one = masses ? "mass" : "value";
  const AcceptanceSummary& a = result.acceptance;
  const MetricKind metric = job.base.tuning.metric;
  const std::string label = MetricLabel(metric);
  // In millimetres (or mm·s for the IAE): the numbers an engineer reads.
  const std::string mm = metric == MetricKind::kIae ? "mm*s" : "mm";
  std::string v = "acceptance: " + AcceptanceHeadline(a, what);
  if (a.passed) {
    v += fmt::format(
        ": {} at most {:.4g} {} (at {} {}) within acceptance.max_error {} {}; every nominal run "
        "ends ok; no error's envelope grows beyond {}; {}\n",
        a.judged_label, a.worst_error, a.unit, a.worst_error_at, unit, a.limits.max_error, a.unit,
        a.limits.max_growth,
        a.untrusted_hover == 0
            ? "stable at hover"
            : fmt::format("stable at hover where the linearisation can be judged ({} of {})",
                          a.judged - a.untrusted_hover, a.judged));
  } else if (a.judged > 0) {
    v += ":";
    for (std::size_t i = 0; i < a.failures.size() && i < 3; ++i) {
      v += fmt::format("{} at {} {}: {}", i == 0 ? "" : ";", a.failures[i].by, unit,
                       a.failures[i].reasons);
    }
    if (a.failures.size() > 3) v += fmt::format("; and {} more", a.failures.size() - 3);
    v += "\n";
  } else {
    v += "\n";
  }
  if (a.outside > 0) {
    std::vector<double> outside;
    for (const ValidationRow& r : result.rows) {
      if (!r.in_domain) outside.push_back(r.by);
    }
    v += fmt::format(
        "{} {} outside the schedule's domain [{}, {}] {} ({}{} {}): reported apart in {}, not "
        "judged\n",
        a.outside, a.outside == 1 ? one : what, model.domain_min, model.domain_max, unit,
        outside.front(), outside.size() > 1 ? fmt::format(" to {}", outside.back()) : "", unit,
        options.values_label.empty() ? "the table" : "validate.csv");
  }
  // The relative comparison with the per-value optimum: a flag beside the verdict.
  const AcceptanceParams& limits = job.base.acceptance;
  double worst_ratio = 0.0, worst_excess = 0.0, worst_at = 0.0, bound_ratio = 0.0;
  std::vector<double> bound_values;
  for (const ValidationRow& r : result.rows) {
    if (!r.in_domain || !HasOptimum(r.opt_status) || !std::isfinite(r.err_schedule)) continue;
    const double ratio = r.err_schedule / r.err_opt;
    if (r.opt_status == RowStatus::kAtBound) {
      // The optimum lies at or beyond the end of the gain range: err_opt is only the best the
      // range allows, a bound of what is reachable, not the optimum.
      bound_values.push_back(r.by);
      bound_ratio = std::max(bound_ratio, ratio);
      continue;
    }
    if (ratio > worst_ratio) {
      worst_ratio = ratio;
      worst_at = r.by;
    }
    worst_excess = std::max(worst_excess, r.err_schedule - r.err_opt);
  }
  if (a.compared > 0) {
    v += fmt::format(
        "beside it, {} with the schedule near the per-{} optimum (within {:.4g} % or {:.4g} {}) "
        "at {} of {} {}; worst ratio {:.3f} at {} {}, worst excess {:.3f} {}\n",
        label, one, 100.0 * (limits.relative_ratio - 1.0), 1000.0 * limits.relative_floor, mm,
        a.near_optimum, a.compared, what, worst_ratio, worst_at, unit, 1000 * worst_excess, mm);
  } else {
    v += fmt::format(
        "beside it, {}: at no {} does the per-{} optimum lie inside the gain range, so there is "
        "no optimum to compare the schedule with; widen the gain range\n",
        label, one, one);
  }
  if (!bound_values.empty()) {
    const std::string where = bound_values.size() == 1
                                  ? fmt::format("at 1 {}{} ({} {})", a.compared > 0 ? "more " : "",
                                                one, bound_values.front(), unit)
                                  : fmt::format("at {}{} {} ({} to {} {})", bound_values.size(),
                                                a.compared > 0 ? " more" : "", what,
                                                bound_values.front(), bound_values.back(), unit);
    v += fmt::format(
        "{} the per-{} optimum lies at the end of the gain range (at_bound): it is only the best "
        "the range allows, a bound of what is reachable; there the schedule gives {:.3f} times "
        "that bound\n",
        where, one, bound_ratio);
  }
  const ValidationRow& last = result.rows.back();
  if (IsMonteCarlo(job.base)) {
    const auto mm_of = [](double x) {
      return std::isfinite(x) ? fmt::format("{:.2f}", 1000 * x) : "-";
    };
    v += fmt::format(
        "at {} {} over {} samples, 95th percentile: fixed {} {}, schedule {} {}, optimum {} {}\n",
        last.by, unit, last.fixed_samples.samples, mm_of(last.fixed_samples.p95), mm,
        mm_of(last.schedule_samples.p95), mm, mm_of(last.opt_samples.p95), mm);
  }
  const double gain_ratio = last.err_fixed / last.err_schedule;
  v += fmt::format("at {} {}: fixed {} = {} gives {:.2f} {}, the schedule {:.2f} {} ({:.1f}x {})\n",
                   last.by, unit, Symbol(gain_axis.param->key), options.fixed,
                   1000 * last.err_fixed, mm, 1000 * last.err_schedule, mm,
                   gain_ratio >= 1.0 ? gain_ratio : 1.0 / gain_ratio,
                   gain_ratio >= 1.0 ? "smaller" : "larger");
  return v;
}

}  // namespace

ValidateJobResult RunValidateJob(const GridJob& job, const ScheduleSet& set,
                                 const ValidateOptions& options, ResultStore& store,
                                 const JobContext& context, std::string* error) {
  const ScheduleModel& model = set.gains.front();
  const double fixed = options.fixed;
  const RefineOptions& refine = options.refine;
  ValidateJobResult result;
  JobSummary& s = result.summary;
  const SweepAxis& by_axis = job.grid.axes()[0];
  const SweepAxis& gain_axis = job.grid.axes()[1];
  const std::vector<double>& values = by_axis.values;
  const std::string unit(by_axis.param->unit);
  const bool masses = by_axis.param->key == "payload.mass";
  const std::string what = masses ? "masses" : "values", one = masses ? "mass" : "value";
  // The schedule holds its end values outside its domain: say so once, not per value.
  std::size_t outside = 0;
  double first_outside = 0.0, last_outside = 0.0;
  for (double v : values) {
    if (v < model.domain_min || v > model.domain_max) {
      if (outside++ == 0) first_outside = v;
      last_outside = v;
    }
  }
  if (outside > 0) {
    s.warnings.push_back(fmt::format(
        "{}{} of the {} {} ({} to {} {}) lie outside the model's domain [{}, {}] {}; the schedule "
        "holds its value at the nearer end there",
        options.values_label.empty() ? "" : options.values_label + ": ", outside, values.size(),
        what, first_outside, last_outside, unit, model.domain_min, model.domain_max, unit));
  }
  for (const std::string& w : store.warnings()) s.warnings.push_back(w);
  // The runs with the fixed gain and with the schedule, two per value; with Monte Carlo, after
  // them, one per value at its optimum once the refinement has found it, for its samples' spread.
  const bool monte_carlo = IsMonteCarlo(job.base);
  const std::size_t n = values.size();
  std::vector<Scenario> runs;
  const GainSchedule schedule = FlownSchedule(set);
  result.rows.resize(values.size());
  for (std::size_t i = 0; i < values.size(); ++i) {
    ValidationRow& row = result.rows[i];
    row.by = values[i];
    row.fixed = fixed;
    row.schedule = model.Evaluate(values[i]);
    // A schedule of several gains: the fixed case keeps the further gains at the scenario's
    // values (the unscheduled controller), the schedule's case sets every gain.
    for (std::size_t k = 1; k < set.gains.size(); ++k) {
      const ParameterInfo& more = *job.grid.axes()[k + 1].param;
      row.more_fixed.push_back(more.get(job.base));
      row.more_schedule.push_back(set.gains[k].Evaluate(values[i]));
    }
    for (std::size_t k = 0; k < set.gains.size(); ++k) {
      const ParameterInfo& g = *job.grid.axes()[k + 1].param;
      const double value = k == 0 ? row.schedule : row.more_schedule[k - 1];
      if (!CheckValue(g, value).ok()) {
        *error = fmt::format("the schedule gives {} = {} at {} {}, not a valid gain", g.key, value,
                             values[i], unit);
        return result;
      }
    }
    Scenario scenario = job.base;
    by_axis.param->set(scenario, values[i]);
    gain_axis.param->set(scenario, fixed);
    runs.push_back(scenario);
    schedule.Apply(values[i], scenario);
    runs.push_back(scenario);
  }
  stages::Context c = MakeContext(store, context, &s);
  const auto start = std::chrono::steady_clock::now();
  s.total = job.grid.size() + n + (monte_carlo ? 3 : 2) * n;
  stages::PointStage sweep = stages::Sweep(job.base, job.grid, "sweep  ", c);
  CountSweep(sweep, Seconds(start), &s);
  s.done = sweep.resumed + sweep.computed;
  if (sweep.interrupted) {
    s.interrupted = true;
    return result;
  }
  const stages::RowStage refined = stages::Refine(job.base, job.grid, sweep.points, refine, c);
  s.done = job.grid.size() + refined.resumed + refined.refined;
  s.resumed_rows = refined.resumed;
  s.refine_wall_s = refined.wall_s;
  if (refined.interrupted) {
    s.interrupted = true;
    return result;
  }
  for (std::size_t i = 0; i < n && monte_carlo; ++i) {
    Scenario at_optimum = runs[2 * i];  // at the fixed gain where there is no optimum (unused)
    if (HasOptimum(refined.rows[i].status)) {
      gain_axis.param->set(at_optimum, refined.rows[i].gain_opt);
      for (std::size_t k = 1; k < set.gains.size(); ++k) {
        job.grid.axes()[k + 1].param->set(at_optimum, refined.rows[i].more_opt[k - 1]);
      }
    }
    runs.push_back(at_optimum);
  }
  // docs/robust.md: with a mass estimate, each sample's schedule run takes its gains at the mass
  // the follower is told or reads, m̂_P, not the true one; the nominal run knows the mass.
  std::vector<const GainSchedule*> schedules(runs.size(), nullptr);
  if (masses && FliesEstimatedMass(job.base)) {
    for (std::size_t i = 0; i < n; ++i) schedules[2 * i + 1] = &schedule;
  }
  const stages::PointStage compare = stages::List(runs, "compare", c, schedules);
  s.done = job.grid.size() + values.size() + compare.resumed + compare.computed;
  if (compare.interrupted) {
    s.interrupted = true;
    return result;
  }
  // Monte Carlo (docs/robust.md): a case's median, 95th percentile and worst over its samples.
  const auto spread = [](const PointResult& p) {
    return SampleSpread{p.samples, p.sample_median, p.sample_p95, p.sample_worst};
  };
  const TuningParams& tuning = job.base.tuning;
  const AcceptanceParams& limits = job.base.acceptance;
  const bool weighted = HasWeights(tuning);
  const double nan = std::numeric_limits<double>::quiet_NaN();
  for (std::size_t i = 0; i < values.size(); ++i) {
    ValidationRow& row = result.rows[i];
    const TableRow& r = refined.rows[i];
    const bool has_opt = HasOptimum(r.status);
    const PointResult& at_fixed = compare.points[2 * i];
    const PointResult& at_schedule = compare.points[2 * i + 1];
    row.err_fixed = at_fixed.error;
    row.err_schedule = at_schedule.error;
    if (weighted) {
      row.objective_fixed = at_fixed.objective;
      row.objective_schedule = at_schedule.objective;
      row.objective_opt = has_opt ? r.err_opt : nan;
    }
    if (monte_carlo) {
      row.fixed_samples = spread(at_fixed);
      row.schedule_samples = spread(at_schedule);
      if (has_opt) row.opt_samples = spread(compare.points[2 * n + i]);
    }
    row.opt = has_opt ? r.gain_opt : nan;
    for (std::size_t k = 1; k < set.gains.size(); ++k) {
      row.more_opt.push_back(has_opt ? r.more_opt[k - 1] : nan);
    }
    row.err_opt = has_opt ? r.error_opt : nan;
    row.opt_status = r.status;
    row.in_domain = values[i] >= model.domain_min && values[i] <= model.domain_max;
    row.status_schedule = at_schedule.status;
    row.growth_schedule = at_schedule.metrics.growth;
    const ModeSummary hover = LinearModes(runs[2 * i + 1], kNeutralRate);
    row.hover = !hover.trusted ? HoverVerdict::kUntrusted
                : hover.stable ? HoverVerdict::kStable
                               : HoverVerdict::kUnstable;
    row.hover_rightmost = hover.trusted ? hover.rightmost_real : nan;
    row.near_opt = has_opt && std::isfinite(row.err_schedule) &&
                   (row.err_schedule <= limits.relative_ratio * row.err_opt ||
                    row.err_schedule - row.err_opt <= limits.relative_floor);
    row.reasons = AcceptanceReasons(row, at_schedule, job.base);
    row.passed = row.reasons.empty();
  }
  s.wall_s = Seconds(start);
  result.csv = ValidationCsv(job.grid, result.rows, tuning);
  result.acceptance = SummarizeAcceptance(result.rows, job.base, set);
  result.verdict = ValidationVerdict(result, job, model, options);
  return result;
}

std::string JobSummaryJson(const std::string& command, const GridJob& job, int threads,
                           const JobSummary& s, const AcceptanceSummary* acceptance) {
  nlohmann::json j = {
      {"tool", "tandemtune"},
      {"version", kVersion},
      {"command", command},
      {"threads", threads},
      {"grid_points", job.grid.size()},
      {"computed_points", s.computed_points},
      {"resumed_points", s.resumed_points},
      {"sweep_wall_s", s.sweep_wall_s},
      {"sweep_runs_per_s",
       s.sweep_wall_s > 0 ? static_cast<double>(s.computed_points) / s.sweep_wall_s : 0.0},
      {"sweep_rhs_evals", s.rhs_evals}};
  if (command != "sweep") {
    j["refine_wall_s"] = s.refine_wall_s;
    j["refine_evals"] = s.refine_evals;
    j["resumed_rows"] = s.resumed_rows;
    j["wall_s"] = s.wall_s;
  }
  if (acceptance != nullptr) j["acceptance"] = nlohmann::json::parse(AcceptanceJson(*acceptance));
  return j.dump(2, ' ', false, nlohmann::json::error_handler_t::replace) + "\n";
}

void AddOutputs(const GridCommand& c, IoPlan& plan) {
  const std::string field = Field("out");
  plan.AddOutput(field, c.out);
  plan.AddOutput(field, c.out + ".summary.json", "the timing summary of " + field);
  plan.AddOutput(field, c.out + ".checkpoint", "the checkpoint of " + field);
  if (!c.sweep_out.empty()) plan.AddOutput(Field("sweep_out"), c.sweep_out);
}

namespace {

// The line a command prints once it has written `out`.
std::string DoneLine(std::string_view command, const GridJob& job, int threads, const JobSummary& s,
                     const std::string& out) {
  const std::vector<SweepAxis>& axes = job.grid.axes();
  if (command == "sweep") {
    return fmt::format("sweep: {} points ({} resumed) in {:.3f} s with {} threads; wrote {}\n",
                       job.grid.size(), s.resumed_points, s.wall_s, threads, EchoPath(out));
  }
  if (command == "validate") {
    const std::vector<double>& values = axes[0].values;
    const ParameterInfo& by = *axes[0].param;
    return fmt::format("validate: {} {} from {} to {} {} in {:.3f} s with {} threads; wrote {}\n",
                       values.size(), by.key == "payload.mass" ? "masses" : "values",
                       values.front(), values.back(), by.unit, s.wall_s, threads, EchoPath(out));
  }
  // "21 masses x 35 gains" for the article's table, "6 masses x 13 follower.d_z values" else; a
  // table of several gains names each.
  const auto named = [](const SweepAxis& a, const char* plural, bool as_plural) {
    return as_plural ? std::string(plural) : fmt::format("{} values", a.param->key);
  };
  std::string gains;
  for (std::size_t a = 1; a < axes.size(); ++a) {
    gains += fmt::format(
        " x {} {}", axes[a].values.size(),
        named(axes[a], "gains", axes[a].param->key == "follower.p_z" && axes.size() <= 2));
  }
  return fmt::format(
      "table: {} {}{} ({} points resumed) and {} refinement runs in {:.3f} s with {} threads; "
      "wrote {}\n",
      axes[0].values.size(), named(axes[0], "masses", axes[0].param->key == "payload.mass"), gains,
      s.resumed_points, s.refine_evals, s.wall_s, threads, EchoPath(out));
}

}  // namespace

GridCommandResult RunGridCommand(const GridCommand& c, FileStore& store,
                                 const JobContext& context) {
  GridCommandResult r;
  const GridJob& job = c.job;
  const bool table = c.kind == GridCommand::Kind::kTable;
  const bool validate = c.kind == GridCommand::Kind::kValidate;
  const char* command = validate ? "validate" : table ? "table" : "sweep";
  ValidateOptions options = c.validate;
  options.refine = c.refine;
  const std::string key = validate ? ValidateJobKey(job, c.model_text, options)
                          : table  ? TableJobKey(job, c.refine)
                                   : SweepJobKey(job);
  Distributor& world = context.distributor != nullptr ? *context.distributor : OneProcess();
  if (Status p = store.Open(c.out + ".checkpoint", key, c.fresh,
                            validate ? ValidateJobRecords(job)
                            : table  ? TableJobRecords(job)
                                     : SweepJobRecords(job),
                            world);
      !p.ok()) {
    r.status = Status::Invalid(p.message());
    return r;
  }
  std::string csv;
  const AcceptanceSummary* acceptance = nullptr;
  ValidateJobResult validated;
  if (validate) {
    std::string error;
    validated = RunValidateJob(job, *c.set, options, store, context, &error);
    if (!error.empty()) {
      r.status = Status::Invalid(fmt::format("{}: {}", EchoPath(c.model), error));
      return r;
    }
    r.summary = validated.summary;
    csv = validated.csv;
    acceptance = &validated.acceptance;
    r.accepted = validated.acceptance.passed;
  } else if (table) {
    TableJobResult t = RunTableJob(job, c.refine, store, context);
    r.summary = t.summary;
    csv = std::move(t.csv);
    if (!c.sweep_out.empty()) r.files.emplace_back(c.sweep_out, std::move(t.sweep_csv));
  } else {
    SweepJobResult t = RunSweepJob(job, store, context);
    r.summary = t.summary;
    csv = std::move(t.csv);
  }
  if (r.summary.interrupted) {
    r.files.clear();
    r.status =
        Status::Interrupted(fmt::format("interrupted with {} of {} points done; {} keeps them",
                                        r.summary.done, r.summary.total, Echo(store.name())));
    return r;
  }
  r.files.emplace_back(c.out, std::move(csv));
  r.files.emplace_back(c.out + ".summary.json",
                       JobSummaryJson(command, job, context.threads, r.summary, acceptance));
  r.report = DoneLine(command, job, context.threads, r.summary, c.out) +
             (validate ? validated.verdict : "");
  return r;
}

}  // namespace tandemtune
