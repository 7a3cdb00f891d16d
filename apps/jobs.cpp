#include "jobs.hpp"

#include <fmt/format.h>

#include <chrono>
#include <cmath>
#include <iostream>
#include <limits>

#include "cli_common.hpp"
#include "distributed.hpp"
#include "tandemtune/hash.hpp"
#include "tandemtune/scenario_yaml.hpp"
#include "tandemtune/text.hpp"
#include "tandemtune/version.hpp"

namespace tandemtune::cli {
namespace {

double Seconds(std::chrono::steady_clock::time_point since) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - since).count();
}

// Everything that determines the result files, for the checkpoint key (docs/reliability.md).
std::string Key(const std::string& command, const GridJob& job, const std::string& extra) {
  return HashText(fmt::format("tandemtune {} {}\n{}{}{}", kVersion, command,
                              ScenarioToYaml(job.base), job.grid.Describe(), extra));
}

std::string RefineKey(const RefineOptions& r) {
  return fmt::format("refine {} {:.17g} {:.17g} {}\n", static_cast<int>(r.algorithm), r.xtol_abs,
                     r.ftol_abs, r.max_evals);
}

template <class Job>
bool Interrupted(Job* result, const Interruption& interruption, const Checkpoint& checkpoint,
                 std::size_t done, std::size_t total) {
  if (GetWorld().root())
    std::cerr << fmt::format(
        "tandemtune: interrupted with {} of {} points done; {} keeps them: run the same command "
        "again to resume\n",
        done, total, Echo(checkpoint.path()));
  result->interrupted = true;
  result->exit_code = interruption.exit_code();
  return true;
}

nlohmann::json BaseSummary(const std::string& command, const GridJob& job, const StageResult& stage,
                           double wall) {
  const double computed = static_cast<double>(stage.summary.computed);
  return {{"tool", "tandemtune"},
          {"version", kVersion},
          {"command", command},
          {"threads", job.threads},
          {"grid_points", job.grid.size()},
          {"computed_points", stage.summary.computed},
          {"resumed_points", stage.resumed},
          {"sweep_wall_s", wall},
          {"sweep_runs_per_s", wall > 0 ? computed / wall : 0.0},
          {"sweep_rhs_evals", stage.summary.rhs_evals}};
}

// The columns of docs/cli.md: mass, gain, tuning metric, status, every metric, then the other axes.
std::string SweepCsv(const GridJob& job, const StageResult& stage) {
  std::string csv =
      "mass_kg,pz_rpm_per_N,err_m,status,peak_abs_m,max_m,min_m,rms_m,iae_m_s,final_m";
  const auto& axes = job.grid.axes();
  for (std::size_t a = 2; a < axes.size(); ++a) {
    csv += ',';
    csv += ColumnName(*axes[a].param);
  }
  csv += '\n';
  std::vector<std::size_t> at(axes.size());
  for (std::size_t i = 0; i < job.grid.size(); ++i) {
    job.grid.Coordinates(i, at.data());
    const PointResult& r = stage.points[i];
    const Metrics& m = r.metrics;
    csv +=
        fmt::format("{},{},{},{},{},{},{},{},{},{}", axes[0].values[at[0]], axes[1].values[at[1]],
                    Cell(r.objective), ToString(r.status), Cell(m.peak_abs), Cell(m.max),
                    Cell(m.min), Cell(m.rms), Cell(m.iae), Cell(m.final_value));
    for (std::size_t a = 2; a < axes.size(); ++a) {
      csv += ',';
      csv += FormatValue(*axes[a].param, axes[a].values[at[a]]);
    }
    csv += '\n';
  }
  return csv;
}

std::string TableCsv(const std::vector<TableRow>& rows) {
  std::string csv =
      "mass_kg,pz_grid_rpm_per_N,err_grid_m,pz_opt_rpm_per_N,err_opt_m,evals,status,nlopt_result\n";
  for (const TableRow& r : rows) {
    const bool numbers = r.status == RowStatus::kOk || r.status == RowStatus::kAtBound;
    csv += fmt::format("{},{},{},{},{},{},{},{}\n", r.mass, numbers ? Cell(r.pz_grid) : "",
                       numbers ? Cell(r.err_grid) : "", numbers ? Cell(r.pz_opt) : "",
                       numbers ? Cell(r.err_opt) : "", r.evals, ToString(r.status),
                       numbers ? r.nlopt_name : "");
  }
  return csv;
}

}  // namespace

void AddJobOutputs(IoPlan& plan, const std::string& label, const std::string& out) {
  plan.AddOutput(label, out);
  plan.AddOutput(label, out + ".summary.json", "the timing summary of " + label);
  plan.AddOutput(label, out + ".checkpoint", "the checkpoint of " + label);
}

double JobMemoryBytes(std::size_t points) {
  // A PointResult (~80 bytes), its checkpoint record held as text (~200) and its CSV row (~200),
  // with room for the containers' slack.
  return 640.0 * static_cast<double>(points);
}

SweepJob RunSweepJob(const GridJob& job, const std::string& out, bool fresh,
                     Interruption& interruption) {
  SweepJob result;
  Checkpoint checkpoint(out + ".checkpoint", Key("sweep", job, ""), fresh, job.grid.size());
  const auto start = std::chrono::steady_clock::now();
  result.stage = RunSweepStage(job.base, job.grid, job.threads, checkpoint, interruption, "sweep");
  result.wall_s = Seconds(start);
  if (result.stage.interrupted) {
    Interrupted(&result, interruption, checkpoint,
                result.stage.resumed + result.stage.summary.computed, job.grid.size());
    return result;
  }
  WriteOutput(out, SweepCsv(job, result.stage));
  WriteSummary(out, BaseSummary("sweep", job, result.stage, result.wall_s));
  checkpoint.Remove();
  return result;
}

TableJob RunTableJob(const GridJob& job, const RefineOptions& refine, const std::string& out,
                     const std::string& sweep_out, bool fresh, Interruption& interruption,
                     bool keep_checkpoint) {
  TableJob result;
  const std::size_t masses = job.grid.axes()[0].values.size();
  Checkpoint checkpoint(out + ".checkpoint", Key("table", job, RefineKey(refine)), fresh,
                        job.grid.size() + masses);
  const auto start = std::chrono::steady_clock::now();
  result.sweep = RunSweepStage(job.base, job.grid, job.threads, checkpoint, interruption, "sweep ");
  const double sweep_wall = Seconds(start);
  const std::size_t total = job.grid.size() + masses;
  if (result.sweep.interrupted) {
    Interrupted(&result, interruption, checkpoint,
                result.sweep.resumed + result.sweep.summary.computed, total);
    return result;
  }
  result.refined = RunRefineStage(job.base, job.grid, result.sweep.points, job.threads, refine,
                                  checkpoint, interruption);
  if (result.refined.interrupted) {
    Interrupted(&result, interruption, checkpoint,
                job.grid.size() + result.refined.resumed + result.refined.refined, total);
    return result;
  }
  result.wall_s = Seconds(start);
  if (!sweep_out.empty()) WriteOutput(sweep_out, SweepCsv(job, result.sweep));
  result.csv = TableCsv(result.refined.rows);
  WriteOutput(out, result.csv);
  long evals = 0;
  for (const TableRow& r : result.refined.rows) evals += r.evals;
  nlohmann::json summary = BaseSummary("table", job, result.sweep, sweep_wall);
  summary["refine_wall_s"] = result.refined.wall_s;
  summary["refine_evals"] = evals;
  summary["resumed_rows"] = result.refined.resumed;
  summary["wall_s"] = result.wall_s;
  WriteSummary(out, summary);
  if (!keep_checkpoint) checkpoint.Remove();
  return result;
}

std::string DefaultValidationMasses(double lo, double hi) {
  const double step = (hi - lo) / 50.0;
  return fmt::format("{}:{}:{}", lo + step, step, hi);
}

double ScheduledGain(const TsModel& model, const std::string& model_name, double mass) {
  const double gain = model.Evaluate(mass);
  if (!CheckValue(*FindParameter("follower.p_z"), gain).empty()) {
    throw InputError(fmt::format("{}: the schedule gives P_Z = {} at {} kg, not a valid gain",
                                 model_name, gain, mass));
  }
  return gain;
}

ValidateJob RunValidateJob(const GridJob& job, const TsModel& model, const std::string& model_text,
                           double fixed_pz, const RefineOptions& refine, const std::string& out,
                           bool fresh, Interruption& interruption, bool keep_checkpoint) {
  ValidateJob result;
  const std::vector<double>& masses = job.grid.axes()[0].values;
  // The schedule holds its end values outside its domain: say so once, not per mass.
  std::size_t outside = 0;
  double first_outside = 0.0, last_outside = 0.0;
  for (double m : masses) {
    if (m < model.domain_min || m > model.domain_max) {
      if (outside++ == 0) first_outside = m;
      last_outside = m;
    }
  }
  if (outside > 0 && GetWorld().root()) {
    std::cerr << fmt::format(
        "tandemtune: warning: --masses: {} of the {} masses ({} to {} kg) lie outside the model's "
        "domain [{}, {}] kg; the schedule holds its value at the nearer end there\n",
        outside, masses.size(), first_outside, last_outside, model.domain_min, model.domain_max);
  }
  // The runs with the fixed gain and with the schedule, two per mass.
  std::vector<Scenario> runs;
  result.rows.resize(masses.size());
  for (std::size_t i = 0; i < masses.size(); ++i) {
    ValidationRow& row = result.rows[i];
    row.mass = masses[i];
    row.pz_fixed = fixed_pz;
    row.pz_schedule = ScheduledGain(model, "--model", masses[i]);
    Scenario s = job.base;
    s.payload.mass = masses[i];
    s.follower.p_z = fixed_pz;
    runs.push_back(s);
    s.follower.p_z = row.pz_schedule;
    runs.push_back(s);
  }

  const std::string extra =
      fmt::format("validate {:.17g}\n{}{}", fixed_pz, model_text, RefineKey(refine));
  Checkpoint checkpoint(out + ".checkpoint", Key("validate", job, extra), fresh,
                        job.grid.size() + masses.size() + runs.size());
  const auto start = std::chrono::steady_clock::now();
  const std::size_t total = job.grid.size() + masses.size() + runs.size();
  const StageResult sweep =
      RunSweepStage(job.base, job.grid, job.threads, checkpoint, interruption, "sweep  ");
  if (sweep.interrupted) {
    Interrupted(&result, interruption, checkpoint, sweep.resumed + sweep.summary.computed, total);
    return result;
  }
  const RefineStageResult refined = RunRefineStage(job.base, job.grid, sweep.points, job.threads,
                                                   refine, checkpoint, interruption);
  if (refined.interrupted) {
    Interrupted(&result, interruption, checkpoint,
                job.grid.size() + refined.resumed + refined.refined, total);
    return result;
  }
  const StageResult compare = RunListStage(runs, job.threads, checkpoint, interruption, "compare");
  if (compare.interrupted) {
    Interrupted(&result, interruption, checkpoint,
                job.grid.size() + masses.size() + compare.resumed + compare.summary.computed,
                total);
    return result;
  }

  const MetricKind metric = job.base.tuning.metric;
  const std::string unit = MetricUnit(metric);
  std::string csv = fmt::format(
      "mass_kg,pz_fixed_rpm_per_N,err_fixed_{0},pz_schedule_rpm_per_N,err_schedule_{0},"
      "pz_opt_rpm_per_N,err_opt_{0},opt_status\n",
      unit == "m" ? "m" : "m_s");
  double worst_ratio = 0.0, worst_excess = 0.0, worst_mass = 0.0;
  std::size_t within = 0, compared = 0;
  std::vector<double> bound_masses;
  double bound_ratio = 0.0;
  const double nan = std::numeric_limits<double>::quiet_NaN();
  for (std::size_t i = 0; i < masses.size(); ++i) {
    ValidationRow& row = result.rows[i];
    const TableRow& r = refined.rows[i];
    const bool has_opt = r.status == RowStatus::kOk || r.status == RowStatus::kAtBound;
    row.err_fixed = compare.points[2 * i].objective;
    row.err_schedule = compare.points[2 * i + 1].objective;
    row.pz_opt = has_opt ? r.pz_opt : nan;
    row.err_opt = has_opt ? r.err_opt : nan;
    row.opt_status = r.status;
    csv += fmt::format("{},{},{},{},{},{},{},{}\n", row.mass, row.pz_fixed, Cell(row.err_fixed),
                       row.pz_schedule, Cell(row.err_schedule), Cell(row.pz_opt), Cell(row.err_opt),
                       ToString(r.status));
    if (!has_opt || !std::isfinite(row.err_schedule)) continue;
    const double ratio = row.err_schedule / row.err_opt;
    if (r.status == RowStatus::kAtBound) {
      // The optimum lies at or beyond the end of the gain range: err_opt is only the best the
      // range allows, a bound of what is reachable, not the optimum.
      bound_masses.push_back(row.mass);
      bound_ratio = std::max(bound_ratio, ratio);
      continue;
    }
    ++compared;
    if (ratio > worst_ratio) {
      worst_ratio = ratio;
      worst_mass = row.mass;
    }
    worst_excess = std::max(worst_excess, row.err_schedule - row.err_opt);
    within += (ratio <= 1.2 || row.err_schedule - row.err_opt <= 0.002) ? 1 : 0;
  }
  result.wall_s = Seconds(start);
  WriteOutput(out, csv);
  nlohmann::json summary = BaseSummary("validate", job, sweep, result.wall_s);
  summary["refine_wall_s"] = refined.wall_s;
  summary["wall_s"] = result.wall_s;
  WriteSummary(out, summary);
  if (!keep_checkpoint) checkpoint.Remove();
  // In millimetres (or mm·s for the IAE): the numbers an engineer reads.
  const std::string mm = unit == "m" ? "mm" : "mm*s";
  const ValidationRow& last = result.rows.back();
  result.verdict = fmt::format(
      "{} with the schedule within 20 % or 2 {} of the per-mass optimum at {} of {} masses; worst "
      "ratio {:.3f} at {} kg, worst excess {:.3f} {}\n",
      MetricLabel(metric), mm, within, compared, worst_ratio, worst_mass, 1000 * worst_excess, mm);
  if (!bound_masses.empty()) {
    const std::string where =
        bound_masses.size() == 1
            ? fmt::format("at 1 more mass ({} kg)", bound_masses.front())
            : fmt::format("at {} more masses ({} to {} kg)", bound_masses.size(),
                          bound_masses.front(), bound_masses.back());
    result.verdict += fmt::format(
        "{} the per-mass optimum lies at the end of the gain range (at_bound): it is only the best "
        "the range allows, a bound of what is reachable; there the schedule gives {:.3f} times "
        "that "
        "bound\n",
        where, bound_ratio);
  }
  result.verdict += fmt::format(
      "at {} kg: fixed P_Z = {} gives {:.2f} {}, the schedule {:.2f} {} ({:.1f}x smaller)\n",
      last.mass, fixed_pz, 1000 * last.err_fixed, mm, 1000 * last.err_schedule, mm,
      last.err_fixed / last.err_schedule);
  return result;
}

}  // namespace tandemtune::cli
