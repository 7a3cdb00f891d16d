// `tandemtune run`: the whole pipeline in one command — sweep and table, fit, export, validate, the
// data of the figures, the figures, and report.md — into one folder with stable file names. And
// `tandemtune plot`, the figures of such a folder (or of a folder made step by step).
#include <fmt/format.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <memory>
#include <optional>

#include "cli_common.hpp"
#include "commands.hpp"
#include "long_run.hpp"
#include "plot_script.hpp"
#include "tandemtune/exporters.hpp"
#include "tandemtune/figures.hpp"
#include "tandemtune/jobs.hpp"
#include "tandemtune/report.hpp"
#include "tandemtune/scenario_yaml.hpp"
#include "tandemtune/text.hpp"
#include "tandemtune/ts_json.hpp"
#include "tandemtune/version.hpp"

namespace tandemtune::cli {
namespace fs = std::filesystem;

Action RegisterPlotCommand(CLI::App& app) {
  struct Options {
    std::string dir;
    std::optional<std::string> model, scenario, fixed;
    std::vector<std::string> sets;
  };
  auto o = std::make_shared<Options>();
  CLI::App* cmd = app.add_subcommand(
      "plot", "Draw the figures of a run folder (with --model, write their data first)");
  cmd->add_option("--dir", o->dir, "The folder: sweep.csv and table.csv, and what run writes")
      ->required();
  cmd->add_option("--model", o->model,
                  "Write the figures' data first, from this model (and --scenario): the schedule "
                  "curve, the membership functions, the waveforms");
  cmd->add_option("--scenario", o->scenario, "With --model: the scenario of the runs");
  cmd->add_option("--set", o->sets, "With --model: override one scenario parameter");
  cmd->add_option("--fixed,--fixed-pz", o->fixed,
                  "With --model: the fixed gain of the waveforms, in the gain's unit (default 200 "
                  "rpm/N for P_Z)");
  return [o, cmd]() {
    if (!cmd->parsed()) return -1;
    if (!fs::is_directory(o->dir)) {
      throw InputError(fmt::format("--dir: {} is not a folder", Echo(o->dir)));
    }
    if (!o->model && (o->scenario || !o->sets.empty() || o->fixed)) {
      throw InputError("--scenario, --set and --fixed go with --model");
    }
    IoPlan plan;
    std::vector<std::string> needed = {"sweep.csv", "table.csv"};
    std::optional<TsModel> model;
    std::optional<Scenario> scenario;
    FigureData data;
    if (o->model) {
      model = LoadModel(*o->model);
      std::vector<Override> overrides;
      for (const std::string& s : o->sets) overrides.push_back(ParseSetOption(s));
      scenario = LoadScenario(o->scenario, overrides);
      data.fixed = ParseFixedGain(*model, o->fixed);
      data.model = &*model;
      data.scenario = &*scenario;
      plan.AddInput("--model", *o->model);
      if (o->scenario) plan.AddInput("--scenario", *o->scenario);
      for (const std::string& f : FigureDataFiles(data)) {
        plan.AddOutput("--dir", (fs::path(o->dir) / f).string());
      }
    } else {
      needed.insert(needed.end(), {"schedule_curve.csv", "membership.csv", "plot.json"});
    }
    for (const std::string& f : needed) {
      if (!fs::exists(fs::path(o->dir) / f)) {
        throw InputError(fmt::format("--dir: {} has no {}; run `tandemtune run`, or give --model",
                                     Echo(o->dir), f));
      }
      plan.AddInput("--dir", (fs::path(o->dir) / f).string());
    }
    AddFigureOutputs(plan, "--dir", o->dir);
    CheckPlan(plan);
    if (o->model) {
      Interruption interruption;
      bool stopped = false;
      if (std::string p = WriteFigureData(data, o->dir, interruption.token(), &stopped);
          !p.empty()) {
        throw std::runtime_error(p);
      }
      if (stopped) {
        std::cerr << "tandemtune: interrupted while writing the time series\n";
        return interruption.exit_code();
      }
    }
    for (const std::string& f : RunPlotScript(o->dir).figures)
      std::cout << fmt::format("wrote {}/{}\n", Echo(o->dir), f);
    return kExitOk;
  };
}

Action RegisterRunCommand(CLI::App& app) {
  struct Options {
    std::optional<std::string> scenario, threads, validate_masses;
    std::vector<std::string> sets;
    std::string out = "out/paper", masses = kDefaultMasses, gains = kDefaultGains;
    std::string fixed = "200";
    int rules = 6;
    bool fresh = false, keep_at_bound = false;
  };
  auto o = std::make_shared<Options>();
  CLI::App* cmd = app.add_subcommand(
      "run", "The whole pipeline: sweep, table, fit, export, validate, figures and report.md");
  cmd->add_option("--scenario", o->scenario,
                  "Scenario YAML file (default: the embedded paper scenario)");
  cmd->add_option("--set", o->sets, "Override one scenario parameter: key=value (repeatable)");
  cmd->add_option("--out", o->out, "Output folder (created if missing)")->capture_default_str();
  cmd->add_option("--masses", o->masses, "Table masses [kg]")->capture_default_str();
  cmd->add_option("--pz", o->gains, "Table gains P_Z [rpm/N]")->capture_default_str();
  cmd->add_option("--validate-masses", o->validate_masses,
                  "Validation masses [kg] (default: 50 steps over the table's masses)");
  cmd->add_option("--fixed-pz", o->fixed, "The fixed gain to compare with [rpm/N]")
      ->capture_default_str();
  cmd->add_option("--rules", o->rules, "Rules of the TS schedule")->capture_default_str();
  cmd->add_flag("--keep-at-bound", o->keep_at_bound,
                "Fit the rows whose optimum is at the end of the gain range too");
  cmd->add_option("--threads", o->threads, "OpenMP threads (default: all cores)");
  cmd->add_flag("--fresh", o->fresh, "Discard checkpoints of another run instead of refusing them");
  return [o, cmd]() {
    if (!cmd->parsed()) return -1;
    const auto start = std::chrono::steady_clock::now();
    // Every input is checked before anything is written.
    std::vector<Override> overrides;
    for (const std::string& s : o->sets) overrides.push_back(ParseSetOption(s));
    GridJob table_job;
    table_job.base = LoadScenario(o->scenario, overrides);
    const int threads = ParseThreads(o->threads);
    if (std::string p =
            MakeTableGrid(ParseAxisFlag("--masses", "payload.mass", o->masses),
                          ParseAxisFlag("--pz", "follower.p_z", o->gains), &table_job.grid);
        !p.empty()) {
      throw InputError(p);
    }
    const std::vector<double>& table_masses = table_job.grid.axes()[0].values;
    TsFitOptions fit;
    fit.rules = o->rules;
    if (std::string p = fit.Validate(table_masses.size()); !p.empty()) {
      throw InputError(fmt::format("--{} (from --masses)", p));
    }
    // Validation over the table's own mass range unless told otherwise.
    const std::string validate_masses = o->validate_masses.value_or(
        DefaultValidationRange(table_masses.front(), table_masses.back()));
    GridJob validate_job = table_job;
    if (std::string p =
            MakeTableGrid(ParseAxisFlag("--validate-masses", "payload.mass", validate_masses),
                          table_job.grid.axes()[1].values, &validate_job.grid);
        !p.empty()) {
      throw InputError(p);
    }
    ValidateOptions validate;
    validate.values_label = "--validate-masses";
    double& fixed = validate.fixed;
    if (std::string p = ParseValue(*FindParameter("follower.p_z"), o->fixed, &fixed); !p.empty()) {
      throw InputError(fmt::format("--fixed-pz: {}", p));
    }
    CheckMemory("grid", JobMemoryBytes(table_job.grid.size() + validate_job.grid.size()));
    const fs::path dir(o->out);
    std::error_code ec;
    if (o->out.empty()) throw InputError("--out: empty path");
    if (fs::exists(dir, ec) && !fs::is_directory(dir, ec)) {
      throw InputError(fmt::format("--out: {} exists and is not a folder", Echo(o->out)));
    }
    auto at = [&](const std::string& name) { return (dir / name).string(); };
    // Every file the run writes, checked against the scenario it reads and against each other
    // before the folder is even created. (The figure data's names depend on the model's domain,
    // so its time series are checked when it is known.)
    {
      IoPlan plan;
      if (o->scenario) plan.AddInput("--scenario", *o->scenario);
      if (fs::is_directory(dir, ec)) {
        for (const char* name : {"table.csv",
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
                                 "run.summary.json"}) {
          plan.AddOutput("--out", at(name));
        }
        AddFigureOutputs(plan, "--out", dir.string());
      }
      CheckPlan(plan);
    }
    fs::create_directories(dir, ec);
    if (ec) {
      throw InputError(fmt::format("--out: cannot create {}: {}", Echo(o->out), ec.message()));
    }
    if (::access(dir.c_str(), W_OK) != 0) {
      throw InputError(fmt::format("--out: {} is not writable", Echo(o->out)));
    }
    const RefineOptions refine;
    // Both stores are opened (and a stale checkpoint refused) before any work; each stage's
    // checkpoint stays until the whole run is done, so a rerun after a later stage was interrupted
    // does not recompute an earlier one.
    JobRunner runner;
    FileStore table_store, validate_store;
    runner.Open(table_store, at("table.csv"), TableJobKey(table_job, refine), o->fresh,
                TableJobRecords(table_job));
    // The effective scenario first: the report's recipes start from this copy.
    WriteOutput(at("scenario.yaml"), ScenarioToYaml(table_job.base));

    std::cout << fmt::format("[1/6] sweep and table: {} x {} grid runs, then the refinement\n",
                             table_masses.size(), table_job.grid.axes()[1].values.size());
    const TableJobResult table =
        RunTableJob(table_job, refine, table_store, runner.Context(threads));
    if (const int code = runner.Finish(table.summary, table_store); code >= 0) return code;
    WriteOutput(at("sweep.csv"), table.sweep_csv);
    WriteOutput(at("table.csv"), table.csv);
    WriteSummary(at("table.csv"), JobSummaryJson("table", table_job, threads, table.summary));

    std::cout << "[2/6] fit the Takagi-Sugeno schedule\n";
    // The same path as `tandemtune fit --table table.csv --scenario scenario.yaml`: the same bytes.
    FitScheduleRequest request;
    request.table_file = "table.csv";
    request.table_text = table.csv;
    request.scenario_file = "scenario.yaml";
    request.scenario = &table_job.base;
    request.options = fit;
    request.keep_at_bound = o->keep_at_bound;
    const TsModel model = FitScheduleOrThrow(std::move(request));
    const std::string model_text = ModelToJson(model);
    WriteOutput(at("model.json"), model_text);

    std::cout << "[3/6] export the schedule: C++ header, .fis, .fll\n";
    WriteOutput(at("pz_schedule.hpp"), ExportCppHeader(model));
    WriteOutput(at("schedule.fis"), ExportFis(model));
    WriteOutput(at("schedule.fll"), ExportFll(model));

    std::cout << fmt::format("[4/6] validate at {} masses\n",
                             validate_job.grid.axes()[0].values.size());
    runner.Open(validate_store, at("validate.csv"),
                ValidateJobKey(validate_job, model_text, validate), o->fresh,
                ValidateJobRecords(validate_job));
    std::string error;
    const ValidateJobResult validation = RunValidateJob(
        validate_job, model, validate, validate_store, runner.Context(threads), &error);
    if (!error.empty()) throw InputError(fmt::format("{}: {}", at("model.json"), error));
    if (const int code = runner.Finish(validation.summary, validate_store); code >= 0) return code;
    WriteOutput(at("validate.csv"), validation.csv);
    WriteSummary(at("validate.csv"),
                 JobSummaryJson("validate", validate_job, threads, validation.summary));
    std::cout << validation.verdict;

    std::cout << "[5/6] time series and curves for the figures\n";
    FigureData data{&table_job.base, &model, fixed};
    {
      IoPlan plan;
      if (o->scenario) plan.AddInput("--scenario", *o->scenario);
      for (const std::string& f : FigureDataFiles(data)) plan.AddOutput("--out", at(f));
      CheckPlan(plan);
    }
    bool stopped = false;
    if (World().root()) {
      if (std::string p =
              WriteFigureData(data, dir.string(), runner.interruption.token(), &stopped);
          !p.empty()) {
        throw std::runtime_error(p);
      }
    }
    if (World().AnyRank(stopped)) {
      std::cerr << "tandemtune: interrupted while writing the time series; run the same command "
                   "again to finish\n";
      return runner.interruption.exit_code();
    }

    std::cout << "[6/6] figures and report.md\n";
    const DrawnFigures plots = RunPlotScript(dir.string());
    ReportInputs report;
    report.scenario = &table_job.base;
    report.table_job = &table_job;
    report.table = &table;
    report.model = &model;
    report.validation = &validation;
    report.fixed_pz = fixed;
    report.plots = &plots;
    report.recipe = {o->masses, o->gains, validate_masses, o->fixed, o->rules, o->keep_at_bound};
    WriteOutput(at("report.md"), MakeReport(report));

    // The stages are done: their checkpoints go, timings go to the summary.
    table_store.Remove();
    validate_store.Remove();
    const double wall =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    WriteSummary(at("run"), {{"tool", "tandemtune"},
                             {"version", kVersion},
                             {"command", "run"},
                             {"threads", threads},
                             {"table_wall_s", table.summary.wall_s},
                             {"validate_wall_s", validation.summary.wall_s},
                             {"wall_s", wall}});
    std::cout << fmt::format(
        "done in {:.1f} s. In {}:\n"
        "  report.md                          the report: tables, fit, figures, how to reproduce\n"
        "  sweep.csv, table.csv               the grid and the adaptation table\n"
        "  model.json                         the fitted schedule\n"
        "  pz_schedule.hpp, schedule.fis/.fll the schedule to fly: C++ header, MATLAB/Octave, "
        "fuzzylite\n"
        "  validate.csv                       schedule vs fixed gain vs optimum\n"
        "  figures/                           {} figures, PNG and SVG\n"
        "  scenario.yaml, timeseries_*.csv, schedule_curve.csv, membership.csv, plot.json\n",
        wall, Echo(o->out), plots.figures.size());
    return kExitOk;
  };
}

}  // namespace tandemtune::cli
