#include "tandemtune/engine/timeseries.hpp"

#include <fmt/format.h>

#include <chrono>
#include <cmath>
#include <iterator>
#include <stdexcept>

#include "tandemtune/core/internal/dynamics.hpp"
#include "tandemtune/core/uncertainty.hpp"
#include "tandemtune/optimize/sweep.hpp"

namespace tandemtune {

namespace {
constexpr std::size_t kFlushBytes = 256u << 10;
}  // namespace

CsvTimeSeries::CsvTimeSeries(const Model& model, AtomicFileWriter& out)
    : model_(model), out_(out), values_(model.layout->signals().size()) {
  buffer_.reserve(kFlushBytes + 4096);
  Header();
}

void CsvTimeSeries::Restart() {
  buffer_.clear();
  rows_ = 0;
  if (error_.ok()) error_ = out_.Rewind();
  Header();
}

void AppendTimeSeriesHeader(const Model& model, std::string* out) {
  *out += "t_s";
  for (const SignalInfo& signal : model.layout->signals()) {
    *out += ',';
    *out += signal.name;
  }
  *out += '\n';
}

void AppendTimeSeriesRow(double t, std::span<const double> signals, std::string* out) {
  fmt::format_to(std::back_inserter(*out), "{}", t);
  for (double v : signals) fmt::format_to(std::back_inserter(*out), ",{}", v);
  *out += '\n';
}

void CsvTimeSeries::Header() {
  AppendTimeSeriesHeader(model_, &buffer_);
}

void CsvTimeSeries::OnSample(std::size_t /*k*/, double t, std::span<const double> x) {
  // The layout names the signals; the composed system computes them (model.hpp).
  EvaluateSignals(model_, x, values_);
  AppendTimeSeriesRow(t, values_, &buffer_);
  ++rows_;
  if (buffer_.size() >= kFlushBytes) (void)Flush();  // a failure is kept for the last Flush
}

Status CsvTimeSeries::Flush() {
  if (error_.ok() && !buffer_.empty()) error_ = out_.Write(buffer_);
  buffer_.clear();
  return error_;
}

TimeSeriesRecorder::TimeSeriesRecorder(const Model& model, const SimulationParams& simulation)
    : model_(model), signals_(model.layout->signals().size()), scratch_(signals_) {
  const auto samples =
      static_cast<std::size_t>(std::ceil(simulation.horizon / simulation.output_step)) + 2;
  t_.reserve(samples);
  values_.reserve(samples * signals_);
}

void TimeSeriesRecorder::OnSample(std::size_t /*k*/, double t, std::span<const double> x) {
  EvaluateSignals(model_, x, scratch_);
  t_.push_back(t);
  values_.insert(values_.end(), scratch_.begin(), scratch_.end());
}

void TimeSeriesRecorder::Restart() {
  t_.clear();
  values_.clear();
}

std::string TimeSeriesRecorder::Csv() const {
  std::string out;
  AppendTimeSeriesHeader(model_, &out);
  for (std::size_t k = 0; k < t_.size(); ++k) {
    AppendTimeSeriesRow(t_[k], std::span(values_).subspan(k * signals_, signals_), &out);
  }
  return out;
}

RunResult SimulateToCsv(const Scenario& scenario, const std::string& path, StopToken stop,
                        Status* status, std::size_t* rows) {
  RunResult result;
  *status = {};
  const Model model = BuildModel(scenario);
  Workspace workspace;
  if (path.empty()) return Simulate(model, scenario.simulation, workspace, nullptr, stop);
  AtomicFileWriter out;
  if (Status problem = out.Open(path); !problem.ok()) {
    *status = problem;
    return result;
  }
  CsvTimeSeries csv(model, out);
  result = Simulate(model, scenario.simulation, workspace, &csv, stop);
  if (result.status == RunStatus::kStopped) return result;  // the temporary goes with `out`
  Status problem = csv.Flush();
  if (problem.ok()) problem = out.Commit();
  *status = problem;
  if (rows != nullptr) *rows = csv.rows();
  return result;
}

namespace {
std::string Meters(double v) {
  return std::isfinite(v) ? fmt::format("{:.9f}", v) : "nan";
}
}  // namespace

std::string RunReport(const Scenario& scenario, const RunResult& run, double wall_s) {
  const SimulationParams numerics = ResolveRun(BuildModel(scenario), scenario.simulation);
  const Metrics& m = run.metrics;
  std::string integrator = ToString(numerics.integrator);
  const std::string halved =
      run.halvings > 0 ? fmt::format(", unstable there: the step halved {} times, to {} s",
                                     run.halvings, run.step)
                       : "";
  switch (numerics.integrator) {
    case IntegratorKind::kRk4Dense:
    case IntegratorKind::kDp5:
      integrator += fmt::format(" (step {} s{})", numerics.dense_step, halved);
      break;
    case IntegratorKind::kDopri5:
    case IntegratorKind::kDirk:
      integrator += fmt::format(" (rtol {}, atol {})", numerics.rtol, numerics.atol);
      break;
    case IntegratorKind::kRk4:
      integrator += fmt::format(" (step {} s{})", numerics.rk4_step, halved);
      break;
    case IntegratorKind::kCvode:
      integrator += fmt::format(
          " ({}, rtol {}, atol {})",
          numerics.cvode_method == CvodeMethod::kBdf
              ? fmt::format("BDF, {} Jacobian, {} LU", ToString(numerics.cvode_jacobian),
                            ToString(numerics.cvode_linear_solver))
              : "Adams",
          numerics.rtol, numerics.atol);
      break;
    case IntegratorKind::kAuto:
      break;
  }
  return fmt::format(
      "mP = {} kg, P_Z = {} rpm/N, {} s horizon sampled every {} s, integrator {}\n"
      "status          {}{}\n"
      "peak |Err_z|    {} m\n"
      "max Err_z       {} m\n"
      "min Err_z       {} m\n"
      "rms Err_z       {} m\n"
      "iae Err_z       {} m*s\n"
      "final Err_z     {} m\n"
      "integrator      {} steps, {} right-hand-side evaluations{}, {:.4f} s wall\n",
      scenario.payload.mass, scenario.follower.p_z, numerics.horizon, numerics.output_step,
      integrator, ToString(run.status),
      run.status == RunStatus::kOk ? "" : fmt::format(" at t = {} s: {}", run.end_time, run.reason),
      Meters(m.peak_abs), Meters(m.max), Meters(m.min), Meters(m.rms), Meters(m.iae),
      Meters(m.final_value), run.stats.steps, run.stats.rhs_evals,
      run.stats.linear_setups > 0
          ? fmt::format(" ({} more in difference quotients), {} Jacobians, {} factorizations",
                        run.stats.jacobian_rhs_evals, run.stats.jacobian_evals,
                        run.stats.linear_setups)
          : "",
      wall_s);
}

SimulationResult RunSimulation(const Scenario& scenario, const std::string& path, StopToken stop) {
  SimulationResult r;
  Status problem;
  const auto start = std::chrono::steady_clock::now();
  r.run = SimulateToCsv(scenario, path, stop, &problem, &r.rows);
  r.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  if (!problem.ok()) {
    r.status = Status::Failed(problem.message());
    return r;
  }
  if (r.run.status == RunStatus::kStopped) {
    r.status = Status::Interrupted(fmt::format("interrupted at t = {} s of {} s; nothing written",
                                               r.run.end_time, scenario.simulation.horizon));
    return r;
  }
  r.report = RunReport(scenario, r.run, r.wall_s);
  if (!IsMonteCarlo(scenario)) return r;
  Workspace workspace;
  const PointResult p = EvaluateSamples(scenario, r.run, workspace, stop);
  if (p.status == RunStatus::kStopped) {
    r.status = Status::Interrupted("");
    return r;
  }
  const MetricKind metric = scenario.tuning.metric;
  const auto cell = [](double v) { return std::isfinite(v) ? fmt::format("{:.9f}", v) : "-"; };
  r.report += fmt::format(
      "monte carlo     {} samples, {} ok; {} [{}]: median {}, 95th percentile {}, worst {}; "
      "objective {} {}\n",
      p.samples, p.samples_ok, MetricLabel(metric), MetricUnit(metric), cell(p.sample_median),
      cell(p.sample_p95), cell(p.sample_worst), ToString(scenario.tuning.objective),
      cell(p.objective));
  if (p.first_failure != nullptr) {
    r.report +=
        fmt::format("first failed    sample {}: {}\n", p.first_failed_sample, p.first_failure);
  }
  return r;
}

}  // namespace tandemtune
