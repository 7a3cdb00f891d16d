#include "tandemtune/studies/figures.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <stdexcept>

#include "article_data.hpp"
#include "tandemtune/core/model.hpp"
#include "tandemtune/core/scenario_schema.hpp"
#include "tandemtune/core/simulator.hpp"
#include "tandemtune/core/text.hpp"
#include "tandemtune/core/uncertainty.hpp"
#include "tandemtune/engine/csv_tables.hpp"
#include "tandemtune/engine/fit_schedule.hpp"
#include "tandemtune/engine/scenario_inputs.hpp"
#include "tandemtune/engine/timeseries.hpp"
#include "tandemtune/fit/model_json.hpp"

namespace tandemtune {
namespace fs = std::filesystem;

namespace {

// "timeseries_4.5kg_fixed.csv" for a payload mass, "timeseries_<value>_<kind>.csv" otherwise.
std::string TimeSeriesName(const ScheduleModel& model, double value, const char* kind) {
  return fmt::format("timeseries_{}{}_{}.csv", value, model.input_key == "payload.mass" ? "kg" : "",
                     kind);
}

// Err_z = z_L − z_F at every output sample of one run [m].
class ErrZ final : public SampleObserver {
 public:
  ErrZ(const Model& model, std::vector<double>& out)
      : leader_(model.layout->leader_height()),
        follower_(model.layout->follower_height()),
        out_(out) {}
  void OnSample(std::size_t k, double, std::span<const double> x) override {
    if (k < out_.size()) out_[k] = x[leader_] - x[follower_];
  }
  void Restart() override { std::fill(out_.begin(), out_.end(), std::nan("")); }

 private:
  std::size_t leader_, follower_;
  std::vector<double>& out_;
};

// docs/robust.md: the fan chart's data. The nominal run and every sample at value `v` with the
// schedule (a sample's at its m̂ when the schedule is on the payload mass), then per output sample
// the quantiles over the samples (a sample that ended early counts as missing from then on).
std::string FanChart(const Scenario& base, const GainSchedule& schedule, bool on_mass,
                     const ParameterInfo& by, double v, StopToken stop, bool* stopped) {
  Scenario s = base;
  by.set(s, v);
  schedule.Apply(v, s);
  const auto samples = static_cast<std::size_t>(s.monte_carlo.samples);
  const auto outputs =
      static_cast<std::size_t>(std::llround(s.simulation.horizon / s.simulation.output_step)) + 1;
  std::vector<double> nominal(outputs, std::nan(""));
  std::vector<std::vector<double>> runs(samples, std::vector<double>(outputs, std::nan("")));
  Workspace workspace;
  const Model design = BuildModel(s);
  ErrZ nominal_observer(design, nominal);
  if (Simulate(design, s.simulation, workspace, &nominal_observer, stop).status ==
      RunStatus::kStopped) {
    *stopped = true;
    return {};
  }
  for (std::size_t k = 0; k < samples; ++k) {
    const Model truth = BuildSampleModel(s, DrawSample(s, k), on_mass ? &schedule : nullptr);
    ErrZ observer(truth, runs[k]);
    if (Simulate(truth, s.simulation, workspace, &observer, stop).status == RunStatus::kStopped) {
      *stopped = true;
      return {};
    }
  }
  std::string csv =
      "t_s,err_z_nominal_m,err_z_p05_m,err_z_p25_m,err_z_p50_m,err_z_p75_m,err_z_p95_m\n";
  std::vector<double> column;
  for (std::size_t i = 0; i < outputs; ++i) {
    column.clear();
    for (const auto& run : runs) {
      if (std::isfinite(run[i])) column.push_back(run[i]);
    }
    std::sort(column.begin(), column.end());
    // The sample quantile J_(⌈qN⌉) of docs/model.md (M50).
    const auto quantile = [&](double q) -> std::string {
      if (column.empty()) return "";
      const auto rank = static_cast<std::size_t>(std::ceil(q * static_cast<double>(column.size())));
      return fmt::format("{}", column[std::clamp<std::size_t>(rank, 1, column.size()) - 1]);
    };
    csv +=
        fmt::format("{},{},{},{},{},{},{}\n", static_cast<double>(i) * s.simulation.output_step,
                    std::isfinite(nominal[i]) ? fmt::format("{}", nominal[i]) : "", quantile(0.05),
                    quantile(0.25), quantile(0.5), quantile(0.75), quantile(0.95));
  }
  return csv;
}

// The article's numbers sit beside a run's only when the run is the article's: its scenario, and
// P_Z scheduled on the payload mass.
bool IsArticleRun(const FigureData& data) {
  return *data.scenario == Scenario{} && data.model->input_key == "payload.mass" &&
         data.model->output_key == "follower.p_z";
}

}  // namespace

void AddFigureOutputs(IoPlan& plan, const std::string& label, const std::string& dir) {
  AddFigureOutputs(plan, label, dir, kFigureNames);
}

void AddFigureOutputs(IoPlan& plan, const std::string& label, const std::string& dir,
                      std::span<const char* const> names) {
  std::error_code ec;
  if (!fs::exists(fs::path(dir) / "figures", ec)) return;  // the script creates it: no clash
  for (const char* name : names) {
    for (const char* ext : {".png", ".svg"}) {
      plan.AddOutput(label, (fs::path(dir) / "figures" / (std::string(name) + ext)).string());
    }
  }
}

Status PlanFigures(const std::string& dir, const std::string& label, const FigureData* data,
                   IoPlan* plan) {
  std::vector<std::string> needed = {"sweep.csv", "table.csv"};
  if (data != nullptr) {
    for (const std::string& f : FigureDataFiles(*data)) {
      plan->AddOutput(label, (fs::path(dir) / f).string());
    }
  } else {
    needed.insert(needed.end(), {"schedule_curve.csv", "membership.csv", "plot.json"});
  }
  std::error_code ec;
  for (const std::string& f : needed) {
    if (!fs::exists(fs::path(dir) / f, ec)) {
      return Status::Invalid(fmt::format("{} has no {}", EchoPath(dir), f));
    }
    plan->AddInput(label, (fs::path(dir) / f).string());
  }
  AddFigureOutputs(*plan, label, dir);
  return {};
}

std::vector<double> WaveformMasses(const ScheduleModel& model) {
  const double lo = model.domain_min, hi = model.domain_max;
  std::vector<double> masses;
  if (std::abs(hi - 5.0) < 1e-9) {
    for (double m : {4.0, 4.5, 5.0}) {  // the article's Figs. 16 and 17
      if (m >= lo) masses.push_back(m);
    }
  } else {
    // Half, three quarters and all of the heaviest payload, to two decimals.
    for (double share : {0.5, 0.75, 1.0}) {
      const double m = share == 1.0 ? hi : std::round(100.0 * share * hi) / 100.0;
      if (m >= lo && (masses.empty() || m > masses.back())) masses.push_back(m);
    }
  }
  if (masses.empty()) masses.push_back(hi);
  return masses;
}

std::vector<std::string> FigureDataFiles(const FigureData& data) {
  std::vector<std::string> files = {"schedule_curve.csv", "membership.csv", "plot.json"};
  for (double m : WaveformMasses(*data.model)) {
    for (const char* kind : {"fixed", "schedule"})
      files.push_back(TimeSeriesName(*data.model, m, kind));
  }
  if (IsArticleRun(data)) {
    for (const char* name : {"article_table1.csv", "article_table2.csv", "article_table3.csv"}) {
      files.emplace_back(name);
    }
  }
  if (IsMonteCarlo(*data.scenario)) files.emplace_back("robust_fan.csv");
  return files;
}

Status WriteFigureData(const FigureData& data, const std::string& dir, StopToken stop,
                       bool* stopped) {
  *stopped = false;
  const ScheduleModel& model = *data.model;
  const Scenario& base = *data.scenario;
  const ParameterInfo* by = FindParameter(model.input_key);
  const ParameterInfo* gain = FindParameter(model.output_key);
  if (by == nullptr || gain == nullptr) {
    return Status::Invalid(fmt::format("the model schedules {} on {}, which are no scenario keys",
                                       Echo(model.output_key), Echo(model.input_key)));
  }
  const auto at = [&](const std::string& name) { return (fs::path(dir) / name).string(); };
  // The schedule on 501 values across its domain, and P* = 1/(4 √(kF g m)) (docs/model.md §5)
  // when it is the article's gain on the payload mass.
  const bool p_star = model.input_key == "payload.mass" && model.output_key == "follower.p_z";
  const ColumnName in = ColumnOf(*by), out = ColumnOf(*gain);
  std::string curve = fmt::format("{},{}{}\n", in.Plain(), out.With("schedule"),
                                  p_star ? ",pz_star_rpm_per_N" : "");
  std::string membership = in.Plain();
  for (const TsRule& r : model.rules) membership += "," + r.label;
  membership += '\n';
  for (int i = 0; i <= 500; ++i) {
    const double m = model.domain_min + (model.domain_max - model.domain_min) * i / 500.0;
    curve += fmt::format("{},{}", m, model.Evaluate(m));
    if (p_star) {
      Scenario s = base;
      s.payload.mass = m;
      curve += fmt::format(",{}", AccelerationMatchingGain(s));
    }
    curve += '\n';
    membership += fmt::format("{}", m);
    for (const TsRule& r : model.rules) membership += fmt::format(",{}", r.premise.Degree(m));
    membership += '\n';
  }
  Status problem = WriteFileAtomic(at("schedule_curve.csv"), curve);
  if (problem.ok()) problem = WriteFileAtomic(at("membership.csv"), membership);
  const MetricKind metric = base.tuning.metric;
  nlohmann::json labels = {
      {"metric", ToString(metric)},
      // The error columns' label: the metric as the objective aggregates it over the samples.
      {"metric_label", AggregatedMetricLabel(base.tuning)},
      {"nominal_label", MetricLabel(metric)},
      {"metric_unit", MetricUnit(metric)},
      {"metric_column", "err_" + MetricColumnUnit(metric)},
      {"by_column", in.Plain()},
      {"by_label", fmt::format("{} [{}]", DisplayName(by->key), by->unit)},
      {"gain_column", out.Plain()},
      {"gain_stem", out.stem},
      {"gain_unit", out.unit},
      {"gain_label", fmt::format("{} [{}]", Symbol(gain->key), gain->unit)},
      {"article_scenario", IsArticleRun(data)},
      {"fixed", data.fixed},
      {"objective", ObjectiveLabel(base.tuning)},
      {"samples", base.monte_carlo.samples},
      {"fan_value", WaveformMasses(model).back()}};
  if (data.set != nullptr && data.set->gains.size() > 1) {
    nlohmann::json further = nlohmann::json::array();
    for (std::size_t k = 1; k < data.set->gains.size(); ++k) {
      further.push_back(ColumnOf(*FindParameter(data.set->gains[k].output_key)).Plain());
    }
    labels["further_gains"] = further;
  }
  if (problem.ok()) problem = WriteFileAtomic(at("plot.json"), labels.dump(2) + "\n");
  if (problem.ok() && IsArticleRun(data)) {
    std::string a1 = "pz_rpm_per_N,err_cm\n", a2 = "mass_kg,pz_opt_rpm_per_N\n",
                a3 = "mass_kg,pz_fixed_rpm_per_N,err_fixed_cm,pz_opt_rpm_per_N,err_min_cm\n";
    for (const auto& r : article::kTable1) a1 += fmt::format("{},{}\n", r.pz_rpm_per_N, r.err_cm);
    for (const auto& r : article::kTable2) {
      a2 += fmt::format("{},{}\n", r.mass_kg, r.pz_opt_rpm_per_N);
    }
    for (const auto& r : article::kTable3) {
      a3 += fmt::format("{},{},{},{},{}\n", r.mass_kg, r.pz_fixed_rpm_per_N, r.err_fixed_cm,
                        r.pz_opt_rpm_per_N, r.err_min_cm);
    }
    problem = WriteFileAtomic(at("article_table1.csv"), a1);
    if (problem.ok()) problem = WriteFileAtomic(at("article_table2.csv"), a2);
    if (problem.ok()) problem = WriteFileAtomic(at("article_table3.csv"), a3);
  }
  if (!problem.ok()) return Status::Failed(problem.message());
  // Every gain of the schedule flown: P_Z's, and a schedule of several gains' further ones.
  const ScheduleSet one{{model}};
  const GainSchedule flown = FlownSchedule(data.set != nullptr ? *data.set : one);
  if (IsMonteCarlo(base)) {
    const std::string fan = FanChart(base, flown, model.input_key == "payload.mass", *by,
                                     WaveformMasses(model).back(), stop, stopped);
    if (*stopped) return {};
    if (Status p = WriteFileAtomic(at("robust_fan.csv"), fan); !p.ok()) {
      return Status::Failed(p.message());
    }
  }
  for (double m : WaveformMasses(model)) {
    for (const char* kind : {"fixed", "schedule"}) {
      Scenario s = base;
      by->set(s, m);
      if (std::string(kind) == "fixed") {
        gain->set(s, data.fixed);
      } else {
        flown.Apply(m, s);
      }
      const RunResult run = SimulateToCsv(s, at(TimeSeriesName(model, m, kind)), stop, &problem);
      if (!problem.ok()) return Status::Failed(problem.message());
      if (run.status == RunStatus::kStopped) {
        *stopped = true;
        return {};
      }
    }
  }
  return {};
}

Status WritePlotData(const PlotRequest& r, StopToken stop) {
  std::error_code ec;
  if (!fs::is_directory(r.dir, ec)) {
    return Status::InvalidField("dir", fmt::format("{} is not a folder", EchoPath(r.dir)));
  }
  if (!r.model && (r.scenario || !r.sets.empty() || r.fixed)) {
    return Status::Invalid(fmt::format("{}, {} and {} go with {}", Field("scenario"), Field("set"),
                                       Field("fixed"), Field("model")));
  }
  IoPlan plan;
  ScheduleSet set;
  Scenario scenario;
  FigureData data;
  if (r.model) {
    if (r.model->empty()) return Status::InvalidField("model", "empty path");
    std::string text;
    Status problem = ReadFileBounded(*r.model, kModelInput.limit, kModelInput.what, &text);
    if (problem.ok()) problem = SetFromJson(text, &set);
    if (!problem.ok()) {
      return Status::Invalid(fmt::format("{}: {}", EchoPath(*r.model), problem.message()));
    }
    if (Status p = LoadScenario({r.scenario, r.sets, {}, {}, {}}, &scenario); !p.ok()) return p;
    if (Status p = ParseFixedGain(set.gains.front(), r.fixed, &data.fixed); !p.ok()) return p;
    data.model = &set.gains.front();
    if (set.gains.size() > 1) data.set = &set;
    data.scenario = &scenario;
    plan.AddInput(Field("model"), *r.model);
    if (r.scenario) plan.AddInput(Field("scenario"), *r.scenario);
  }
  if (Status p = PlanFigures(r.dir, Field("dir"), r.model ? &data : nullptr, &plan); !p.ok()) {
    return Status::InvalidField(
        "dir", fmt::format("{}; run `tandemtune run`, or give {}", p.message(), Field("model")));
  }
  if (Status p = plan.Check(); !p.ok()) return Status::Invalid(p.message());
  if (!r.model) return {};
  bool stopped = false;
  if (Status p = WriteFigureData(data, r.dir, stop, &stopped); !p.ok()) return p;
  if (stopped) return Status::Interrupted("interrupted while writing the time series");
  return {};
}

}  // namespace tandemtune
