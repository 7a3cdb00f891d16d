#include "tandemtune/studies/calibrate.hpp"

#include <ceres/ceres.h>
#include <fmt/format.h>

#include <Eigen/Dense>
#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdlib>
#include <limits>

#include "tandemtune/core/scenario_yaml.hpp"
#include "tandemtune/core/simulator.hpp"
#include "tandemtune/core/text.hpp"
#include "tandemtune/core/uncertainty.hpp"
#include "tandemtune/engine/csv_tables.hpp"
#include "tandemtune/optimize/sweep.hpp"
#include "tandemtune/optimize/table.hpp"

namespace tandemtune {
namespace {

// A run that fails, or a gain the refinement cannot find, counts as 1 m (or 100 of the gain's unit)
// off: finite, so that Levenberg–Marquardt can back away from it.
constexpr double kFailedResidual = 100.0;

std::string ParseNumber(std::string_view text, double* v) {
  const auto [ptr, ec] = std::from_chars(text.data(), text.data() + text.size(), *v);
  if (text.empty() || ec != std::errc() || ptr != text.data() + text.size() || !std::isfinite(*v)) {
    return fmt::format("expected a number, got '{}'", Echo(text));
  }
  return {};
}

// The unit scale of a residual: lengths in cm, forces in 0.1 N, angles in 0.01 rad.
double UnitScale(std::string_view unit) {
  if (unit == "m") return 0.01;
  if (unit == "N") return 0.1;
  if (unit == "rad") return 0.01;
  return 1.0;
}

// The Halton sequence's radical inverse of `index` in `base`.
double RadicalInverse(unsigned index, unsigned base) {
  double f = 1.0, r = 0.0;
  for (; index > 0; index /= base) {
    f /= base;
    r += f * static_cast<double>(index % base);
  }
  return r;
}

// [0, 1] ↔ the parameter's value.
double ToValue(const CalibrationParam& p, double z) {
  z = std::clamp(z, 0.0, 1.0);
  if (p.log) return p.lower * std::pow(p.upper / p.lower, z);
  return p.lower + z * (p.upper - p.lower);
}
double ToUnit(const CalibrationParam& p, double x) {
  x = std::clamp(x, p.lower, p.upper);
  if (p.log) return std::log(x / p.lower) / std::log(p.upper / p.lower);
  return (x - p.lower) / (p.upper - p.lower);
}
double DValueDUnit(const CalibrationParam& p, double z) {
  return p.log ? ToValue(p, z) * std::log(p.upper / p.lower) : p.upper - p.lower;
}

// Collects the named signals at every output sample.
class SignalRecorder final : public SampleObserver {
 public:
  SignalRecorder(const Model& model, const std::vector<std::size_t>& columns)
      : series(columns.size()),
        model_(model),
        columns_(columns),
        values_(model.layout->signals().size()) {}
  void OnSample(std::size_t /*k*/, double t, std::span<const double> x) override {
    EvaluateSignals(model_, x, values_);
    times.push_back(t);
    for (std::size_t c = 0; c < columns_.size(); ++c) series[c].push_back(values_[columns_[c]]);
  }
  void Restart() override {
    times.clear();
    for (std::vector<double>& s : series) s.clear();
  }
  std::vector<double> times;
  std::vector<std::vector<double>> series;

 private:
  const Model& model_;
  const std::vector<std::size_t>& columns_;
  std::vector<double> values_;
};

double Interpolate(const std::vector<double>& t, const std::vector<double>& y, double at) {
  if (t.empty()) return std::numeric_limits<double>::quiet_NaN();
  if (at <= t.front()) return y.front();
  if (at >= t.back()) return y.back();
  const auto it = std::upper_bound(t.begin(), t.end(), at);
  const std::size_t j = static_cast<std::size_t>(it - t.begin());
  const double w = (at - t[j - 1]) / (t[j] - t[j - 1]);
  return y[j - 1] + w * (y[j] - y[j - 1]);
}

// Everything one evaluation needs; counts evaluations.
struct Evaluator {
  const Scenario* base;
  const CalibrationOptions* options;
  const JobContext* context;
  double max_weight = 1.0;  ///< the targets' weights count relative to the largest
  /// Per target, the σ each time-series signal's residuals are divided by [its unit].
  std::vector<std::vector<double>> sigma;
  int evaluations = 0;
  bool stopped = false;

  Scenario At(const std::vector<double>& z) const {
    Scenario s = *base;
    for (std::size_t j = 0; j < options->params.size(); ++j) {
      options->params[j].param->set(s, ToValue(options->params[j], z[j]));
    }
    return s;
  }

  // The residuals at z, all targets in order; `simulated` gets each target's simulated values,
  // `failures` each failed evaluation (a point of a sweep or table target, or a whole time series).
  std::vector<double> operator()(const std::vector<double>& z,
                                 std::vector<std::vector<double>>* simulated = nullptr,
                                 std::vector<CalibrationFailure>* failures = nullptr) {
    ++evaluations;
    const Scenario s = At(z);
    std::vector<double> r;
    std::vector<std::vector<double>> sims;
    const Status invalid = Validate(s);
    for (std::size_t k = 0; k < options->targets.size(); ++k) {
      const CalibrationTarget& target = options->targets[k];
      std::vector<double> sim(target.kind == TargetKind::kTimeSeries
                                  ? target.t.size() * target.signals.size()
                                  : target.value.size(),
                              std::numeric_limits<double>::quiet_NaN());
      std::vector<std::string> why(target.kind == TargetKind::kTimeSeries ? 1 : sim.size());
      if (!invalid.ok()) {
        std::fill(why.begin(), why.end(), "the scenario is invalid there: " + invalid.message());
      } else if (!stopped) {
        Simulated(s, target, &sim, &why);
      }
      if (failures != nullptr) {
        for (std::size_t i = 0; i < why.size(); ++i) {
          if (!why[i].empty()) failures->push_back({k, i, why[i]});
        }
      }
      const double w = std::sqrt(target.weight / max_weight);
      if (target.kind == TargetKind::kTimeSeries) {
        for (std::size_t c = 0; c < target.signals.size(); ++c) {
          for (std::size_t i = 0; i < target.t.size(); ++i) {
            const double v = sim[c * target.t.size() + i];
            r.push_back(std::isfinite(v) ? w * (v - target.series[c][i]) / sigma[k][c]
                                         : w * kFailedResidual);
          }
        }
      } else {
        for (std::size_t i = 0; i < target.value.size(); ++i) {
          r.push_back(std::isfinite(sim[i]) ? w * (sim[i] - target.value[i]) / target.scale
                                            : w * kFailedResidual);
        }
      }
      sims.push_back(std::move(sim));
    }
    if (simulated != nullptr) *simulated = std::move(sims);
    return r;
  }

  // Fills *sim; why[i] says why point i (a time series: why[0], the run) has no value.
  void Simulated(const Scenario& s, const CalibrationTarget& target, std::vector<double>* sim,
                 std::vector<std::string>* why) {
    const ParameterInfo& mass = *FindParameter("payload.mass");
    if (target.kind == TargetKind::kSweep) {
      std::vector<Scenario> runs;
      for (std::size_t i = 0; i < target.mass.size(); ++i) {
        Scenario run = s;
        mass.set(run, target.mass[i]);
        target.gain_param->set(run, target.gain[i]);
        runs.push_back(run);
      }
      std::vector<PointResult> results(runs.size());
      SweepOptions o;
      o.threads = context->threads;
      o.stop = context->stop;
      if (RunScenarios(runs, results, o).cancelled) stopped = true;
      for (std::size_t i = 0; i < results.size(); ++i) {
        if (std::isfinite(results[i].objective)) {
          (*sim)[i] = results[i].objective;
        } else {
          (*why)[i] = fmt::format("its run ends {}", ToString(results[i].status));
        }
      }
    } else if (target.kind == TargetKind::kTable) {
      GridJob job{s, {}};
      if (Status p = MakeTableGrid(mass, target.mass, *target.gain_param, options->table_gains,
                                   &job.grid, Field("table_gains"));
          !p.ok()) {
        std::fill(why->begin(), why->end(), "no table grid: " + p.message());
        return;
      }
      MemoryStore store;
      JobContext quiet = *context;
      quiet.progress = nullptr;
      const TableJobResult t = RunTableJob(job, options->refine, store, quiet);
      if (t.summary.interrupted) {
        stopped = true;
        return;
      }
      for (std::size_t i = 0; i < t.rows.size(); ++i) {
        if (HasOptimum(t.rows[i].status)) {
          (*sim)[i] = t.rows[i].gain_opt;
        } else {
          (*why)[i] = fmt::format("no optimum ({})", ToString(t.rows[i].status));
        }
      }
    } else {
      // A flight log is one realisation: with Monte Carlo, sample 0 of the seed (its model error
      // and disturbances), else the nominal model.
      const Model model = IsMonteCarlo(s) ? BuildSampleModel(s, DrawSample(s, 0)) : BuildModel(s);
      std::vector<std::size_t> columns;
      for (const std::string& name : target.signals) {
        columns.push_back(model.layout->FindSignal(name));
      }
      SignalRecorder recorder(model, columns);
      Workspace workspace;
      const RunResult run = Simulate(model, s.simulation, workspace, &recorder, context->stop);
      if (run.status == RunStatus::kStopped) {
        stopped = true;
        return;
      }
      if (run.status != RunStatus::kOk) {
        (*why)[0] =
            fmt::format("its run ends {} at t = {:.3f} s", ToString(run.status), run.end_time);
        return;
      }
      for (std::size_t c = 0; c < columns.size(); ++c) {
        for (std::size_t i = 0; i < target.t.size(); ++i) {
          (*sim)[c * target.t.size() + i] =
              Interpolate(recorder.times, recorder.series[c], target.t[i]);
        }
      }
    }
  }
};

// The residuals and their central-difference Jacobian in the [0, 1] coordinates.
class CalibrationCost final : public ceres::CostFunction {
 public:
  CalibrationCost(Evaluator* evaluate, int residuals, int params, double step)
      : evaluate_(evaluate), step_(step) {
    set_num_residuals(residuals);
    mutable_parameter_block_sizes()->push_back(params);
  }
  bool Evaluate(double const* const* parameters, double* residuals,
                double** jacobians) const override {
    const std::size_t p = static_cast<std::size_t>(parameter_block_sizes()[0]);
    const std::size_t m = static_cast<std::size_t>(num_residuals());
    std::vector<double> z(parameters[0], parameters[0] + p);
    const std::vector<double> r = (*evaluate_)(z);
    if (evaluate_->stopped) return false;
    std::copy(r.begin(), r.end(), residuals);
    if (jacobians == nullptr || jacobians[0] == nullptr) return true;
    return CentralDifferences(*evaluate_, z, m, step_, jacobians[0]);
  }

  // ∂r/∂z by central differences of `step`, one-sided at a bound, row-major m × p into `jacobian`;
  // false when stopped.
  static bool CentralDifferences(Evaluator& evaluate, const std::vector<double>& z, std::size_t m,
                                 double step, double* jacobian) {
    const std::size_t p = z.size();
    for (std::size_t j = 0; j < p; ++j) {
      std::vector<double> up = z, down = z;
      up[j] = std::min(1.0, z[j] + step);
      down[j] = std::max(0.0, z[j] - step);
      const std::vector<double> ru = evaluate(up), rd = evaluate(down);
      if (evaluate.stopped) return false;
      for (std::size_t i = 0; i < m; ++i) jacobian[i * p + j] = (ru[i] - rd[i]) / (up[j] - down[j]);
    }
    return true;
  }

 private:
  Evaluator* evaluate_;
  double step_;
};

// Calls row(line number, cells) for each non-empty line after the header, in order; a line whose
// cell count differs from the header's, or the first problem `row` returns, ends it.
template <class Row>
std::string ForEachRow(const std::vector<std::string_view>& lines, std::size_t columns,
                       const std::string& name, Row row) {
  for (std::size_t i = 1; i < lines.size(); ++i) {
    if (lines[i].empty()) continue;
    const std::vector<std::string_view> cells = CsvCells(lines[i]);
    if (cells.size() != columns) {
      return fmt::format("{}: line {}: has {} cells, the header {}", name, i + 1, cells.size(),
                         columns);
    }
    if (std::string p = row(i + 1, cells); !p.empty()) return p;
  }
  return {};
}

// Signal c of time-series target t (index k) at the estimate: its σ, RMS residual and the
// residuals' autocorrelation with the Ljung–Box statistic (docs/calibration.md, "The noise
// model"). `sim` holds the target's simulated values (NaN where its run failed).
// The RMS of signal c's (simulated − measured) over time-series target t [its unit]; NaN where
// `sim`, the target's simulated values, has none (its run failed).
double ResidualRms(const CalibrationTarget& t, std::size_t c, const std::vector<double>& sim) {
  const std::size_t n = t.t.size();
  double squares = 0.0;
  for (std::size_t i = 0; i < n; ++i) {
    const double d = sim[c * n + i] - t.series[c][i];
    squares += d * d;
  }
  return std::sqrt(squares / static_cast<double>(n));
}

SignalFit SignalWhiteness(const CalibrationTarget& t, std::size_t k, std::size_t c,
                          const std::vector<double>& sim, double sigma, bool estimated) {
  SignalFit f;
  f.target = k;
  f.signal = t.signals[c];
  f.unit = t.signal_units[c];
  f.sigma = sigma;
  f.estimated = estimated;
  const std::size_t n = t.t.size();
  f.rms = ResidualRms(t, c, sim);
  if (!std::isfinite(f.rms) || n < 2) {
    f.rms = std::numeric_limits<double>::quiet_NaN();
    return f;
  }
  std::vector<double> d(n);
  double mean = 0.0, variance = 0.0;
  for (std::size_t i = 0; i < n; ++i) {
    d[i] = sim[c * n + i] - t.series[c][i];
    mean += d[i] / static_cast<double>(n);
  }
  for (double& v : d) {
    v -= mean;
    variance += v * v;
  }
  const std::size_t lags = std::min(kAutocorrelationLags, n - 1);
  for (std::size_t lag = 0; lag <= lags; ++lag) {
    double s = 0.0;
    for (std::size_t i = 0; i + lag < n; ++i) s += d[i] * d[i + lag];
    f.autocorrelation.push_back(variance > 0.0 ? s / variance : (lag == 0 ? 1.0 : 0.0));
  }
  // Ljung–Box over L = min(20, n/4) lags against χ²_L's 95 % quantile by Wilson–Hilferty:
  // L (1 − 2/(9L) + z₀.₉₅ √(2/(9L)))³, within 0.6 % of the exact quantile for L ≥ 3 and 0.03 % at
  // L = 20 (checked against Octave's gammaincinv).
  f.lags = static_cast<int>(std::min<std::size_t>({20, n / 4, lags}));
  const double nn = static_cast<double>(n);
  for (int lag = 1; lag <= f.lags; ++lag) {
    const double rho = f.autocorrelation[static_cast<std::size_t>(lag)];
    f.ljung_box += nn * (nn + 2.0) * rho * rho / (nn - lag);
  }
  if (f.lags > 0) {
    const double l = f.lags, a = 2.0 / (9.0 * l);
    f.critical = l * std::pow(1.0 - a + 1.6448536269514722 * std::sqrt(a), 3.0);
    f.white = f.ljung_box < f.critical;
  }
  return f;
}

double HalfSquares(const std::vector<double>& r) {
  double s = 0.0;
  for (double v : r) s += v * v;
  return 0.5 * s;
}

}  // namespace

const char* ToString(TargetKind kind) {
  return kind == TargetKind::kSweep ? "sweep" : kind == TargetKind::kTable ? "table" : "timeseries";
}

std::size_t CalibrationTarget::Residuals() const {
  return kind == TargetKind::kTimeSeries ? t.size() * signals.size() : value.size();
}

namespace {

std::string ParseParamText(std::string_view text, CalibrationParam* out) {
  const std::size_t eq = text.find('=');
  if (eq == std::string_view::npos) {
    return fmt::format("expected KEY=LO:HI or KEY=LO:HI:log (got '{}')", Echo(text));
  }
  const std::string_view key = text.substr(0, eq);
  CalibrationParam p;
  p.param = FindParameter(key);
  if (p.param == nullptr) return fmt::format("{}: no such parameter", Echo(key));
  if (p.param->type == ParamType::kChoice) {
    return fmt::format("{}: is a choice, not a number to calibrate", key);
  }
  if (p.param->type == ParamType::kInteger) {
    return fmt::format("{}: is a whole number, not a continuous parameter to calibrate", key);
  }
  std::vector<std::string_view> parts;
  for (std::string_view rest = text.substr(eq + 1);;) {
    const std::size_t colon = rest.find(':');
    parts.push_back(rest.substr(0, colon));
    if (colon == std::string_view::npos) break;
    rest = rest.substr(colon + 1);
  }
  if (parts.size() < 2 || parts.size() > 3 || (parts.size() == 3 && parts[2] != "log")) {
    return fmt::format("{}: expected LO:HI or LO:HI:log (got '{}')", key,
                       Echo(text.substr(eq + 1)));
  }
  if (std::string e = ParseNumber(parts[0], &p.lower); !e.empty())
    return fmt::format("{}: LO: {}", key, e);
  if (std::string e = ParseNumber(parts[1], &p.upper); !e.empty())
    return fmt::format("{}: HI: {}", key, e);
  p.log = parts.size() == 3;
  if (!(p.lower < p.upper)) {
    return fmt::format("{}: LO must be below HI (got {} and {})", key, p.lower, p.upper);
  }
  for (const double v : {p.lower, p.upper}) {
    if (Status e = CheckValue(*p.param, v); !e.ok()) return fmt::format("{}: {}", key, e.message());
  }
  if (p.log && !(p.lower > 0.0))
    return fmt::format("{}: a log scale needs LO > 0 (got {})", key, p.lower);
  *out = p;
  return {};
}

std::string ParseTargetText(TargetKind kind, const std::string& file, std::string_view text,
                            double weight, const Scenario& scenario, CalibrationTarget* out) {
  const std::string name = EchoPath(file);
  if (Status e = CheckCalibrationWeight(weight); !e.ok()) {
    return fmt::format("{}: the weight {}", name, e.message());
  }
  CalibrationTarget t;
  t.kind = kind;
  t.file = file;
  t.weight = weight;
  const std::vector<std::string_view> lines = CsvLines(text);
  if (lines.empty() || lines[0].empty()) return name + ": line 1: expected a header row";
  const std::vector<std::string_view> header = CsvCells(lines[0]);
  const auto column = [&](std::string_view wanted) {
    for (std::size_t i = 0; i < header.size(); ++i) {
      if (header[i] == wanted) return static_cast<long>(i);
    }
    return -1L;
  };
  if (kind == TargetKind::kTable) {
    AdaptationTable table;
    if (Status p = ParseAdaptationTable(text, &table); !p.ok()) return name + ": " + p.message();
    if (table.input->key != "payload.mass" || !table.more_outputs.empty()) {
      return name + ": a table target is one gain's optimum over payload.mass";
    }
    t.mass = table.by;
    t.value = table.gains;
    t.gain_param = table.output;
    t.scale = 1.0;
    *out = std::move(t);
    return {};
  }
  if (kind == TargetKind::kSweep) {
    const long pz = column("pz_rpm_per_N");
    const long cm = column("err_cm");
    const std::string metric_column = "err_" + MetricColumnUnit(scenario.tuning.metric);
    const long mass_col = column("mass_kg"), err = column(metric_column), status = column("status");
    if (pz < 0 || (cm < 0 && (mass_col < 0 || err < 0))) {
      return fmt::format(
          "{}: line 1: expected the columns sweep writes (mass_kg,pz_rpm_per_N,{},status,…) or "
          "the article's pz_rpm_per_N,err_cm",
          name, metric_column);
    }
    t.gain_param = FindParameter("follower.p_z");
    const std::string problem =
        ForEachRow(lines, header.size(), name, [&](std::size_t line, const auto& cells) {
          if (status >= 0 && cells[static_cast<std::size_t>(status)] != "ok") return std::string();
          double m = scenario.payload.mass, g = 0.0, v = 0.0;
          if (cm < 0) {
            if (Status p = CsvNumber(cells[static_cast<std::size_t>(mass_col)], &m); !p.ok())
              return fmt::format("{}: line {}: mass_kg: {}", name, line, p.message());
          }
          if (Status p = CsvNumber(cells[static_cast<std::size_t>(pz)], &g); !p.ok())
            return fmt::format("{}: line {}: pz_rpm_per_N: {}", name, line, p.message());
          const long vc = cm >= 0 ? cm : err;
          if (Status p = CsvNumber(cells[static_cast<std::size_t>(vc)], &v); !p.ok())
            return fmt::format("{}: line {}: {}: {}", name, line,
                               header[static_cast<std::size_t>(vc)], p.message());
          if (std::abs(v) > kMaxMeasuredMagnitude * (cm >= 0 ? 100.0 : 1.0)) {
            return fmt::format("{}: line {}: {}: must be at most {:g} {} in magnitude (got {})",
                               name, line, header[static_cast<std::size_t>(vc)],
                               kMaxMeasuredMagnitude * (cm >= 0 ? 100.0 : 1.0),
                               cm >= 0 ? "cm" : MetricUnit(scenario.tuning.metric), v);
          }
          if (Status p = CheckValue(*FindParameter("payload.mass"), m); !p.ok())
            return fmt::format("{}: line {}: mass_kg: {}", name, line, p.message());
          if (Status p = CheckValue(*t.gain_param, g); !p.ok())
            return fmt::format("{}: line {}: pz_rpm_per_N: {}", name, line, p.message());
          t.mass.push_back(m);
          t.gain.push_back(g);
          t.value.push_back(cm >= 0 ? v / 100.0 : v);
          return std::string();
        });
    if (!problem.empty()) return problem;
    if (t.value.empty()) return name + ": no usable row";
    *out = std::move(t);
    return {};
  }
  // A time series: t_s and any of the columns simulate writes.
  const Model model = BuildModel(scenario);
  const std::vector<SignalInfo>& signals = model.layout->signals();
  if (header[0] != "t_s") return name + ": line 1: the first column must be t_s";
  if (header.size() < 2) return name + ": line 1: no signal column besides t_s";
  for (std::size_t c = 1; c < header.size(); ++c) {
    const std::size_t index = model.layout->FindSignal(header[c]);
    if (index >= signals.size()) {
      return fmt::format(
          "{}: line 1: '{}' is no signal of this coupling's time series (as err_z_m, leader_z_m, "
          "follower_z_m, contact_force_z_N)",
          name, Echo(header[c]));
    }
    t.signals.emplace_back(header[c]);
    t.signal_scale.push_back(UnitScale(signals[index].unit));
    t.signal_units.emplace_back(signals[index].unit);
  }
  t.series.resize(t.signals.size());
  const std::string problem =
      ForEachRow(lines, header.size(), name, [&](std::size_t line, const auto& cells) {
        double time = 0.0;
        if (Status p = CsvNumber(cells[0], &time); !p.ok())
          return fmt::format("{}: line {}: t_s: {}", name, line, p.message());
        if (!t.t.empty() && !(time > t.t.back())) {
          return fmt::format("{}: line {}: t_s must be strictly ascending ({} after {})", name,
                             line, time, t.t.back());
        }
        t.t.push_back(time);
        for (std::size_t c = 1; c < cells.size(); ++c) {
          double v = 0.0;
          if (Status p = CsvNumber(cells[c], &v); !p.ok())
            return fmt::format("{}: line {}: {}: {}", name, line, header[c], p.message());
          if (std::abs(v) > kMaxMeasuredMagnitude) {
            return fmt::format("{}: line {}: {}: must be at most {:g} {} in magnitude (got {})",
                               name, line, header[c], kMaxMeasuredMagnitude,
                               signals[model.layout->FindSignal(header[c])].unit, v);
          }
          t.series[c - 1].push_back(v);
        }
        return std::string();
      });
  if (!problem.empty()) return problem;
  const double horizon = scenario.simulation.horizon, step = scenario.simulation.output_step;
  // The window of the log a run flies (docs/calibration.md, "A window of the log"): log times
  // [log_start, log_start + T] are the run's [0, T].
  const double start = scenario.manoeuvre.log_start;
  if (start > 0.0) {
    const double first = t.t.empty() ? 0.0 : t.t.front(), last = t.t.empty() ? 0.0 : t.t.back();
    std::size_t kept = 0;  // the samples inside the window, moved to its front, on the run's clock
    for (std::size_t i = 0; i < t.t.size(); ++i) {
      const double at = t.t[i] - start;
      if (at < -1e-9 || at > horizon + 1e-9) continue;
      t.t[kept] = std::max(0.0, at);
      for (std::vector<double>& s : t.series) s[kept] = s[i];
      ++kept;
    }
    t.t.resize(kept);
    for (std::vector<double>& s : t.series) s.resize(kept);
    if (kept < 2 || t.t.front() > step + 1e-9 || t.t.back() < horizon - step - 1e-9) {
      return fmt::format(
          "{}: covers {} to {} s, not the window {} to {} s (manoeuvre.log_start to log_start + "
          "simulation.horizon)",
          name, first, last, start, start + horizon);
    }
  } else if (t.t.size() < 2 || t.t.front() < -1e-12 || t.t.front() > step + 1e-12 ||
             t.t.back() < horizon - step - 1e-12 || t.t.back() > horizon + 1e-12) {
    return fmt::format(
        "{}: covers {} to {} s, not the scenario's horizon 0 to {} s (set simulation.horizon to "
        "the log's length)",
        name, t.t.empty() ? 0.0 : t.t.front(), t.t.empty() ? 0.0 : t.t.back(), horizon);
  }
  *out = std::move(t);
  return {};
}

}  // namespace

Status ParseCalibrationParam(std::string_view text, CalibrationParam* out) {
  const std::string p = ParseParamText(text, out);
  return p.empty() ? Status() : Status::Invalid(p);
}

Status ParseCalibrationTarget(TargetKind kind, const std::string& file, std::string_view text,
                              double weight, const Scenario& scenario, CalibrationTarget* out) {
  const std::string p = ParseTargetText(kind, file, text, weight, scenario, out);
  return p.empty() ? Status() : Status::Invalid(p);
}

Status ParseCalibrationWindow(std::string_view text, std::vector<ScenarioOverride>* out) {
  const std::size_t colon = text.find(':');
  double t0 = 0.0, t1 = 0.0;
  if (colon == std::string_view::npos || !ParseNumber(text.substr(0, colon), &t0).empty() ||
      !ParseNumber(text.substr(colon + 1), &t1).empty()) {
    return Status::InvalidField(
        "window", fmt::format("expected T0:T1 in seconds of the log (got '{}')", Echo(text)));
  }
  if (!(t0 >= 0.0 && t0 < t1)) {
    return Status::InvalidField(
        "window", fmt::format("T0 must be >= 0 and below T1 (got {} and {})", t0, t1));
  }
  out->push_back({"window", "manoeuvre.log_start", fmt::format("{}", t0)});
  out->push_back({"window", "simulation.horizon", fmt::format("{}", t1 - t0)});
  return {};
}

Status ParseSignalNoise(std::string_view text, SignalNoise* out) {
  const std::size_t eq = text.find('=');
  if (eq == std::string_view::npos || eq == 0) {
    return Status::InvalidField("noise",
                                fmt::format("expected SIGNAL=SIGMA (got '{}')", Echo(text)));
  }
  SignalNoise n;
  n.signal = std::string(text.substr(0, eq));
  if (std::string e = ParseNumber(text.substr(eq + 1), &n.sigma); !e.empty()) {
    return Status::InvalidField("noise", fmt::format("{}: SIGMA: {}", Echo(n.signal), e));
  }
  if (!(n.sigma > 0.0) || n.sigma > kMaxMeasuredMagnitude) {
    return Status::InvalidField(
        "noise", fmt::format("{}: SIGMA must be > 0 and at most {:g} (got {})", Echo(n.signal),
                             kMaxMeasuredMagnitude, n.sigma));
  }
  *out = std::move(n);
  return {};
}

Status CheckCalibrationWeight(double weight) {
  if (!(weight >= kMinTargetWeight && weight <= kMaxTargetWeight)) {
    return Status::Invalid(fmt::format("must be a number in [{:g}, {:g}] (got {})",
                                       kMinTargetWeight, kMaxTargetWeight, weight));
  }
  return {};
}

Status ParseTargetKind(std::string_view text, TargetKind* kind) {
  for (TargetKind k : {TargetKind::kSweep, TargetKind::kTable, TargetKind::kTimeSeries}) {
    if (text == ToString(k)) {
      *kind = k;
      return {};
    }
  }
  return Status::Invalid(fmt::format("must be sweep, table or timeseries (got '{}')", Echo(text)));
}

Status CheckTargetWeight(TargetKind kind, double weight) {
  if (Status e = CheckCalibrationWeight(weight); !e.ok()) {
    return Status::Invalid(
        fmt::format("{} {}: the weight {}", Field("target"), ToString(kind), e.message()));
  }
  return {};
}

Status ParseTargetSpec(std::string_view text, TargetSpec* out) {
  const std::size_t eq = text.find('=');
  const std::string kind(text.substr(0, eq));
  if (!ParseTargetKind(kind, &out->kind).ok()) {
    return Status::InvalidField(
        "target", fmt::format("expected sweep=FILE, table=FILE or timeseries=FILE[@WEIGHT] (got "
                              "'{}')",
                              Echo(text)));
  }
  const std::string target = Field("target") + " " + kind;
  std::string file(eq == std::string_view::npos ? "" : text.substr(eq + 1));
  out->weight = 1.0;
  if (const std::size_t at = file.rfind('@'); at != std::string::npos) {
    const std::string w = file.substr(at + 1);
    char* end = nullptr;
    out->weight = std::strtod(w.c_str(), &end);
    if (w.empty() || *end != '\0') {
      return Status::Invalid(
          fmt::format("{}: the weight must be a number (got '{}')", target, Echo(w)));
    }
    if (Status e = CheckTargetWeight(out->kind, out->weight); !e.ok()) return e;
    file = file.substr(0, at);
  }
  if (file.empty()) return Status::Invalid(target + ": empty path");
  out->file = std::move(file);
  return {};
}

Status CalibrationOptions::ValidateSearch() const {
  if (starts < 1 || starts > 64) {
    return Status::InvalidField("starts", fmt::format("must be 1 to 64 (got {})", starts));
  }
  if (max_iterations < 1) {
    return Status::InvalidField("max_iterations",
                                fmt::format("must be >= 1 (got {})", max_iterations));
  }
  if (!(step > 0 && step < 0.1)) {
    return Status::InvalidField("step", fmt::format("must lie in (0, 0.1) (got {})", step));
  }
  return {};
}

Status CalibrationOptions::Validate() const {
  if (Status s = ValidateSearch(); !s.ok()) return s;
  std::size_t m = 0;
  for (const CalibrationTarget& t : targets) m += t.Residuals();
  if (params.empty() || m == 0) {
    return Status::InvalidField(params.empty() ? "param" : "target", "give at least one");
  }
  for (std::size_t j = 0; j < params.size(); ++j) {
    for (std::size_t i = 0; i < j; ++i) {
      if (params[i].param == params[j].param) {
        return Status::InvalidField("param",
                                    fmt::format("{} is given twice", params[j].param->key));
      }
    }
  }
  for (std::size_t j = 0; j < noise.size(); ++j) {
    for (std::size_t i = 0; i < j; ++i) {
      if (noise[i].signal == noise[j].signal) {
        return Status::InvalidField("noise",
                                    fmt::format("{} is given twice", Echo(noise[j].signal)));
      }
    }
    std::vector<std::string> held;
    for (const CalibrationTarget& t : targets) {
      for (const std::string& s : t.signals) {
        if (std::find(held.begin(), held.end(), s) == held.end()) held.push_back(s);
      }
    }
    if (std::find(held.begin(), held.end(), noise[j].signal) == held.end()) {
      return Status::InvalidField(
          "noise",
          fmt::format("{}: no time-series target holds this signal ({})", Echo(noise[j].signal),
                      held.empty() ? std::string("there is no time-series target")
                                   : "they hold " + fmt::format("{}", fmt::join(held, ", "))));
    }
  }
  if (noise_rounds < 1 || noise_rounds > 100) {
    return Status::InvalidField("noise_rounds",
                                fmt::format("must be 1 to 100 (got {})", noise_rounds));
  }
  for (const CalibrationTarget& t : targets) {
    if (Status e = CheckCalibrationWeight(t.weight); !e.ok()) {
      return Status::Invalid(fmt::format("{}: the weight {}", EchoPath(t.file), e.message()));
    }
    // A table target's nested grid is refused before any evaluation, not by every one of them.
    if (t.kind == TargetKind::kTable) {
      SweepGrid grid;
      if (Status e = MakeTableGrid(*FindParameter("payload.mass"), t.mass, *t.gain_param,
                                   table_gains, &grid, Field("table_gains"));
          !e.ok()) {
        return e;
      }
    }
  }
  return {};
}

CalibrationResult Calibrate(const Scenario& base, const CalibrationOptions& options,
                            const JobContext& context) {
  CalibrationResult result;
  if (result.status = options.Validate(); !result.status.ok()) return result;
  const std::size_t p = options.params.size();
  std::size_t m = 0;
  for (const CalibrationTarget& t : options.targets) m += t.Residuals();
  Evaluator evaluate{&base, &options, &context, 0.0, {}};
  for (const CalibrationTarget& t : options.targets)
    evaluate.max_weight = std::max(evaluate.max_weight, t.weight);
  // The noise model (docs/calibration.md): each signal's σ as given, or to be estimated from its
  // unit's scale on.
  std::vector<std::vector<bool>> estimated(options.targets.size());
  evaluate.sigma.resize(options.targets.size());
  bool any_estimated = false;
  for (std::size_t k = 0; k < options.targets.size(); ++k) {
    const CalibrationTarget& t = options.targets[k];
    for (std::size_t c = 0; c < t.signals.size(); ++c) {
      const auto given =
          std::find_if(options.noise.begin(), options.noise.end(),
                       [&](const SignalNoise& n) { return n.signal == t.signals[c]; });
      evaluate.sigma[k].push_back(given != options.noise.end() ? given->sigma : t.signal_scale[c]);
      estimated[k].push_back(given == options.noise.end());
      any_estimated = any_estimated || estimated[k].back();
    }
  }
  std::vector<double> z0(p);
  for (std::size_t j = 0; j < p; ++j) {
    z0[j] = ToUnit(options.params[j], options.params[j].param->get(base));
  }
  static const unsigned kPrimes[] = {2, 3, 5, 7, 11, 13, 17, 19, 23, 29, 31, 37};
  std::vector<double> best_z = z0;
  double best = std::numeric_limits<double>::infinity();
  std::vector<double> best_start, fit_start;
  const int rounds = any_estimated ? std::max(1, options.noise_rounds) : 1;
  if (context.progress != nullptr) {
    context.progress->Begin("calibrate", static_cast<std::size_t>(options.starts + rounds - 1), 0,
                            "fits");
  }
  // One fit: Levenberg–Marquardt from each start (the first from `first`, then a Halton design),
  // the best kept; false when stopped.
  const auto fit = [&](int starts, const std::vector<double>& first) {
    best = std::numeric_limits<double>::infinity();
    result.start_costs.clear();
    for (int k = 0; k < starts; ++k) {
      std::vector<double> z = first;
      if (k > 0) {
        for (std::size_t j = 0; j < p; ++j) {
          z[j] = RadicalInverse(static_cast<unsigned>(k), kPrimes[j % 12]);
        }
      }
      const std::vector<double> start = z;
      ceres::Problem problem;
      problem.AddResidualBlock(
          new CalibrationCost(&evaluate, static_cast<int>(m), static_cast<int>(p), options.step),
          nullptr, z.data());
      for (std::size_t j = 0; j < p; ++j) {
        problem.SetParameterLowerBound(z.data(), static_cast<int>(j), 0.0);
        problem.SetParameterUpperBound(z.data(), static_cast<int>(j), 1.0);
      }
      ceres::Solver::Options solver;
      solver.linear_solver_type = ceres::DENSE_QR;
      solver.max_num_iterations = options.max_iterations;
      solver.function_tolerance = 1e-10;
      solver.parameter_tolerance = 1e-10;
      solver.gradient_tolerance = 1e-12;
      solver.num_threads = 1;
      solver.logging_type = ceres::SILENT;
      ceres::Solver::Summary summary;
      ceres::Solve(solver, &problem, &summary);
      if (evaluate.stopped) return false;
      std::vector<std::vector<double>> simulated;
      std::vector<CalibrationFailure> failures;
      std::vector<double> residuals = evaluate(z, &simulated, &failures);
      const double cost = HalfSquares(residuals);
      result.start_costs.push_back(cost);
      if (std::isfinite(cost) && cost < best) {  // a start whose cost overflows is never the best
        best = cost;
        best_z = z;
        result.residuals = std::move(residuals);
        result.simulated = std::move(simulated);
        result.failures = std::move(failures);
        fit_start = start;
        result.iterations = static_cast<int>(summary.iterations.size());
        result.termination = ceres::TerminationTypeToString(summary.termination_type);
      }
      if (context.progress != nullptr) context.progress->Advance();
    }
    return true;
  };
  // Maximum likelihood under Gaussian noise of unknown σ per signal: fit, set each estimated σ
  // to its signal's RMS residual, and fit again from the estimate until no σ moves.
  for (int round = 0; round < rounds; ++round) {
    if (!fit(round == 0 ? options.starts : 1, round == 0 ? z0 : best_z)) {
      result.status = Status::Interrupted();
      if (context.progress != nullptr) context.progress->End();
      return result;
    }
    if (round == 0) best_start = fit_start;  // the search's start; later fits start at its end
    result.noise_fits = round + 1;
    if (!std::isfinite(best) || round + 1 == rounds) break;
    // Each estimated σ as its signal's RMS residual at this fit's estimate; kept only if some σ
    // moved, so that the residuals reported are the ones divided by the σ reported.
    std::vector<std::vector<double>> next = evaluate.sigma;
    double moved = 0.0;
    for (std::size_t k = 0; k < options.targets.size(); ++k) {
      const CalibrationTarget& t = options.targets[k];
      for (std::size_t c = 0; c < t.signals.size(); ++c) {
        const double rms = ResidualRms(t, c, result.simulated[k]);
        if (!estimated[k][c] || !std::isfinite(rms)) continue;  // given, or its run failed
        // An exact fit has no noise to estimate: σ keeps a floor far below any measurement's.
        const double sigma = std::max(rms, 1e-9 * t.signal_scale[c]);
        moved = std::max(moved, std::abs(sigma / evaluate.sigma[k][c] - 1.0));
        next[k][c] = sigma;
      }
    }
    if (moved < kNoiseTolerance) break;
    evaluate.sigma = std::move(next);
  }
  if (context.progress != nullptr) context.progress->End();
  result.initial_cost = HalfSquares(evaluate(z0));  // with the final σ, as the cost at the estimate
  if (!std::isfinite(best)) {
    result.status = Status::Invalid(fmt::format(
        "calibrate: no start reaches a finite cost (final costs {}): the residuals overflow; "
        "every measured value and weight must be of its unit's size",
        fmt::join(result.start_costs, ", ")));
    return result;
  }
  // At the estimate: the residuals, the Jacobian, its SVD and the covariance.
  result.cost = best;
  result.calibrated = evaluate.At(best_z);
  for (std::size_t j = 0; j < p; ++j) {
    result.estimate.push_back(ToValue(options.params[j], best_z[j]));
    result.start.push_back(ToValue(options.params[j], best_start[j]));
  }
  // The statistics leave the failed evaluations out: their residuals are the fixed penalty that
  // lets Levenberg–Marquardt back away, not a measurement's misfit.
  std::vector<bool> failed(m, false);
  {
    std::vector<std::size_t> first(options.targets.size(), 0);
    for (std::size_t k = 1; k < options.targets.size(); ++k)
      first[k] = first[k - 1] + options.targets[k - 1].Residuals();
    for (const CalibrationFailure& f : result.failures) {
      const CalibrationTarget& t = options.targets[f.target];
      if (t.kind == TargetKind::kTimeSeries) {  // the run failed: every sample of every signal
        std::fill(failed.begin() + static_cast<long>(first[f.target]),
                  failed.begin() + static_cast<long>(first[f.target] + t.Residuals()), true);
      } else {
        failed[first[f.target] + f.point] = true;
      }
    }
  }
  const std::size_t m_used =
      static_cast<std::size_t>(std::count(failed.begin(), failed.end(), false));
  double cost_used = 0.0;
  std::size_t offset = 0;
  bool only_time_series = true;
  for (std::size_t k = 0; k < options.targets.size(); ++k) {
    const CalibrationTarget& t = options.targets[k];
    only_time_series = only_time_series && t.kind == TargetKind::kTimeSeries;
    const std::size_t n = t.Residuals();
    double s = 0.0;
    std::size_t used = 0;
    for (std::size_t i = 0; i < n; ++i) {
      if (failed[offset + i]) continue;
      // A time series' residuals are divided by their signals' σ: its RMS is in σ.
      const double scale = t.kind == TargetKind::kTimeSeries ? 1.0 : t.scale;
      const double r = result.residuals[offset + i];
      const double d = r * scale / std::sqrt(t.weight / evaluate.max_weight);
      s += d * d;
      cost_used += 0.5 * r * r;
      ++used;
    }
    result.per_target_rms.push_back(used > 0 ? std::sqrt(s / static_cast<double>(used))
                                             : std::numeric_limits<double>::quiet_NaN());
    for (std::size_t c = 0; c < t.signals.size(); ++c) {
      result.signals.push_back(
          SignalWhiteness(t, k, c, result.simulated[k], evaluate.sigma[k][c], estimated[k][c]));
    }
    offset += n;
  }
  std::vector<double> jac(m * p);
  if (!CalibrationCost::CentralDifferences(evaluate, best_z, m, options.step, jac.data())) {
    result.status = Status::Interrupted();
    return result;
  }
  Eigen::MatrixXd j_rel(m, p);  // ∂r/∂ln x (∂r/∂x where x = 0)
  for (std::size_t j = 0; j < p; ++j) {
    const double x = result.estimate[j];
    const double dxdz = DValueDUnit(options.params[j], best_z[j]);
    for (std::size_t i = 0; i < m; ++i) {
      j_rel(static_cast<Eigen::Index>(i), static_cast<Eigen::Index>(j)) =
          jac[i * p + j] / dxdz * (x != 0.0 ? std::abs(x) : 1.0);
    }
  }
  const Eigen::JacobiSVD<Eigen::MatrixXd> svd(j_rel, Eigen::ComputeThinV);
  for (Eigen::Index k = 0; k < svd.singularValues().size(); ++k) {
    result.singular_values.push_back(svd.singularValues()(k));
    std::vector<double> v;
    for (std::size_t j = 0; j < p; ++j) v.push_back(svd.matrixV()(static_cast<Eigen::Index>(j), k));
    result.singular_vectors.push_back(v);
  }
  // Ceres' covariance of the [0, 1] coordinates, scaled by the residual variance s² = 2 cost /
  // (m − p), mapped to the parameters' units.
  {
    ceres::Problem problem;
    problem.AddResidualBlock(
        new CalibrationCost(&evaluate, static_cast<int>(m), static_cast<int>(p), options.step),
        nullptr, best_z.data());
    ceres::Covariance::Options co;
    co.algorithm_type = ceres::DENSE_SVD;
    co.null_space_rank = -1;
    co.min_reciprocal_condition_number = 1e-14;
    ceres::Covariance covariance(co);
    std::vector<std::pair<const double*, const double*>> blocks = {{best_z.data(), best_z.data()}};
    std::vector<double> c(p * p, std::numeric_limits<double>::quiet_NaN());
    if (covariance.Compute(blocks, &problem))
      covariance.GetCovarianceBlock(best_z.data(), best_z.data(), c.data());
    // No standard error the data cannot give: without more residuals than parameters there is no
    // noise level to scale by, and at an exact fit (cost 0) the scale is 0, not a certainty.
    const bool computed = std::isfinite(c[0]);
    if (m_used <= p) {
      result.uncertainty = fmt::format(
          "no standard errors: {} usable residual{} for {} parameter{}, no degree of freedom is "
          "left to estimate the noise from",
          m_used, m_used == 1 ? "" : "s", p, p == 1 ? "" : "s");
    } else if (!(cost_used > 0.0)) {
      result.uncertainty =
          "no standard errors: the fit is exact (cost 0), so the residuals give no noise level to "
          "scale the covariance by";
    } else if (!computed) {
      result.uncertainty =
          "no standard errors: the covariance cannot be computed (the Jacobian is rank-deficient)";
    }
    // Time series alone: the residuals are divided by their signals' σ, so the covariance is the
    // likelihood's as it stands. With sweeps or tables, whose scales are units, not noise: scaled
    // by the residual variance.
    const double s2 = !result.uncertainty.empty() ? std::numeric_limits<double>::quiet_NaN()
                      : only_time_series          ? 1.0
                                         : 2.0 * cost_used / static_cast<double>(m_used - p);
    result.standard_error.resize(p);
    result.correlation.assign(p, std::vector<double>(p));
    for (std::size_t a = 0; a < p; ++a) {
      const double da = DValueDUnit(options.params[a], best_z[a]);
      result.standard_error[a] = std::isnan(s2) ? std::numeric_limits<double>::quiet_NaN()
                                                : std::sqrt(std::max(0.0, c[a * p + a] * s2)) * da;
      for (std::size_t b = 0; b < p; ++b) {
        result.correlation[a][b] = c[a * p + b] / std::sqrt(c[a * p + a] * c[b * p + b]);
      }
    }
  }
  // What the data cannot tell apart.
  const double top = result.singular_values.front();
  for (std::size_t a = 0; a < p; ++a) {
    if (j_rel.col(static_cast<Eigen::Index>(a)).norm() == 0.0) {
      result.identifiability.push_back(
          fmt::format("{} has no effect on these targets: it cannot be calibrated from them",
                      options.params[a].param->key));
    }
    for (std::size_t b = a + 1; b < p; ++b) {
      if (std::abs(result.correlation[a][b]) > 0.99) {
        result.identifiability.push_back(fmt::format(
            "{} and {} cannot be told apart by these data: their estimates are correlated {:.4f}",
            options.params[a].param->key, options.params[b].param->key, result.correlation[a][b]));
      }
    }
  }
  const double weakest = result.singular_values.back();
  if (top > 0.0 && weakest / top < 1e-3) {
    const std::vector<double>& v = result.singular_vectors.back();
    std::string direction;
    for (std::size_t j = 0; j < p; ++j) {
      if (std::abs(v[j]) > 0.1) {
        direction += fmt::format("{}{:+.3f} ln {}", direction.empty() ? "" : " ", v[j],
                                 options.params[j].param->key);
      }
    }
    result.identifiability.push_back(fmt::format(
        "the data determine the parameters only in combination: along {} the residuals change "
        "only {:.1e} times as fast as along the best-determined direction (smallest / largest "
        "singular value)",
        direction, weakest / top));
  }
  if (result.identifiability.empty()) {
    result.identifiability.push_back(fmt::format(
        "every parameter is identifiable from these data: condition number {:.3g} of the "
        "Jacobian in relative parameters",
        weakest > 0 ? top / weakest : std::numeric_limits<double>::infinity()));
  }
  // The profile of the cost along each parameter, the others at the estimate.
  for (std::size_t j = 0; j < p; ++j) {
    std::vector<double> xs, costs;
    for (int k = 0; k < options.profile_points; ++k) {
      std::vector<double> z = best_z;
      z[j] = options.profile_points == 1 ? best_z[j]
                                         : static_cast<double>(k) / (options.profile_points - 1);
      xs.push_back(ToValue(options.params[j], z[j]));
      costs.push_back(HalfSquares(evaluate(z)));
      if (evaluate.stopped) {
        result.status = Status::Interrupted();
        return result;
      }
    }
    result.profile_x.push_back(xs);
    result.profile_cost.push_back(costs);
  }
  result.evaluations = evaluate.evaluations;
  return result;
}

CsvTable ResidualsTable(const CalibrationOptions& options, const CalibrationResult& result) {
  using Kind = CsvColumn::Kind;
  CsvTable out;
  out.Add("target", Kind::kText);
  out.Add("file", Kind::kText);
  out.Add("point", Kind::kInteger);
  out.Add("mass_kg_or_t_s", Kind::kCell);
  out.Add("gain_or_signal", Kind::kText);
  for (const char* c : {"measured", "simulated", "residual"}) out.Add(c, Kind::kCell);
  std::vector<CsvColumn>& c = out.columns;
  const auto row = [&](const CalibrationTarget& t, std::size_t i, double x, std::string what,
                       double measured, double simulated, double residual) {
    c[0].texts.emplace_back(ToString(t.kind));
    c[1].texts.push_back(EchoPath(t.file));
    c[2].numbers.push_back(static_cast<double>(i));
    c[3].numbers.push_back(x);
    c[4].texts.push_back(std::move(what));
    c[5].numbers.push_back(measured);
    c[6].numbers.push_back(simulated);
    c[7].numbers.push_back(residual);
  };
  std::size_t offset = 0;
  for (std::size_t k = 0; k < options.targets.size(); ++k) {
    const CalibrationTarget& t = options.targets[k];
    const std::vector<double>& sim = result.simulated[k];
    if (t.kind == TargetKind::kTimeSeries) {
      for (std::size_t s = 0; s < t.signals.size(); ++s) {
        for (std::size_t i = 0; i < t.t.size(); ++i) {
          row(t, i, t.t[i], t.signals[s], t.series[s][i], sim[s * t.t.size() + i],
              result.residuals[offset++]);
        }
      }
    } else {
      for (std::size_t i = 0; i < t.value.size(); ++i) {
        row(t, i, t.mass[i],
            t.kind == TargetKind::kSweep ? Cell(t.gain[i]) : std::string(t.gain_param->key),
            t.value[i], sim[i], result.residuals[offset++]);
      }
    }
  }
  return out;
}

std::string ResidualsCsv(const CalibrationOptions& options, const CalibrationResult& result) {
  return ResidualsTable(options, result).Text();
}

CsvTable ProfileTable(const CalibrationOptions& options, const CalibrationResult& result) {
  CsvTable out;
  out.Add("param", CsvColumn::Kind::kText);
  out.Add("value", CsvColumn::Kind::kCell);
  out.Add("cost", CsvColumn::Kind::kCell);
  for (std::size_t j = 0; j < result.profile_x.size(); ++j) {
    for (std::size_t k = 0; k < result.profile_x[j].size(); ++k) {
      out.columns[0].texts.emplace_back(options.params[j].param->key);
      out.columns[1].numbers.push_back(result.profile_x[j][k]);
      out.columns[2].numbers.push_back(result.profile_cost[j][k]);
    }
  }
  return out;
}

CsvTable AutocorrelationTable(const CalibrationOptions& options, const CalibrationResult& result) {
  using Kind = CsvColumn::Kind;
  CsvTable out;
  out.Add("target", Kind::kInteger);
  out.Add("file", Kind::kText);
  out.Add("signal", Kind::kText);
  out.Add("lag", Kind::kInteger);
  out.Add("autocorrelation", Kind::kCell);
  for (const SignalFit& f : result.signals) {
    for (std::size_t lag = 0; lag < f.autocorrelation.size(); ++lag) {
      out.columns[0].numbers.push_back(static_cast<double>(f.target));
      out.columns[1].texts.push_back(EchoPath(options.targets[f.target].file));
      out.columns[2].texts.push_back(f.signal);
      out.columns[3].numbers.push_back(static_cast<double>(lag));
      out.columns[4].numbers.push_back(f.autocorrelation[lag]);
    }
  }
  return out;
}

std::string ProfileCsv(const CalibrationOptions& options, const CalibrationResult& result) {
  return ProfileTable(options, result).Text();
}

std::string CalibrationReport(const Scenario& base, const CalibrationOptions& options,
                              const CalibrationResult& result,
                              const std::vector<std::string>& figures,
                              const std::string& figures_problem) {
  std::string out = "# Calibration\n\n";
  std::size_t m = 0;
  for (const CalibrationTarget& t : options.targets) m += t.Residuals();
  out += fmt::format(
      "{} parameters from {} residuals of {} targets; Ceres Levenberg–Marquardt from {} starts "
      "(the scenario's values, then a Halton design), central differences of step {} in the "
      "parameters' [0, 1] coordinates. Cost ½Σr²: {:.6g} at the scenario's values, {:.6g} at the "
      "estimate ({} iterations of the best start, {}; {} evaluations in all).\n\n",
      options.params.size(), m, options.targets.size(), options.starts, options.step,
      result.initial_cost, result.cost, result.iterations, result.termination, result.evaluations);
  out += "Final cost of each start:";
  for (double c : result.start_costs) out += fmt::format(" {:.6g}", c);
  out += ".\n\n";
  out +=
      "## Estimates\n\n| parameter | unit | bounds | scenario's | estimate | standard error |\n"
      "|---|---|---|---|---|---|\n";
  for (std::size_t j = 0; j < options.params.size(); ++j) {
    const CalibrationParam& p = options.params[j];
    out += fmt::format(
        "| {} | {} | [{}, {}]{} | {:.6g} | {:.6g} | {} |\n", p.param->key, p.param->unit, p.lower,
        p.upper, p.log ? " log" : "", p.param->get(base), result.estimate[j],
        std::isnan(result.standard_error[j]) ? std::string("none")
                                             : fmt::format("{:.3g}", result.standard_error[j]));
  }
  const bool only_time_series =
      std::all_of(options.targets.begin(), options.targets.end(),
                  [](const CalibrationTarget& t) { return t.kind == TargetKind::kTimeSeries; });
  out += !result.uncertainty.empty() ? fmt::format("\n**N{}.**\n\n", result.uncertainty.substr(1))
         : only_time_series
             ? std::string(
                   "\nStandard errors: Ceres' covariance at the estimate of the residuals divided "
                   "by their signals' σ (maximum likelihood under independent Gaussian noise of "
                   "that σ; see the noise model below).\n\n")
             : std::string(
                   "\nStandard errors: Ceres' covariance at the estimate, scaled by the residual "
                   "variance 2·cost/(m − p) over the usable residuals; they assume independent "
                   "residuals of equal variance.\n\n");
  if (!result.failures.empty()) {
    out += fmt::format(
        "## Failed evaluations\n\n{} evaluation{} at the estimate gave no value. Each entered the "
        "search as a fixed residual of {:g} (so that it can back away) and is left out of the RMS, "
        "the residual variance and the standard errors.\n\n| target | file | point | why |\n"
        "|---|---|---|---|\n",
        result.failures.size(), result.failures.size() == 1 ? "" : "s", kFailedResidual);
    for (const CalibrationFailure& f : result.failures) {
      const CalibrationTarget& t = options.targets[f.target];
      const std::string point = t.kind == TargetKind::kTimeSeries ? std::string("the whole log")
                                : t.kind == TargetKind::kSweep
                                    ? fmt::format("{} ({} kg, {} {})", f.point, t.mass[f.point],
                                                  t.gain[f.point], t.gain_param->unit)
                                    : fmt::format("{} ({} kg)", f.point, t.mass[f.point]);
      out +=
          fmt::format("| {} | {} | {} | {} |\n", ToString(t.kind), EchoPath(t.file), point, f.why);
    }
    out += "\n";
  }
  out += "## Correlations\n\n|  |";
  for (const CalibrationParam& p : options.params) out += fmt::format(" {} |", p.param->key);
  out += "\n|---|";
  for (std::size_t j = 0; j < options.params.size(); ++j) out += "---|";
  out += "\n";
  for (std::size_t a = 0; a < options.params.size(); ++a) {
    out += fmt::format("| {} |", options.params[a].param->key);
    for (std::size_t b = 0; b < options.params.size(); ++b) {
      out += fmt::format(" {:.4f} |", result.correlation[a][b]);
    }
    out += "\n";
  }
  out +=
      "\n## Identifiability\n\nSingular values of the Jacobian in relative parameters "
      "(∂r/∂ln x):";
  for (double s : result.singular_values) out += fmt::format(" {:.4g}", s);
  out += ".\n\n";
  for (const std::string& line : result.identifiability) out += "- " + line + "\n";
  out +=
      "\n## Residuals per target\n\n| target | file | points | weight | RMS (simulated − measured) "
      "|\n"
      "|---|---|---|---|---|\n";
  for (std::size_t k = 0; k < options.targets.size(); ++k) {
    const CalibrationTarget& t = options.targets[k];
    const std::string unit = t.kind == TargetKind::kTable ? std::string(t.gain_param->unit)
                             : t.kind == TargetKind::kSweep
                                 ? "m"
                                 : "σ (each signal's residual divided by its σ; per signal below)";
    std::size_t failed = 0;
    for (const CalibrationFailure& f : result.failures) failed += f.target == k ? 1 : 0;
    out += fmt::format("| {} | {} | {}{} | {} | {} |\n", ToString(t.kind), EchoPath(t.file),
                       t.Residuals(),
                       failed > 0 ? fmt::format(" ({} failed, left out)", failed) : "", t.weight,
                       std::isnan(result.per_target_rms[k])
                           ? std::string("none (every point failed)")
                           : fmt::format("{:.6g} {}", result.per_target_rms[k], unit));
  }
  if (!result.signals.empty()) {
    out += fmt::format(
        "\n## The noise model, per signal\n\nEach signal's residuals are divided by its σ: "
        "given (`noise`), or estimated as its RMS residual by fitting again from the estimate "
        "until no σ moves by more than {:g} ({} fit{} in all). The autocorrelation of the "
        "residuals checks the noise model: Ljung–Box Q over L lags against χ²_L's 95 % quantile; "
        "residuals that are not white make the standard errors too small.\n\n"
        "| target | signal | points | σ | RMS (simulated − measured) | ρ₁ | Ljung–Box Q (L) | "
        "95 % | white |\n|---|---|---|---|---|---|---|---|---|\n",
        kNoiseTolerance, result.noise_fits, result.noise_fits == 1 ? "" : "s");
    for (const SignalFit& f : result.signals) {
      const CalibrationTarget& t = options.targets[f.target];
      if (std::isnan(f.rms)) {
        out += fmt::format("| {} | {} | {} | {:.4g} {} | none (its run failed) | | | | |\n",
                           EchoPath(t.file), f.signal, t.t.size(), f.sigma, f.unit);
        continue;
      }
      out += fmt::format(
          "| {} | {} | {} | {:.4g} {} ({}) | {:.6g} {} | {:.3f} | {:.4g} ({}) | {:.4g} | {} |\n",
          EchoPath(t.file), f.signal, t.t.size(), f.sigma, f.unit,
          f.estimated ? "estimated" : "given", f.rms, f.unit,
          f.autocorrelation.size() > 1 ? f.autocorrelation[1] : 0.0, f.ljung_box, f.lags,
          f.critical,
          f.lags == 0 ? "too short to tell"
          : f.white   ? "yes"
                      : "no");
    }
  }
  out +=
      "\nEvery point: residuals.csv. The residuals' autocorrelation per signal: "
      "autocorrelation.csv. The cost along each parameter, the others at the estimate: "
      "profile.csv.\n";
  if (!figures_problem.empty())
    out += fmt::format("\nNo figures were drawn: {}.\n", figures_problem);
  for (const std::string& f : figures) out += fmt::format("\n![{}]({})\n", f, f);
  return out;
}

CalibrationJobResult RunCalibrationJob(const CalibrationJob& job) {
  CalibrationJobResult out;
  out.calibration = Calibrate(job.scenario, job.options, job.context);
  const CalibrationResult& r = out.calibration;
  if (out.status = r.status; !out.status.ok()) return out;
  const CalibrationOptions& options = job.options;
  out.files = {{"calibrated.yaml", ScenarioToYaml(r.calibrated)},
               {"residuals.csv", ResidualsCsv(options, r)},
               {"autocorrelation.csv", AutocorrelationTable(options, r).Text()},
               {"profile.csv", ProfileCsv(options, r)}};
  for (std::size_t j = 0; j < options.params.size(); ++j) {
    out.console.push_back(
        fmt::format("{:<32} {:.6g} {} {}", options.params[j].param->key, r.estimate[j],
                    std::isnan(r.standard_error[j]) ? std::string("(no standard error)")
                                                    : fmt::format("± {:.3g}", r.standard_error[j]),
                    options.params[j].param->unit));
  }
  if (!r.uncertainty.empty()) out.console.push_back(r.uncertainty);
  for (std::size_t k = 0; k < options.targets.size(); ++k) {
    const CalibrationTarget& t = options.targets[k];
    if (t.kind != TargetKind::kTimeSeries) {
      out.console.push_back(
          fmt::format("RMS {:<10} {:.6g} {}  ({})", ToString(t.kind), r.per_target_rms[k],
                      t.kind == TargetKind::kSweep ? "m" : t.gain_param->unit, EchoPath(t.file)));
      continue;
    }
    for (const SignalFit& f : r.signals) {
      if (f.target != k) continue;
      out.console.push_back(fmt::format(
          "RMS {:<10} {:.6g} {}  ({}; sigma {:.4g} {} {}; residuals {})", f.signal, f.rms, f.unit,
          EchoPath(t.file), f.sigma, f.unit, f.estimated ? "estimated" : "given",
          std::isnan(f.rms) ? "none"
          : f.lags == 0
              ? "too few to test for whiteness"
              : fmt::format("{}white: Ljung-Box Q {:.4g} {} {:.4g}", f.white ? "" : "not ",
                            f.ljung_box, f.white ? "<" : ">=", f.critical)));
    }
  }
  out.console.insert(out.console.end(), r.identifiability.begin(), r.identifiability.end());
  if (!r.failures.empty()) {
    out.warnings.push_back(fmt::format(
        "{} evaluation{} at the estimate failed (the first: {}); left out of the statistics, "
        "listed in report.md",
        r.failures.size(), r.failures.size() == 1 ? "" : "s", r.failures.front().why));
  }
  return out;
}

}  // namespace tandemtune
