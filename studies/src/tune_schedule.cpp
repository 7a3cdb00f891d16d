#include "tandemtune/studies/tune_schedule.hpp"

#include <fmt/format.h>
#include <fmt/ranges.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <nlohmann/json.hpp>
#include <nlopt.hpp>

#include "bench_util.hpp"
#include "tandemtune/core/text.hpp"
#include "tandemtune/engine/csv_tables.hpp"
#include "tandemtune/engine/file_io.hpp"
#include "tandemtune/engine/fit_schedule.hpp"
#include "tandemtune/fit/exporters.hpp"
#include "tandemtune/fit/form_fit.hpp"
#include "tandemtune/fit/model_json.hpp"
#include "tandemtune/optimize/grid.hpp"
#include "tandemtune/optimize/sweep.hpp"
#include "tandemtune/optimize/table.hpp"
#include "tandemtune/optimize/tuning_limits.hpp"

namespace tandemtune {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

double Sum(const std::vector<double>& v) {
  double s = 0.0;
  for (double x : v) s += x;
  return s;
}

struct DirectObjective {
  const ScheduleObjective* objective;
  const DirectTuneOptions* options;
  ScheduleModel model;
  nlopt::opt* opt = nullptr;
  DirectTuneResult* result;
  bool constrained = false;  // tuning.constraint.*: only a schedule that meets them is a result
  std::vector<double> last_x;
  ConstraintValues last;  // the worst over the masses at last_x

  double operator()(const std::vector<double>& theta) {
    SetFormParameters(theta, &model);
    bool stopped = false;
    std::vector<ConstraintValues> per_mass_constraints;
    const std::vector<double> per_mass =
        EvaluateSchedule(*objective, model, options->threads, options->stop, &stopped,
                         constrained ? &per_mass_constraints : nullptr);
    if (stopped) {
      result->status = Status::Interrupted();
      opt->force_stop();
      return kInf;
    }
    ++result->evals;
    last_x = theta;
    last = WorstOver(per_mass_constraints);
    const double value = Sum(per_mass);
    if (value < result->best && last.Breached() == Constraint::kNone) {
      result->best = value;
      result->best_per_mass = per_mass;
      result->model = model;
      result->constraints = last;
    }
    if (options->on_eval) options->on_eval(result->evals, result->best);
    return value;
  }
  static double Call(const std::vector<double>& x, std::vector<double>& /*grad*/, void* self) {
    return (*static_cast<DirectObjective*>(self))(x);
  }
};

// One constraint's worst over the masses, g ≤ 0, for NLopt.
using DirectConstraint = InequalityConstraint<DirectObjective>;

}  // namespace

ConstraintValues WorstOver(const std::vector<ConstraintValues>& per_mass) {
  ConstraintValues worst;
  for (const ConstraintValues& c : per_mass) {
    for (std::size_t i = 0; i < kConstraints; ++i) {
      if (!std::isnan(c.g[i]) && !(c.g[i] <= worst.g[i])) {
        worst.g[i] = c.g[i];
        worst.value[i] = c.value[i];
      }
    }
  }
  return worst;
}

std::string ConstraintStanding(const TuningParams& t, const ConstraintValues& worst) {
  if (!HasConstraints(t)) return "";
  if (const Constraint c = worst.Breached(); c != Constraint::kNone) {
    return fmt::format("broken: {}", ToString(c));
  }
  if (const Constraint c = ActiveConstraint(t, worst); c != Constraint::kNone) {
    return fmt::format("active: {}", ToString(c));
  }
  return "met";
}

std::vector<double> EvaluateSchedule(const ScheduleObjective& objective,
                                     const ScheduleModel& schedule, int threads, StopToken stop,
                                     bool* stopped, std::vector<ConstraintValues>* constraints) {
  const std::size_t n = objective.masses.size();
  std::vector<double> values(n, kInf);
  std::vector<Scenario> runs;
  std::vector<std::size_t> index;
  const ParameterInfo& mass = *FindParameter("payload.mass");
  for (std::size_t i = 0; i < n; ++i) {
    const double gain = schedule.Evaluate(objective.masses[i]);
    if (!CheckValue(*objective.gain, gain).ok()) continue;  // +inf: not a gain to fly
    Scenario s = objective.base;
    mass.set(s, objective.masses[i]);
    objective.gain->set(s, gain);
    runs.push_back(s);
    index.push_back(i);
  }
  // docs/robust.md: with a mass estimate, each sample's schedule takes its gain at the mass the
  // follower is told.
  const GainSchedule flown{
      {{objective.gain, [&schedule](double m) { return schedule.Evaluate(m); }}}};
  std::vector<const GainSchedule*> schedules(runs.size(),
                                             FliesEstimatedMass(objective.base) ? &flown : nullptr);
  std::vector<PointResult> results(runs.size());
  SweepOptions options;
  options.threads = threads;
  options.stop = stop;
  const SweepSummary summary = RunScenarios(runs, schedules, results, options);
  *stopped = summary.cancelled;
  if (constraints != nullptr) constraints->assign(n, ConstraintValues{});
  for (std::size_t k = 0; k < runs.size(); ++k) {
    const PointResult& p = results[k];
    // tuning_limits.hpp: a mass where the schedule breaks an acceptance limit (a failed sample, a
    // growing envelope, a loop unstable at hover) counts as a run that is not ok.
    if (std::isfinite(p.objective) && (p.status == RunStatus::kOk || p.samples > 0) &&
        ResultBreach(p, runs[k]) == Breach::kNone && !UnstableAtHover(runs[k])) {
      values[index[k]] = p.objective;
    }
    if (constraints != nullptr) (*constraints)[index[k]] = EvaluateConstraints(p, runs[k]);
  }
  return values;
}

DirectTuneResult TuneScheduleDirect(const ScheduleObjective& objective, const ScheduleModel& start,
                                    const DirectTuneOptions& options) {
  DirectTuneResult result;
  result.model = start;
  bool stopped = false;
  const bool constrained = HasConstraints(objective.base.tuning);
  std::vector<ConstraintValues> start_constraints;
  result.start_per_mass = EvaluateSchedule(objective, start, options.threads, options.stop,
                                           &stopped, constrained ? &start_constraints : nullptr);
  if (stopped) {
    result.status = Status::Interrupted();
    return result;
  }
  result.start = Sum(result.start_per_mass);
  result.start_constraints = result.constraints = WorstOver(start_constraints);
  // A start that breaks a constraint is no result: the best stays +inf until one meets them.
  result.best = result.start_constraints.Breached() == Constraint::kNone ? result.start : kInf;
  result.best_per_mass = result.start_per_mass;
  result.evals = 1;
  const std::vector<double> theta0 = FormParameters(start);
  const unsigned dim = static_cast<unsigned>(theta0.size());
  nlopt::opt opt(constrained ? nlopt::LN_COBYLA : nlopt::LN_SBPLX, dim);
  std::vector<double> lower(dim), upper(dim), step(dim, options.scale / 20.0);
  for (unsigned j = 0; j < dim; ++j) {
    lower[j] = theta0[j] - options.scale;
    upper[j] = theta0[j] + options.scale;
  }
  opt.set_lower_bounds(lower);
  opt.set_upper_bounds(upper);
  opt.set_initial_step(step);
  opt.set_xtol_rel(options.xtol_rel);
  opt.set_maxeval(std::max(1, options.max_evals - 1));
  DirectObjective f{&objective, &options,    start,  &opt,
                    &result,    constrained, theta0, result.start_constraints};
  opt.set_min_objective(&DirectObjective::Call, &f);
  std::vector<DirectConstraint> constraints;
  if (constrained) {
    const std::array<double, kConstraints> limits = ConstraintLimits(objective.base.tuning);
    for (std::size_t i = 0; i < kConstraints; ++i) {
      if (limits[i] > 0.0) constraints.push_back({&f, i});
    }
    for (DirectConstraint& c : constraints) {
      opt.add_inequality_constraint(&DirectConstraint::Call, &c, 0.0);
    }
  }
  std::vector<double> theta = theta0;
  double value = 0.0;
  try {
    const nlopt::result code = opt.optimize(theta, value);
    result.nlopt_result = NloptResultName(static_cast<int>(code));
  } catch (const nlopt::forced_stop&) {
    result.nlopt_result = "FORCED_STOP";
  } catch (const std::exception& e) {  // roundoff-limited and the like: the best so far stands
    result.nlopt_result = e.what();
  }
  return result;
}

ValidationOptima FindValidationOptima(const ComparisonInputs& inputs, const JobContext& context) {
  ValidationOptima out;
  GridJob job{inputs.validation.base, {}};
  if (Status p = MakeTableGrid(*FindParameter("payload.mass"), inputs.validation.masses,
                               *inputs.validation.gain, inputs.gains, &job.grid, Field("gains"));
      !p.ok()) {
    out.outcome = p;
    return out;
  }
  MemoryStore store;
  const TableJobResult r = RunTableJob(job, inputs.refine, store, context);
  if (r.summary.interrupted) out.outcome = Status::Interrupted();
  for (const TableRow& row : r.rows) {
    out.masses.push_back(row.by);
    out.gain_opt.push_back(row.gain_opt);
    out.err_opt.push_back(row.err_opt);
    out.status.push_back(row.status);
  }
  return out;
}

void CompareWithOptima(const std::vector<double>& objective, const ValidationOptima& optima,
                       FormComparisonRow* row) {
  row->validation = objective;
  row->validation_median = Median(objective);
  std::vector<double> ratios;
  row->worst_ratio = 0.0;
  for (std::size_t i = 0; i < objective.size() && i < optima.err_opt.size(); ++i) {
    if (!HasOptimum(optima.status[i])) continue;
    const double ratio = objective[i] / optima.err_opt[i];
    ratios.push_back(ratio);
    if (ratio > row->worst_ratio) {
      row->worst_ratio = ratio;
      row->worst_at = optima.masses[i];
    }
  }
  row->median_ratio = Median(ratios);
}

FormRecommendation RecommendForm(const std::vector<FormComparisonRow>& rows, double max_error,
                                 MetricKind metric) {
  FormRecommendation out;
  out.row = rows.size();
  const auto worst = [](const FormComparisonRow& r) {
    double w = 0.0;
    for (double v : r.validation) w = std::isfinite(v) ? std::max(w, v) : v;
    return w;
  };
  std::vector<std::size_t> finite, within;
  for (std::size_t i = 0; i < rows.size(); ++i) {
    const double w = worst(rows[i]);
    if (rows[i].validation.empty() || !std::isfinite(w) || !std::isfinite(rows[i].worst_ratio)) {
      continue;
    }
    if (rows[i].constraints.starts_with("broken")) continue;  // a tuning.constraint.* is not met
    finite.push_back(i);
    if (w <= max_error) within.push_back(i);
  }
  const std::vector<std::size_t>& pool = within.empty() ? finite : within;
  if (pool.empty()) {
    out.why = "no form has a finite objective at every held-out mass";
    return out;
  }
  std::size_t best = pool.front();
  for (std::size_t i : pool) {
    if (rows[i].worst_ratio < rows[best].worst_ratio) best = i;
  }
  std::size_t pick = best;
  for (std::size_t i : pool) {
    if (rows[i].worst_ratio <= 1.02 * rows[best].worst_ratio &&
        (rows[i].parameters < rows[pick].parameters ||
         (rows[i].parameters == rows[pick].parameters &&
          rows[i].worst_ratio < rows[pick].worst_ratio))) {
      pick = i;
    }
  }
  const FormComparisonRow& r = rows[pick];
  out.row = pick;
  out.worst = worst(r);
  out.within_max_error = !within.empty();
  const std::string mm = metric == MetricKind::kIae ? "mm·s" : "mm";
  out.why = fmt::format(
      "{} ({}, {} parameter{}): at worst {:.3f} times the per-mass optimum (at {} kg), {:.3f} at "
      "the median; {} {:.2f} {} at every held-out mass{}",
      r.form, r.stage, r.parameters, r.parameters == 1 ? "" : "s", r.worst_ratio, r.worst_at,
      r.median_ratio,
      out.within_max_error ? "within acceptance.max_error, at most"
                           : "NOT within "
                             "acceptance.max_error: at most",
      1000 * out.worst, mm,
      pick != best ? fmt::format("; chosen over {} ({}), whose worst ratio {:.3f} is within 2 % "
                                 "with more parameters",
                                 rows[best].form, rows[best].stage, rows[best].worst_ratio)
                   : "");
  return out;
}

CsvTable ComparisonValidationTable(const std::vector<FormComparisonRow>& rows,
                                   const ValidationOptima& optima) {
  using Kind = CsvColumn::Kind;
  CsvTable t;
  for (const char* c : {"form", "stage"}) t.Add(c, Kind::kText);
  t.Add("mass_kg", Kind::kNumber);
  for (const char* c : {"objective_m", "optimum_m"}) t.Add(c, Kind::kCell);
  for (const FormComparisonRow& r : rows) {
    for (std::size_t i = 0; i < r.validation.size() && i < optima.masses.size(); ++i) {
      t.columns[0].texts.push_back(r.form);
      t.columns[1].texts.push_back(r.stage);
      t.columns[2].numbers.push_back(optima.masses[i]);
      t.columns[3].numbers.push_back(r.validation[i]);
      t.columns[4].numbers.push_back(optima.err_opt[i]);
    }
  }
  return t;
}

std::string ComparisonValidationCsv(const std::vector<FormComparisonRow>& rows,
                                    const ValidationOptima& optima) {
  return ComparisonValidationTable(rows, optima).Text();
}

CsvTable ComparisonTable(const std::vector<FormComparisonRow>& rows) {
  using Kind = CsvColumn::Kind;
  CsvTable t;
  for (const char* c : {"form", "stage"}) t.Add(c, Kind::kText);
  t.Add("parameters", Kind::kInteger);
  for (const char* c :
       {"design_sum_m", "validation_median_m", "median_ratio", "worst_ratio", "worst_at_kg"}) {
    t.Add(c, Kind::kCell);
  }
  t.Add("evals", Kind::kInteger);
  // With tuning.constraint.*, each schedule's standing against them (ConstraintStanding).
  const bool constrained = !rows.empty() && !rows[0].constraints.empty();
  if (constrained) t.Add("constraints", Kind::kText);
  for (const FormComparisonRow& r : rows) {
    t.columns[0].texts.push_back(r.form);
    t.columns[1].texts.push_back(r.stage);
    std::size_t j = 2;
    for (double v : {static_cast<double>(r.parameters), r.design_sum, r.validation_median,
                     r.median_ratio, r.worst_ratio, r.worst_at, static_cast<double>(r.evals)}) {
      t.columns[j++].numbers.push_back(v);
    }
    if (constrained) t.columns[j++].texts.push_back(r.constraints);
  }
  return t;
}

std::string ComparisonCsv(const std::vector<FormComparisonRow>& rows) {
  return ComparisonTable(rows).Text();
}

std::string ComparisonMarkdown(const std::vector<FormComparisonRow>& rows, MetricKind metric) {
  const std::string mm = metric == MetricKind::kIae ? "mm·s" : "mm";
  const auto v = [](double x, const char* format) {
    return std::isfinite(x) ? fmt::format(fmt::runtime(format), x) : std::string("∞");
  };
  std::string out = fmt::format(
      "| form | stage | parameters | Σ objective, design masses [{0}] | validation median [{0}] | "
      "median ratio to the optimum | worst ratio (at) | evaluations |\n"
      "|---|---|---|---|---|---|---|---|\n",
      mm);
  for (const FormComparisonRow& r : rows) {
    out += fmt::format("| {} | {} | {} | {} | {} | {} | {} (at {} kg) | {} |\n", r.form, r.stage,
                       r.parameters, v(1000 * r.design_sum, "{:.2f}"),
                       v(1000 * r.validation_median, "{:.2f}"), v(r.median_ratio, "{:.3f}"),
                       v(r.worst_ratio, "{:.3f}"), r.worst_at, r.evals);
  }
  return out;
}

std::vector<std::string> ComparisonWarnings(const std::vector<double>& table_masses,
                                            const std::vector<double>& table_gains,
                                            const ComparisonInputs& inputs,
                                            const std::vector<double>& design_masses,
                                            const ParameterInfo& gain,
                                            const ValidationOptima* optima) {
  std::vector<std::string> out;
  if (table_masses.empty() || table_gains.empty() || inputs.gains.empty()) return out;
  const double lo = table_masses.front(), hi = table_masses.back();
  const auto outside = [&](const std::vector<double>& masses, const char* what) {
    std::vector<double> off;
    for (double m : masses) {
      if (m < lo || m > hi) off.push_back(m);
    }
    if (!off.empty()) {
      out.push_back(fmt::format(
          "{} mass{} {} kg lie{} outside the table's masses [{}, {}] kg: the two-stage schedule "
          "extrapolates there",
          what, off.size() == 1 ? "" : "es", fmt::join(off, ", "), off.size() == 1 ? "s" : "", lo,
          hi));
    }
  };
  outside(design_masses, "design");
  outside(inputs.validation.masses, "held-out");
  const auto [gmin, gmax] = std::minmax_element(table_gains.begin(), table_gains.end());
  const double g0 = inputs.gains.front(), g1 = inputs.gains.back();
  if (*gmax < g0 || *gmin > g1) {
    out.push_back(fmt::format(
        "the gain grid {} to {} {} misses every optimum of the table ({} to {} {}): the held-out "
        "optima found on it are bounds, and ratios below 1 mean nothing; widen the grid",
        g0, g1, gain.unit, *gmin, *gmax, gain.unit));
  }
  if (optima != nullptr) {
    for (std::size_t i = 0; i < optima->masses.size(); ++i) {
      if (optima->status[i] != RowStatus::kAtBound) continue;
      const bool low = std::abs(optima->gain_opt[i] - g0) <= std::abs(optima->gain_opt[i] - g1);
      out.push_back(fmt::format(
          "at {} kg the optimum lies at the gain grid's {} end ({} {}): the grid cannot contain "
          "it, so the ratio there is against a bound",
          optima->masses[i], low ? "lower" : "upper", low ? g0 : g1, gain.unit));
    }
  }
  return out;
}

namespace {

// "poly:2" → "poly2", for file names.
std::string FileStem(const FormSpec& form) {
  std::string out;
  for (char c : ToString(form)) {
    if (c != ':') out += c;
  }
  return out;
}

// The line a report ends with when no figure was drawn.
std::string FiguresNote(std::string_view problem) {
  return problem.empty() ? "" : fmt::format("\nNo figures were drawn: {}\n", problem);
}

std::string MassList(const std::vector<double>& masses) {
  std::string out;
  for (std::size_t i = 0; i < masses.size(); ++i)
    out += fmt::format("{}{}", i ? ", " : "", masses[i]);
  return out;
}

// A job's inputs read and checked: the table, its gain, the design and held-out objectives, the
// gain grid of the optimum and the parameters' scale.
struct TuneInputs {
  AdaptationTable table;
  ScheduleObjective design;
  ComparisonInputs comparison;
  double scale = 0.0;
  std::vector<std::string> warnings;
};

Status ReadTuneInputs(const TuneScheduleJob& job, TuneInputs* in) {
  if (job.max_evals < 1) {
    return Status::InvalidField("max_evals", fmt::format("must be >= 1 (got {})", job.max_evals));
  }
  if (job.forms.empty()) return Status::InvalidField("forms", "none given");
  for (std::size_t k = 0; k < job.forms.size(); ++k) {
    if (std::find(job.forms.begin(), job.forms.begin() + k, job.forms[k]) !=
        job.forms.begin() + k) {
      return Status::InvalidField("forms", ToString(job.forms[k]) + " is given twice");
    }
  }
  AdaptationTable& table = in->table;
  if (Status p = ParseAdaptationTable(job.table_text, &table); !p.ok()) {
    return Status::Invalid(fmt::format("{}: {}", EchoPath(job.table_file), p.message()));
  }
  if (!table.more_outputs.empty() || table.input->key != "payload.mass") {
    return Status::Invalid(fmt::format(
        "{}: tune-schedule tunes one gain over payload.mass; the table schedules {} over {}",
        EchoPath(job.table_file),
        table.more_outputs.empty() ? table.output->key
                                   : fmt::format("{} gains", table.more_outputs.size() + 1),
        table.input->key));
  }
  const ParameterInfo& gain = *table.output;
  in->design = {job.scenario, &gain, job.design_masses.value_or(table.by)};
  ScheduleObjective& held_out = in->comparison.validation;
  held_out = {job.scenario, &gain, job.validate_masses.value_or(std::vector<double>{})};
  if (!job.validate_masses) {
    for (std::size_t i = 0; i + 1 < in->design.masses.size(); ++i) {
      held_out.masses.push_back(0.5 * (in->design.masses[i] + in->design.masses[i + 1]));
    }
  }
  if (held_out.masses.empty()) return Status::InvalidField("validate_masses", "no held-out mass");
  if (!job.gains && gain.key != "follower.p_z") {
    return Status::InvalidField("gains", fmt::format("required for a table of {}", gain.key));
  }
  std::vector<double>& gains = in->comparison.gains;
  std::string warning;
  if (Status p = ParseAxisValues(gain, job.gains.value_or("40:10:210"), &gains, &warning);
      !p.ok()) {
    return Status::InvalidField("gains", p.message());
  }
  if (!warning.empty()) in->warnings.push_back(Field("gains") + ": " + warning);
  in->scale = gains.back() - gains.front();
  if (!(in->scale > 0)) return Status::InvalidField("gains", "needs at least two gains");
  return CheckMemory("grid", JobMemoryBytes(held_out.masses.size() * gains.size()),
                     kMemoryLimitBytes);
}

}  // namespace

Status ParseFormList(std::string_view text, std::vector<FormSpec>* forms) {
  forms->clear();
  for (std::size_t start = 0;;) {
    const std::size_t comma = text.find(',', start);
    FormSpec spec;
    if (Status p = ParseFormSpec(text.substr(start, comma - start), &spec); !p.ok()) {
      return Status::InvalidField("forms", p.message());
    }
    if (std::find(forms->begin(), forms->end(), spec) != forms->end()) {
      return Status::InvalidField("forms", ToString(spec) + " is given twice");
    }
    forms->push_back(spec);
    if (comma == std::string_view::npos) return {};
    start = comma + 1;
  }
}

Status TuneScheduleJob::Validate() const {
  TuneInputs in;
  return ReadTuneInputs(*this, &in);
}

std::vector<std::string> TuneScheduleFiles(const std::vector<FormSpec>& forms) {
  std::vector<std::string> files = {"comparison.csv", "report.md",        "validation.csv",
                                    "plot.json",      "recommended.json", "recommended.hpp"};
  for (const FormSpec& form : forms) {
    files.push_back(FileStem(form) + ".two_stage.json");
    files.push_back(FileStem(form) + ".direct.json");
  }
  return files;
}

std::string TuneScheduleJobResult::Report(std::string_view figures_problem) const {
  return report + what_to_fly + FiguresNote(figures_problem);
}

std::string TuneScheduleJobResult::Summary(std::string_view figures_problem) const {
  return "\n" + markdown + what_to_fly.substr(1) + FiguresNote(figures_problem);
}

TuneScheduleJobResult RunTuneScheduleJob(const TuneScheduleJob& job) {
  TuneScheduleJobResult out;
  TuneInputs in;
  out.status = ReadTuneInputs(job, &in);
  out.warnings = in.warnings;
  if (!out.status.ok()) return out;
  const Scenario& scenario = job.scenario;
  const ScheduleObjective& design = in.design;
  const ScheduleObjective& held_out = in.comparison.validation;
  const ParameterInfo& gain = *in.table.output;
  const int threads = job.context.threads;
  const StopToken stop = job.context.stop;
  const auto say = [&](const std::string& line) {
    if (job.on_progress) job.on_progress(line);
  };
  // The two-stage schedules first: a form the table cannot carry is refused before any run.
  std::vector<ScheduleModel> starts;
  for (const FormSpec& spec : job.forms) {
    FitScheduleRequest request;
    request.table_file = job.table_file;
    request.table_text = job.table_text;
    request.scenario = &scenario;
    request.scenario_file =
        job.scenario_file.empty() ? "(the embedded scenario)" : job.scenario_file;
    request.options.rules = job.rules;
    request.form = spec;
    FitScheduleResult fitted = FitSchedule(std::move(request));
    if (!fitted.status.ok()) {
      out.status = fitted.status;
      return out;
    }
    starts.push_back(std::move(fitted.set.gains.front()));
  }
  say(fmt::format("per-mass optimum at {} held-out masses", held_out.masses.size()));
  const ValidationOptima optima = FindValidationOptima(in.comparison, job.context);
  if (!optima.outcome.ok()) {
    out.status = optima.outcome;
    return out;
  }
  const std::vector<std::string> warnings =
      ComparisonWarnings(in.table.by, in.table.gains, in.comparison, design.masses, gain, &optima);
  out.warnings.insert(out.warnings.end(), warnings.begin(), warnings.end());
  std::vector<FormComparisonRow>& rows = out.rows;
  std::vector<ScheduleModel> row_models;  // each row's schedule
  const auto interrupted = [&] {
    out.status = Status::Interrupted();
    return std::move(out);
  };
  for (std::size_t k = 0; k < job.forms.size(); ++k) {
    const std::string name = ToString(job.forms[k]);
    DirectTuneOptions options;
    options.max_evals = job.max_evals;
    options.scale = in.scale;
    options.threads = threads;
    options.stop = stop;
    ProgressSink* progress = job.context.progress;
    if (progress != nullptr) {
      progress->Begin("tune " + name, static_cast<std::size_t>(job.max_evals), 0, "evaluations");
      options.on_eval = [progress](int, double) { progress->Advance(); };
    }
    const DirectTuneResult tuned = TuneScheduleDirect(design, starts[k], options);
    if (progress != nullptr) progress->End();
    if (!tuned.status.ok()) return interrupted();
    // The acceleration-matching law itself, κ = 1 (M35), beside the fitted and the tuned κ: what
    // the physics gives with nothing fitted.
    if (job.forms[k].form == ScheduleForm::kAnalytic) {
      ScheduleModel law = starts[k];
      law.law.kappa = 1.0;
      FormComparisonRow row;
      row.form = name;
      row.stage = "law (kappa = 1)";
      bool stopped = false;
      std::vector<ConstraintValues> law_constraints;
      std::vector<double> at_design =
          EvaluateSchedule(design, law, threads, stop, &stopped, &law_constraints);
      row.constraints = ConstraintStanding(design.base.tuning, WorstOver(law_constraints));
      for (double v : at_design) row.design_sum += v;
      CompareWithOptima(EvaluateSchedule(held_out, law, threads, stop, &stopped), optima, &row);
      if (stopped) return interrupted();
      rows.push_back(row);
      row_models.push_back(law);
    }
    for (const bool direct : {false, true}) {
      const ScheduleModel& m = direct ? tuned.model : starts[k];
      FormComparisonRow row;
      row.form = name;
      row.stage = direct ? "direct" : "two-stage";
      row.parameters = m.Parameters();
      row.design_sum = direct ? tuned.best : tuned.start;
      row.evals = direct ? tuned.evals : 0;
      row.constraints = ConstraintStanding(design.base.tuning,
                                           direct ? tuned.constraints : tuned.start_constraints);
      bool stopped = false;
      CompareWithOptima(EvaluateSchedule(held_out, m, threads, stop, &stopped), optima, &row);
      if (stopped) return interrupted();
      rows.push_back(row);
      row_models.push_back(m);
      out.files.emplace_back(FileStem(job.forms[k]) + (direct ? ".direct.json" : ".two_stage.json"),
                             ModelToJson(m));
    }
    say(fmt::format("{}: summed objective {:.3f} -> {:.3f} mm in {} evaluations ({})", name,
                    1000 * tuned.start, 1000 * tuned.best, tuned.evals, tuned.nlopt_result));
  }
  out.markdown = ComparisonMarkdown(rows, scenario.tuning.metric);
  out.report = fmt::format(
      "# Schedule forms: two-stage against end-to-end\n\n"
      "- Scenario: {}; the gain {} over payload.mass; objective {}.\n"
      "- Two-stage: each form fitted to the table {}.\n"
      "- Direct: from the two-stage schedule, NLopt LN_SBPLX (bounded, each parameter within ± "
      "{} of its start) on the objective summed over the {} design masses ({} kg), at most {} "
      "evaluations.\n"
      "- Validation at {} held-out masses ({} kg), against the per-mass optimum there (grid {} "
      "to {}, then refined); a ratio of 1 is the optimum, and below 1 where the optimum lies at "
      "the end of that grid and the schedule beyond it.\n\n",
      job.scenario_file.empty() ? "the embedded scenario" : Echo(job.scenario_file), gain.key,
      ObjectiveLabel(scenario.tuning), EchoPath(job.table_file), in.scale, design.masses.size(),
      MassList(design.masses), job.max_evals, held_out.masses.size(), MassList(held_out.masses),
      in.comparison.gains.front(), in.comparison.gains.back());
  if (!warnings.empty()) {
    out.report += "## Warnings\n\n";
    for (const std::string& w : warnings) out.report += "- " + w + "\n";
    out.report += "\n";
  }
  out.report += out.markdown;
  // The form to fly, its model and its header (docs/optimize.md, "Which form to fly").
  const FormRecommendation& pick = out.recommendation =
      RecommendForm(rows, scenario.acceptance.max_error, scenario.tuning.metric);
  out.what_to_fly = "\n## What to fly\n\n";
  if (pick.row < rows.size()) {
    const ScheduleModel& chosen = row_models[pick.row];
    out.what_to_fly += fmt::format(
        "Fly {}{}. The schedule is [recommended.json](recommended.json) and its header "
        "[recommended.hpp](recommended.hpp); [figures/comparison.png](figures/comparison.png) "
        "shows every form against the per-mass optimum.\n",
        pick.why,
        pick.within_max_error
            ? ""
            : "; no form meets the acceptance limit at every held-out mass, so none is ready "
              "to fly as it is");
    ExportOptions header;
    header.name = DefaultScheduleName(ScheduleSet{{chosen}});
    out.files.emplace_back("recommended.json", ModelToJson(chosen));
    out.files.emplace_back("recommended.hpp", ExportCppHeader(chosen, header));
  } else {
    out.what_to_fly += pick.why + ": there is nothing to recommend.\n";
  }
  const nlohmann::json plot = {
      {"recommended_form", pick.row < rows.size() ? rows[pick.row].form : ""},
      {"recommended_stage", pick.row < rows.size() ? rows[pick.row].stage : ""},
      {"max_error", scenario.acceptance.max_error},
      {"unit", scenario.tuning.metric == MetricKind::kIae ? "m*s" : "m"}};
  out.comparison = ComparisonTable(rows);
  out.validation = ComparisonValidationTable(rows, optima);
  out.files.emplace_back("comparison.csv", out.comparison.Text());
  out.files.emplace_back("validation.csv", out.validation.Text());
  out.files.emplace_back("plot.json", plot.dump(2) + "\n");
  return out;
}

}  // namespace tandemtune
