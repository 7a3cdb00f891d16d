// `tandemtune run` (issue 5): the whole pipeline in one command — sweep and table, fit, export,
// validate, the time series for the figures, the figures, and report.md — into one folder with
// stable file names. And `tandemtune plot`, the figures of such a folder.
#include <fmt/format.h>
#include <sys/wait.h>
#include <unistd.h>

#include <array>
#include <cerrno>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <memory>
#include <optional>

#include "article_data.hpp"
#include "cli_common.hpp"
#include "commands.hpp"
#include "distributed.hpp"
#include "jobs.hpp"
#include "report.hpp"
#include "tandemtune/exporters.hpp"
#include "tandemtune/scenario_yaml.hpp"
#include "tandemtune/text.hpp"
#include "tandemtune/ts_fit.hpp"
#include "tandemtune/ts_json.hpp"
#include "timeseries.hpp"

namespace tandemtune::cli {
namespace fs = std::filesystem;

namespace {

// The plotting script: $TANDEMTUNE_PLOT_SCRIPT, else beside the installed executable
// (<prefix>/share/tandemtune/plot.py), else the source tree's scripts/plot.py.
std::string FindPlotScript() {
  if (const char* env = std::getenv("TANDEMTUNE_PLOT_SCRIPT")) return env;
  std::error_code ec;
  const fs::path exe = fs::read_symlink("/proc/self/exe", ec);
  if (!ec) {
    const fs::path installed = exe.parent_path().parent_path() / "share" / "tandemtune" / "plot.py";
    if (fs::exists(installed, ec)) return installed.string();
  }
  return std::string(TANDEMTUNE_SOURCE_DIR) + "/scripts/plot.py";
}

// The waveform masses of the article (Figs. 16, 17) inside the validated range, else the heaviest.
std::vector<double> WaveformMasses(const std::vector<double>& validated) {
  std::vector<double> masses;
  for (double m : {4.0, 4.5, 5.0}) {
    if (m >= validated.front() && m <= validated.back()) masses.push_back(m);
  }
  if (masses.empty()) masses.push_back(validated.back());
  return masses;
}

std::string TimeSeriesName(double mass, const char* kind) {
  return fmt::format("timeseries_{:g}kg_{}.csv", mass, kind);
}

}  // namespace

void AddFigureOutputs(IoPlan& plan, const std::string& label, const std::string& dir) {
  for (const char* name : kFigureNames) {
    for (const char* ext : {".png", ".svg"}) {
      plan.AddOutput(label, (fs::path(dir) / "figures" / (std::string(name) + ext)).string());
    }
  }
}

PlotOutcome RunPlotScript(const std::string& dir) {
  PlotOutcome outcome;
  if (!GetWorld().root()) return outcome;  // under MPI, rank 0 draws
  const std::string script = FindPlotScript();
  if (!fs::exists(script))
    throw std::runtime_error(fmt::format("plot script {} not found", script));
  const std::string python = fs::exists("/usr/bin/python3") ? "/usr/bin/python3" : "python3";
  // fork and exec with an argument vector, never a shell: a folder name is only ever a name.
  int fds[2];
  if (::pipe(fds) != 0) throw std::runtime_error("cannot start the plot script: no pipe");
  const pid_t pid = ::fork();
  if (pid < 0) throw std::runtime_error("cannot start the plot script: fork failed");
  if (pid == 0) {
    ::dup2(fds[1], STDOUT_FILENO);
    ::dup2(fds[1], STDERR_FILENO);
    ::close(fds[0]);
    ::close(fds[1]);
    const char* argv[] = {python.c_str(), script.c_str(), dir.c_str(), nullptr};
    ::execvp(argv[0], const_cast<char* const*>(argv));
    ::_exit(127);
  }
  ::close(fds[1]);
  std::string output;
  std::array<char, 512> buffer{};
  for (ssize_t n; (n = ::read(fds[0], buffer.data(), buffer.size())) != 0;) {
    if (n < 0) {
      if (errno == EINTR) continue;
      break;
    }
    output.append(buffer.data(), static_cast<std::size_t>(n));
  }
  ::close(fds[0]);
  int status = 0;
  while (::waitpid(pid, &status, 0) < 0 && errno == EINTR) {
  }
  if (WIFEXITED(status) && WEXITSTATUS(status) == 2) {  // the script refused an input
    const std::size_t at = output.find("error: ");
    const std::string line = at == std::string::npos ? output : output.substr(at + 7);
    throw InputError(line.substr(0, line.find('\n')));
  }
  if (status != 0) {
    throw std::runtime_error(
        fmt::format("the plot script failed ({}): {}", script, OneLine(output, 2000)));
  }
  std::size_t start = 0;
  for (std::size_t end; (end = output.find('\n', start)) != std::string::npos; start = end + 1) {
    const std::string line = output.substr(start, end - start);
    if (line.starts_with("figures/")) outcome.figures.push_back(line);
    if (line.starts_with("matplotlib ")) outcome.matplotlib = line.substr(11);
  }
  return outcome;
}

Action RegisterPlotCommand(CLI::App& app) {
  auto dir = std::make_shared<std::string>();
  CLI::App* cmd = app.add_subcommand("plot", "Draw the figures of a `tandemtune run` folder");
  cmd->add_option("--dir", *dir, "The run folder")->required();
  return [dir, cmd]() {
    if (!cmd->parsed()) return -1;
    if (!fs::is_directory(*dir)) {
      throw InputError(fmt::format("--dir: {} is not a folder", Echo(*dir)));
    }
    IoPlan plan;
    for (const char* needed : {"sweep.csv", "table.csv", "schedule_curve.csv", "membership.csv"}) {
      if (!fs::exists(fs::path(*dir) / needed)) {
        throw InputError(
            fmt::format("--dir: {} has no {}; run `tandemtune run` first", Echo(*dir), needed));
      }
      plan.AddInput("--dir", (fs::path(*dir) / needed).string());
    }
    AddFigureOutputs(plan, "--dir", *dir);
    CheckPlan(plan);
    for (const std::string& f : RunPlotScript(*dir).figures)
      std::cout << fmt::format("wrote {}/{}\n", *dir, f);
    return kExitOk;
  };
}

Action RegisterRunCommand(CLI::App& app) {
  struct Options {
    std::optional<std::string> scenario, threads;
    std::vector<std::string> sets;
    std::string out = "out/paper", masses = kDefaultMasses, gains = kDefaultGains;
    std::string validate_masses = "0.1:0.1:5", fixed = "200";
    int rules = 6;
    bool fresh = false;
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
  cmd->add_option("--validate-masses", o->validate_masses, "Validation masses [kg]")
      ->capture_default_str();
  cmd->add_option("--fixed-pz", o->fixed, "The fixed gain to compare with [rpm/N]")
      ->capture_default_str();
  cmd->add_option("--rules", o->rules, "Rules of the TS schedule")->capture_default_str();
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
    table_job.threads = ParseThreads(o->threads);
    if (std::string p =
            MakeTableGrid(ParseAxisFlag("--masses", "payload.mass", o->masses),
                          ParseAxisFlag("--pz", "follower.p_z", o->gains), &table_job.grid);
        !p.empty()) {
      throw InputError(p);
    }
    const std::size_t points = table_job.grid.axes()[0].values.size();
    TsFitOptions fit;
    fit.rules = o->rules;
    fit.source = "table.csv";
    if (std::string p = fit.Validate(points); !p.empty()) {
      throw InputError(fmt::format("--{} (from --masses)", p));
    }
    GridJob validate_job = table_job;
    if (std::string p =
            MakeTableGrid(ParseAxisFlag("--validate-masses", "payload.mass", o->validate_masses),
                          table_job.grid.axes()[1].values, &validate_job.grid);
        !p.empty()) {
      throw InputError(p);
    }
    double fixed = 0.0;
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
    // before the folder is even created.
    const std::vector<double> wave_masses = WaveformMasses(validate_job.grid.axes()[0].values);
    {
      IoPlan plan;
      if (o->scenario) plan.AddInput("--scenario", *o->scenario);
      const bool exists = fs::is_directory(dir, ec);
      if (exists) {
        AddJobOutputs(plan, "--out", at("table.csv"));
        AddJobOutputs(plan, "--out", at("validate.csv"));
        for (const char* name :
             {"sweep.csv", "model.json", "pz_schedule.hpp", "schedule.fis", "schedule.fll",
              "scenario.yaml", "schedule_curve.csv", "membership.csv", "article_table1.csv",
              "article_table2.csv", "article_table3.csv", "report.md", "run.summary.json"}) {
          plan.AddOutput("--out", at(name));
        }
        for (double m : wave_masses) {
          for (const char* kind : {"fixed", "schedule"}) {
            plan.AddOutput("--out", at(TimeSeriesName(m, kind)));
          }
        }
        if (fs::exists(dir / "figures", ec)) AddFigureOutputs(plan, "--out", dir.string());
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
    Interruption interruption;

    std::cout << fmt::format("[1/6] sweep and table: {} x {} grid runs, then the refinement\n",
                             points, table_job.grid.axes()[1].values.size());
    const TableJob table = RunTableJob(table_job, refine, at("table.csv"), at("sweep.csv"),
                                       o->fresh, interruption, /*keep_checkpoint=*/true);
    if (table.interrupted) return table.exit_code;

    std::cout << "[2/6] fit the Takagi-Sugeno schedule\n";
    std::vector<double> masses, gains;
    for (const TableRow& r : table.refined.rows) {
      if (r.status == RowStatus::kOk || r.status == RowStatus::kAtBound) {
        masses.push_back(r.mass);
        gains.push_back(r.pz_opt);
      }
    }
    TsModel model;
    if (std::string p = fit.Validate(masses.size()); !p.empty()) {
      throw std::runtime_error(fmt::format("only {} masses have an optimum: {}", masses.size(), p));
    }
    if (std::string p = FitTsModel(masses, gains, fit, &model); !p.empty())
      throw std::runtime_error(p);
    const std::string model_text = ModelToJson(model);
    WriteOutput(at("model.json"), model_text);

    std::cout << "[3/6] export the schedule: C++ header, .fis, .fll\n";
    WriteOutput(at("pz_schedule.hpp"), ExportCppHeader(model));
    WriteOutput(at("schedule.fis"), ExportFis(model));
    WriteOutput(at("schedule.fll"), ExportFll(model));

    std::cout << fmt::format("[4/6] validate at {} masses\n",
                             validate_job.grid.axes()[0].values.size());
    const ValidateJob validation = RunValidateJob(validate_job, model, model_text, fixed, refine,
                                                  at("validate.csv"), o->fresh, interruption, true);
    if (validation.interrupted) return validation.exit_code;
    std::cout << validation.verdict;

    std::cout << "[5/6] time series and curves for the figures\n";
    WriteOutput(at("scenario.yaml"), ScenarioToYaml(table_job.base));
    std::string curve = "mass_kg,pz_schedule_rpm_per_N\n";
    std::string membership = "mass_kg";
    for (const TsRule& r : model.rules) membership += "," + r.label;
    membership += '\n';
    for (int i = 0; i <= 500; ++i) {
      const double m = model.domain_min + (model.domain_max - model.domain_min) * i / 500.0;
      curve += fmt::format("{:.17g},{:.17g}\n", m, model.Evaluate(m));
      membership += fmt::format("{:.17g}", m);
      for (const TsRule& r : model.rules)
        membership += fmt::format(",{:.17g}", r.premise.Degree(m));
      membership += '\n';
    }
    WriteOutput(at("schedule_curve.csv"), curve);
    WriteOutput(at("membership.csv"), membership);
    std::string a1 = "pz_rpm_per_N,err_cm\n", a2 = "mass_kg,pz_opt_rpm_per_N\n",
                a3 = "mass_kg,pz_fixed_rpm_per_N,err_fixed_cm,pz_opt_rpm_per_N,err_min_cm\n";
    for (const auto& r : article::kTable1) a1 += fmt::format("{},{}\n", r.pz_rpm_per_N, r.err_cm);
    for (const auto& r : article::kTable2)
      a2 += fmt::format("{},{}\n", r.mass_kg, r.pz_opt_rpm_per_N);
    for (const auto& r : article::kTable3) {
      a3 += fmt::format("{},{},{},{},{}\n", r.mass_kg, r.pz_fixed_rpm_per_N, r.err_fixed_cm,
                        r.pz_opt_rpm_per_N, r.err_min_cm);
    }
    WriteOutput(at("article_table1.csv"), a1);
    WriteOutput(at("article_table2.csv"), a2);
    WriteOutput(at("article_table3.csv"), a3);
    std::vector<std::string> series;
    for (double m : wave_masses) {
      for (const char* kind : {"fixed", "schedule"}) {
        Scenario s = table_job.base;
        s.payload.mass = m;
        s.follower.p_z =
            std::string(kind) == "fixed" ? fixed : ScheduledGain(model, "model.json", m);
        const std::string name = TimeSeriesName(m, kind);
        if (SimulateToCsv(s, at(name), interruption.token()).status == RunStatus::kStopped) {
          std::cerr << "tandemtune: interrupted while writing the time series; run the same "
                       "command again to finish\n";
          return interruption.exit_code();
        }
        series.push_back(name);
      }
    }

    std::cout << "[6/6] figures and report.md\n";
    const PlotOutcome plots = RunPlotScript(dir.string());
    ReportInputs report;
    report.scenario_yaml = ScenarioToYaml(table_job.base);
    report.table_job = &table_job;
    report.table = &table;
    report.model = &model;
    report.validation = &validation;
    report.fixed_pz = fixed;
    report.plots = &plots;
    report.command = fmt::format(
        "tandemtune run --out {} --masses {} --pz {} --validate-masses {} "
        "--fixed-pz {} --rules {}",
        o->out, o->masses, o->gains, o->validate_masses, o->fixed, o->rules);
    if (o->scenario) report.command += " --scenario " + *o->scenario;
    for (const std::string& s : o->sets) report.command += " --set " + s;
    WriteOutput(at("report.md"), MakeReport(report));

    // The stages are done: their checkpoints go, timings go to the summary.
    std::remove((at("table.csv") + ".checkpoint").c_str());
    std::remove((at("validate.csv") + ".checkpoint").c_str());
    const double wall =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    WriteSummary(at("run"), {{"tool", "tandemtune"},
                             {"version", TANDEMTUNE_VERSION},
                             {"command", "run"},
                             {"threads", table_job.threads},
                             {"table_wall_s", table.wall_s},
                             {"validate_wall_s", validation.wall_s},
                             {"wall_s", wall}});
    std::cout << fmt::format(
        "done in {:.1f} s. In {}:\n"
        "  report.md                          the report: tables beside the article's, fit, "
        "figures\n"
        "  sweep.csv, table.csv               the grid and the adaptation table (Tables 1, 2)\n"
        "  model.json                         the fitted schedule\n"
        "  pz_schedule.hpp, schedule.fis/.fll the schedule to fly: C++ header, MATLAB/Octave, "
        "fuzzylite\n"
        "  validate.csv                       schedule vs fixed gain vs optimum (Table 3, wider)\n"
        "  figures/                           {} figures, PNG and SVG\n"
        "  scenario.yaml, timeseries_*.csv, schedule_curve.csv, membership.csv, "
        "article_table*.csv\n",
        wall, o->out, plots.figures.size());
    return kExitOk;
  };
}

}  // namespace tandemtune::cli
