#include "tandemtune/studies/tune_schedule.hpp"

#include <fmt/format.h>
#include <fmt/ranges.h>

#include <algorithm>
#include <cmath>
#include <nlopt.hpp>

#include "tandemtune/core/text.hpp"
#include "tandemtune/engine/csv_tables.hpp"
#include "tandemtune/fit/form_fit.hpp"
#include "tandemtune/optimize/sweep.hpp"
#include "tandemtune/optimize/table.hpp"

namespace tandemtune {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

double Sum(const std::vector<double>& v) {
  double s = 0.0;
  for (double x : v) s += x;
  return s;
}

double Median(std::vector<double> v) {
  if (v.empty()) return std::numeric_limits<double>::quiet_NaN();
  std::sort(v.begin(), v.end());
  const std::size_t n = v.size();
  return n % 2 == 1 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

struct DirectObjective {
  const ScheduleObjective* objective;
  const DirectTuneOptions* options;
  ScheduleModel model;
  nlopt::opt* opt = nullptr;
  DirectTuneResult* result;

  double operator()(const std::vector<double>& theta) {
    SetFormParameters(theta, &model);
    bool stopped = false;
    const std::vector<double> per_mass =
        EvaluateSchedule(*objective, model, options->threads, options->stop, &stopped);
    if (stopped) {
      result->stopped = true;
      opt->force_stop();
      return kInf;
    }
    ++result->evals;
    const double value = Sum(per_mass);
    if (value < result->best) {
      result->best = value;
      result->best_per_mass = per_mass;
      result->model = model;
    }
    if (options->on_eval) options->on_eval(result->evals, result->best);
    return value;
  }
  static double Call(const std::vector<double>& x, std::vector<double>& /*grad*/, void* self) {
    return (*static_cast<DirectObjective*>(self))(x);
  }
};

}  // namespace

std::vector<double> EvaluateSchedule(const ScheduleObjective& objective,
                                     const ScheduleModel& schedule, int threads, StopToken stop,
                                     bool* stopped) {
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
  for (std::size_t k = 0; k < runs.size(); ++k) {
    const PointResult& p = results[k];
    if (std::isfinite(p.objective) && (p.status == RunStatus::kOk || p.samples > 0)) {
      values[index[k]] = p.objective;
    }
  }
  return values;
}

DirectTuneResult TuneScheduleDirect(const ScheduleObjective& objective, const ScheduleModel& start,
                                    const DirectTuneOptions& options) {
  DirectTuneResult result;
  result.model = start;
  bool stopped = false;
  result.start_per_mass =
      EvaluateSchedule(objective, start, options.threads, options.stop, &stopped);
  if (stopped) {
    result.stopped = true;
    return result;
  }
  result.start = Sum(result.start_per_mass);
  result.best = result.start;
  result.best_per_mass = result.start_per_mass;
  result.evals = 1;
  const std::vector<double> theta0 = FormParameters(start);
  const unsigned dim = static_cast<unsigned>(theta0.size());
  nlopt::opt opt(nlopt::LN_SBPLX, dim);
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
  DirectObjective f{&objective, &options, start, &opt, &result};
  opt.set_min_objective(&DirectObjective::Call, &f);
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
  out.error = MakeTableGrid(*FindParameter("payload.mass"), inputs.validation.masses,
                            *inputs.validation.gain, inputs.gains, &job.grid, Field("gains"))
                  .message();
  if (!out.error.empty()) return out;
  MemoryStore store;
  const TableJobResult r = RunTableJob(job, inputs.refine, store, context);
  out.interrupted = r.summary.interrupted;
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

std::string ComparisonValidationCsv(const std::vector<FormComparisonRow>& rows,
                                    const ValidationOptima& optima) {
  std::string out = "form,stage,mass_kg,objective_m,optimum_m\n";
  for (const FormComparisonRow& r : rows) {
    for (std::size_t i = 0; i < r.validation.size() && i < optima.masses.size(); ++i) {
      out += fmt::format("{},{},{},{},{}\n", r.form, r.stage, optima.masses[i],
                         Cell(r.validation[i]), Cell(optima.err_opt[i]));
    }
  }
  return out;
}

std::string ComparisonCsv(const std::vector<FormComparisonRow>& rows) {
  std::string out =
      "form,stage,parameters,design_sum_m,validation_median_m,median_ratio,worst_ratio,"
      "worst_at_kg,evals\n";
  for (const FormComparisonRow& r : rows) {
    out += fmt::format("{},{},{},{},{},{},{},{},{}\n", r.form, r.stage, r.parameters,
                       Cell(r.design_sum), Cell(r.validation_median), Cell(r.median_ratio),
                       Cell(r.worst_ratio), Cell(r.worst_at), r.evals);
  }
  return out;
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

}  // namespace tandemtune
