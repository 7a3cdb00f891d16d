#include "tandemtune/studies/run_folder.hpp"

#include <fmt/format.h>

#include <chrono>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <stdexcept>

#include "tandemtune/core/scenario_yaml.hpp"
#include "tandemtune/core/text.hpp"
#include "tandemtune/core/uncertainty.hpp"
#include "tandemtune/core/version.hpp"
#include "tandemtune/engine/file_io.hpp"
#include "tandemtune/engine/fit_schedule.hpp"
#include "tandemtune/engine/result_store.hpp"
#include "tandemtune/fit/exporters.hpp"
#include "tandemtune/fit/model_json.hpp"
#include "tandemtune/optimize/sweep.hpp"
#include "tandemtune/optimize/table.hpp"

namespace tandemtune {
namespace {

// Every file is written by rank 0 alone; a failure is the disk's.
struct Writer {
  std::string dir;
  bool root = true;
  std::string at(const std::string& name) const {
    return (std::filesystem::path(dir) / name).string();
  }
  void operator()(const std::string& name, const std::string& text) const {
    if (!root) return;
    if (Status p = WriteFileAtomic(at(name), text); !p.ok()) throw std::runtime_error(p.message());
  }
};

}  // namespace

Status RunFolderOptions::MakeGrid(const std::vector<double>& by_values, SweepGrid* grid) const {
  if (more_gains.empty()) return MakeTableGrid(by_values, gains, grid);
  std::vector<SweepAxis> all = {{FindParameter("follower.p_z"), gains}};
  all.insert(all.end(), more_gains.begin(), more_gains.end());
  return MakeTableGrid(*FindParameter("payload.mass"), by_values, all, grid);
}

Status RunFolderOptions::Validate() const {
  for (const auto& [field, values] :
       {std::pair{"masses", &masses}, std::pair{"validate_masses", &validate_masses}}) {
    SweepGrid grid;
    if (Status s = MakeGrid(*values, &grid); !s.ok()) return s;
    if (Status p = grid.ValidatePoints(scenario); !p.ok()) {
      return Status::InvalidField(field, p.message());
    }
  }
  if (Status p = fit.Validate(masses.size()); !p.ok()) {
    return Status::Invalid(fmt::format("{} (from {})", p.message(), Field("masses")))
        .WithField("rules");
  }
  return {};
}

std::vector<std::string> RunFolderFiles() {
  return {"table.csv",
          "table.csv.summary.json",
          "table.csv.checkpoint",
          "validate.csv",
          "validate.csv.summary.json",
          "validate.csv.checkpoint",
          "sweep.csv",
          "model.json",
          "pz_schedule.hpp",
          "schedule.fis",
          "schedule.fll",
          "scenario.yaml",
          "schedule_curve.csv",
          "membership.csv",
          "plot.json",
          "article_table1.csv",
          "article_table2.csv",
          "article_table3.csv",
          "report.md",
          "run.summary.json"};
}

namespace {

// The run's scenario without model error or disturbance: the nominal world.
Scenario NominalWorld(Scenario s) {
  s.uncertainty = UncertaintyParams{};
  s.disturbance = DisturbanceParams{};
  s.monte_carlo.samples = 1;
  s.tuning.objective = ObjectiveKind::kNominal;
  return s;
}

// The article's law and coupling (the embedded scenario) on the run's airframe, manoeuvre and
// horizon, in the run's world: its model errors, disturbances, samples and objective.
Scenario ArticleInWorld(const Scenario& s) {
  Scenario a;
  a.vehicle = s.vehicle;
  a.manoeuvre = s.manoeuvre;
  a.simulation.horizon = s.simulation.horizon;
  a.simulation.output_step = s.simulation.output_step;
  a.uncertainty = s.uncertainty;
  a.uncertainty.grip_stiffness = a.uncertainty.grip_damping = 0.0;  // no grips on this coupling
  a.disturbance = s.disturbance;
  a.disturbance.wind.beam_drag = 0.0;  // nor a beam
  a.monte_carlo = s.monte_carlo;
  a.tuning = s.tuning;
  a.acceptance = s.acceptance;
  return a;
}

// The per-mass optimum of `base` over `gains` at `masses` (NaN where none lies inside the range).
std::vector<double> NominalOptima(const Scenario& base, const std::vector<double>& masses,
                                  const std::vector<double>& gains, const RefineOptions& refine,
                                  const JobContext& context, bool* stopped) {
  std::vector<double> out(masses.size(), std::nan(""));
  GridJob job{base, {}};
  if (!MakeTableGrid(masses, gains, &job.grid).ok()) return out;
  MemoryStore store;
  JobContext quiet = context;
  quiet.progress = nullptr;
  const TableJobResult t = RunTableJob(job, refine, store, quiet);
  if (t.summary.interrupted) {
    *stopped = true;
    return out;
  }
  for (std::size_t i = 0; i < t.rows.size() && i < out.size(); ++i) {
    if (HasOptimum(t.rows[i].status)) out[i] = t.rows[i].gain_opt;
  }
  return out;
}

}  // namespace

WhatToFly CompareWhatToFly(const RunFolderOptions& o, const ScheduleModel& model,
                           const ValidateJobResult& validation, const JobContext& context,
                           bool* stopped) {
  WhatToFly fly;
  *stopped = false;
  if (!IsMonteCarlo(o.scenario) || o.scenario.tuning.objective == ObjectiveKind::kNominal) {
    return fly;
  }
  std::vector<const ValidationRow*> inside;
  for (const ValidationRow& v : validation.rows) {
    if (v.in_domain) inside.push_back(&v);
  }
  if (inside.empty()) return fly;
  std::vector<const ValidationRow*> at;  // the lightest, the middle and the heaviest
  for (std::size_t i : {std::size_t{0}, inside.size() / 2, inside.size() - 1}) {
    if (at.empty() || at.back() != inside[i]) at.push_back(inside[i]);
  }
  std::vector<double> masses;
  for (const ValidationRow* v : at) masses.push_back(v->by);
  const Scenario nominal = NominalWorld(o.scenario);
  const Scenario article = ArticleInWorld(o.scenario);
  const bool with_article = Validate(article).ok();
  const std::vector<double> tuned =
      NominalOptima(nominal, masses, o.gains, o.refine, context, stopped);
  if (*stopped) return fly;
  const std::vector<double> article_gains =
      with_article
          ? NominalOptima(NominalWorld(article), masses, o.gains, o.refine, context, stopped)
          : std::vector<double>(masses.size(), std::nan(""));
  if (*stopped) return fly;
  // Per mass: the nominal tuning here, the article's law here, the schedule in the nominal world.
  std::vector<Scenario> runs;
  std::vector<int> slot;  // 0, 1, 2 per run, -1 for a case not flown
  for (std::size_t i = 0; i < masses.size(); ++i) {
    const double cases[3] = {tuned[i], article_gains[i], model.Evaluate(masses[i])};
    const Scenario* bases[3] = {&o.scenario, &article, &nominal};
    for (int c = 0; c < 3; ++c) {
      if (!std::isfinite(cases[c])) continue;
      Scenario s = *bases[c];
      s.payload.mass = masses[i];
      s.follower.p_z = cases[c];
      runs.push_back(s);
      slot.push_back(static_cast<int>(3 * i) + c);
    }
  }
  std::vector<PointResult> results(runs.size());
  SweepOptions options;
  options.threads = context.threads;
  options.stop = context.stop;
  if (RunScenarios(runs, results, options).cancelled) {
    *stopped = true;
    return fly;
  }
  std::vector<double> errors(3 * masses.size(), std::nan(""));
  for (std::size_t k = 0; k < runs.size(); ++k) {
    errors[static_cast<std::size_t>(slot[k])] = results[k].error;
  }
  for (std::size_t i = 0; i < masses.size(); ++i) {
    WhatToFlyRow row;
    row.mass = masses[i];
    row.schedule_gain = at[i]->schedule;
    row.schedule_world = at[i]->err_schedule;
    row.nominal_gain = tuned[i];
    row.nominal_world = errors[3 * i];
    row.article_gain = article_gains[i];
    row.article_world = errors[3 * i + 1];
    row.schedule_nominal = errors[3 * i + 2];
    fly.rows.push_back(row);
  }
  return fly;
}

RunFolderSummary RunFolder(const RunFolderOptions& o, const std::string& dir,
                           const JobContext& context, const RunFolderHooks& hooks) {
  const auto start = std::chrono::steady_clock::now();
  RunFolderSummary r;
  Distributor& world = context.distributor != nullptr ? *context.distributor : OneProcess();
  const Writer write{dir, world.root()};
  const auto stage = [&](const std::string& line) {
    if (hooks.on_stage) hooks.on_stage(line);
  };
  const auto warn = [&](const std::vector<std::string>& lines) {
    if (!hooks.on_warning) return;
    for (const std::string& w : lines) hooks.on_warning(w);
  };
  const auto fail = [&](Status status) {
    r.status = std::move(status);
    return r;
  };
  const auto interrupted = [&](const JobSummary& s, const ResultStore& store) {
    return fail(
        Status::Interrupted(fmt::format("interrupted with {} of {} points done; {} keeps them",
                                        s.done, s.total, EchoPath(store.name()))));
  };
  GridJob table_job{o.scenario, {}};
  GridJob validate_job{o.scenario, {}};
  if (Status s = o.MakeGrid(o.masses, &table_job.grid); !s.ok()) return fail(s);
  if (Status s = o.MakeGrid(o.validate_masses, &validate_job.grid); !s.ok()) return fail(s);
  FileStore table_store, validate_store;
  if (Status p =
          table_store.Open(write.at("table.csv.checkpoint"), TableJobKey(table_job, o.refine),
                           o.fresh, TableJobRecords(table_job), world);
      !p.ok()) {
    return fail(Status::Invalid(p.message()));
  }
  // The effective scenario first: the report's recipes start from this copy.
  write("scenario.yaml", ScenarioToYaml(o.scenario));

  std::string further;
  for (const SweepAxis& a : o.more_gains) further += fmt::format(" x {}", a.values.size());
  stage(fmt::format("[1/6] sweep and table: {} x {}{} grid runs, then the refinement",
                    o.masses.size(), o.gains.size(), further));
  r.table = RunTableJob(table_job, o.refine, table_store, context);
  warn(r.table.summary.warnings);
  if (r.table.summary.interrupted) return interrupted(r.table.summary, table_store);
  write("sweep.csv", r.table.sweep_csv);
  write("table.csv", r.table.csv);
  write("table.csv.summary.json",
        JobSummaryJson("table", table_job, context.threads, r.table.summary));

  stage("[2/6] fit the Takagi-Sugeno schedule");
  // The same path as `tandemtune fit --table table.csv --scenario scenario.yaml`: the same bytes.
  FitScheduleRequest request;
  request.table_file = "table.csv";
  request.table_text = r.table.csv;
  request.scenario_file = "scenario.yaml";
  request.scenario = &o.scenario;
  request.options = o.fit;
  request.progress = context.progress;
  request.keep_at_bound = o.keep_at_bound;
  FitScheduleResult fitted = FitSchedule(std::move(request));
  warn(fitted.warnings);
  if (!fitted.status.ok()) return fail(Status::Invalid(fitted.status.message()));
  r.set = std::move(fitted.set);
  r.model = r.set.gains.front();
  const std::string model_text = SetToJson(r.set);  // a set of one is ModelToJson's file
  write("model.json", model_text);

  stage(fmt::format("[3/6] validate at {} masses", o.validate_masses.size()));
  ValidateOptions validate;
  validate.fixed = o.fixed;
  validate.refine = o.refine;
  validate.values_label = o.validate_label;
  if (Status p = validate_store.Open(write.at("validate.csv.checkpoint"),
                                     ValidateJobKey(validate_job, model_text, validate), o.fresh,
                                     ValidateJobRecords(validate_job), world);
      !p.ok()) {
    return fail(Status::Invalid(p.message()));
  }
  std::string error;
  r.validation = RunValidateJob(validate_job, r.set, validate, validate_store, context, &error);
  if (!error.empty())
    return fail(Status::Invalid(fmt::format("{}: {}", write.at("model.json"), error)));
  warn(r.validation.summary.warnings);
  if (r.validation.summary.interrupted) return interrupted(r.validation.summary, validate_store);
  write("validate.csv", r.validation.csv);
  write("validate.csv.summary.json",
        JobSummaryJson("validate", validate_job, context.threads, r.validation.summary,
                       &r.validation.acceptance));
  stage(r.validation.verdict.substr(0, r.validation.verdict.size() - 1));
  bool stopped_comparing = false;
  r.fly = CompareWhatToFly(o, r.model, r.validation, context, &stopped_comparing);
  if (stopped_comparing) {
    return fail(
        Status::Interrupted("interrupted while comparing the schedule with the alternatives"));
  }

  // The exports after the validation, so that their provenance names its outcome (model.json
  // stays the fit's own, as `tandemtune fit` writes it).
  stage("[4/6] export the schedule: C++ header, .fis, .fll");
  // A set of one gain exports as that gain's model does; several give one function or output
  // per gain. Named as `export` names them.
  ScheduleSet exported = r.set;
  for (ScheduleModel& g : exported.gains) {
    g.provenance.acceptance = AcceptanceHeadline(r.validation.acceptance, "masses");
  }
  ExportOptions options;
  options.name = DefaultScheduleName(exported);
  write("pz_schedule.hpp", ExportCppHeader(exported, options));
  write("schedule.fis", ExportFis(exported, options));
  write("schedule.fll", ExportFll(exported, options));

  stage("[5/6] time series and curves for the figures");
  const FigureData data{&o.scenario, &r.model, o.fixed, r.set.gains.size() > 1 ? &r.set : nullptr};
  IoPlan plan;
  if (!o.scenario_path.empty()) plan.AddInput(Field("scenario"), o.scenario_path);
  for (const std::string& f : FigureDataFiles(data)) plan.AddOutput(Field("out"), write.at(f));
  if (Status p = plan.Check(); !p.ok()) return fail(Status::Invalid(p.message()));
  bool stopped = false;
  if (world.root()) {
    if (Status p = WriteFigureData(data, dir, context.stop, &stopped); !p.ok()) {
      throw std::runtime_error(p.message());
    }
  }
  if (world.AnyRank(stopped))
    return fail(Status::Interrupted("interrupted while writing the time series"));

  stage("[6/6] figures and report.md");
  if (hooks.draw) r.figures = hooks.draw(dir);
  ReportInputs report;
  report.scenario = &o.scenario;
  report.table_job = &table_job;
  report.table = &r.table;
  report.model = &r.model;
  report.set = r.set.gains.size() > 1 ? &r.set : nullptr;
  report.validation = &r.validation;
  report.fixed_pz = o.fixed;
  report.plots = &r.figures;
  report.fly = &r.fly;
  report.recipe = o.recipe;
  report.keep_at_bound = o.keep_at_bound;
  static const Spellings kBare = {};
  write("report.md", (o.spellings != nullptr ? *o.spellings : kBare).Spell(MakeReport(report)));

  // The stages are done: their checkpoints go, timings go to the summary.
  table_store.Remove();
  validate_store.Remove();
  r.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  const nlohmann::json summary = {
      {"tool", "tandemtune"},
      {"version", kVersion},
      {"command", "run"},
      {"threads", context.threads},
      {"table_wall_s", r.table.summary.wall_s},
      {"validate_wall_s", r.validation.summary.wall_s},
      {"wall_s", r.wall_s},
      {"acceptance", nlohmann::json::parse(AcceptanceJson(r.validation.acceptance))}};
  write("run.summary.json", summary.dump(2) + "\n");
  return r;
}

}  // namespace tandemtune
