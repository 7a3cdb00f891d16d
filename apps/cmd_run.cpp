// `tandemtune run`: the whole pipeline in one command — sweep and table, fit, export, validate, the
// data of the figures, the figures, and report.md — into one folder with stable file names. And
// `tandemtune plot`, the figures of such a folder (or of a folder made step by step).
#include <fmt/format.h>
#include <fmt/ranges.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <memory>
#include <optional>
#include <type_traits>

#include "cli_common.hpp"
#include "commands.hpp"
#include "long_run.hpp"
#include "plot_script.hpp"
#include "tandemtune/core/composition.hpp"
#include "tandemtune/core/scenario_yaml.hpp"
#include "tandemtune/core/text.hpp"
#include "tandemtune/core/version.hpp"
#include "tandemtune/fit/exporters.hpp"
#include "tandemtune/fit/model_json.hpp"
#include "tandemtune/studies/figures.hpp"
#include "tandemtune/studies/run_folder.hpp"
#include "tandemtune/studies/study.hpp"

namespace tandemtune::cli {
namespace fs = std::filesystem;

namespace {

// The report's recipes (RunRecipe): the CLI's own commands for the run as given.
struct RunOptionsText {
  std::string masses, gains, validate_masses, fixed_pz;
  int rules = 6;
  bool keep_at_bound = false;
  std::vector<std::string> more_gains;  // "key=range" of each further gain, as given
};

// " --gain key=range" for each further gain.
std::string MoreGains(const RunOptionsText& r) {
  std::string out;
  for (const std::string& g : r.more_gains) out += " --gain " + ShellQuote(g);
  return out;
}

std::string RunRecipeCommand(const RunOptionsText& r, const std::string& out) {
  return fmt::format(
      "tandemtune run --scenario scenario.yaml --out {} --masses {} --pz {}{} --validate-masses {} "
      "--fixed-pz {} --rules {}{}",
      ShellQuote(out), ShellQuote(r.masses), ShellQuote(r.gains), MoreGains(r),
      ShellQuote(r.validate_masses), ShellQuote(r.fixed_pz), r.rules,
      r.keep_at_bound ? " --keep-at-bound" : "");
}

std::vector<std::string> StepByStepCommands(const RunOptionsText& r) {
  // A table of several gains gives each one's grid with --gain, P_Z's too.
  const std::string grid =
      r.more_gains.empty()
          ? fmt::format("--masses {} --pz {}", ShellQuote(r.masses), ShellQuote(r.gains))
          : fmt::format("--masses {} --gain {}{}", ShellQuote(r.masses),
                        ShellQuote("follower.p_z=" + r.gains), MoreGains(r));
  return {
      fmt::format(
          "tandemtune table --scenario scenario.yaml {} --sweep-out sweep.csv --out table.csv",
          grid),
      fmt::format("tandemtune fit --table table.csv --scenario scenario.yaml --rules {}{} --out "
                  "model.json",
                  r.rules, r.keep_at_bound ? " --keep-at-bound" : ""),
      fmt::format(
          "tandemtune validate --model model.json --scenario scenario.yaml --masses {} --pz "
          "{}{} --fixed-pz {} --out validate.csv",
          ShellQuote(r.validate_masses), ShellQuote(r.gains), MoreGains(r), ShellQuote(r.fixed_pz)),
      "tandemtune export --model model.json --acceptance validate.csv.summary.json --header "
      "pz_schedule.hpp --fis schedule.fis --fll schedule.fll",
      fmt::format(
          "tandemtune plot --dir . --model model.json --scenario scenario.yaml --fixed-pz {}",
          ShellQuote(r.fixed_pz))};
}

RunRecipe Recipe(const RunOptionsText& r) {
  return {RunRecipeCommand(r, "reproduced"), StepByStepCommands(r),
          "tandemtune run --laws force,far_end,position --grips pin,rigid"};
}

}  // namespace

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
      throw InputError(fmt::format("--dir: {} is not a folder", EchoPath(o->dir)));
    }
    if (!o->model && (o->scenario || !o->sets.empty() || o->fixed)) {
      throw InputError("--scenario, --set and --fixed go with --model");
    }
    IoPlan plan;
    std::optional<ScheduleSet> model;
    std::optional<Scenario> scenario;
    FigureData data;
    if (o->model) {
      model = ParseModelSet(*o->model, ReadInput("--model", *o->model, kModelInput));
      std::vector<Override> overrides;
      for (const std::string& s : o->sets) overrides.push_back(ParseSetOption(s));
      scenario = LoadScenario(o->scenario, overrides);
      data.fixed = ParseFixedGain(model->gains.front(), o->fixed);
      data.model = &model->gains.front();
      if (model->gains.size() > 1) data.set = &*model;
      data.scenario = &*scenario;
      plan.AddInput("--model", *o->model);
      if (o->scenario) plan.AddInput("--scenario", *o->scenario);
    }
    if (std::string p = PlanFigures(o->dir, "--dir", o->model ? &data : nullptr, &plan);
        !p.empty()) {
      throw InputError(fmt::format("--dir: {}; run `tandemtune run`, or give --model", p));
    }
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
      std::cout << fmt::format("wrote {}/{}\n", EchoPath(o->dir), f);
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
    std::vector<std::string> laws, grips, more_gains;
    MonteCarloFlags monte_carlo;
  };
  auto o = std::make_shared<Options>();
  CLI::App* cmd = app.add_subcommand(
      "run", "The whole pipeline: sweep, table, fit, export, validate, figures and report.md");
  o->monte_carlo.Register(cmd);
  cmd->add_option("--scenario", o->scenario,
                  "Scenario YAML file (default: the embedded paper scenario)");
  cmd->add_option("--set", o->sets, "Override one scenario parameter: key=value (repeatable)");
  cmd->add_option("--out", o->out, "Output folder (created if missing)")->capture_default_str();
  cmd->add_option("--masses", o->masses, "Table masses [kg] (0.25:0.25:5 on the physical coupling)")
      ->capture_default_str();
  cmd->add_option("--pz", o->gains, "Table gains P_Z [rpm/N]")->capture_default_str();
  cmd->add_option("--gain", o->more_gains,
                  "A further gain tuned jointly with P_Z, and its grid: key=a:step:b or key=a,b,c "
                  "(repeatable)");
  cmd->add_option("--validate-masses", o->validate_masses,
                  "Validation masses [kg] (default: 50 steps over the table's masses)");
  cmd->add_option("--fixed-pz", o->fixed, "The fixed gain to compare with [rpm/N]")
      ->capture_default_str();
  cmd->add_option("--rules", o->rules, "Rules of the TS schedule")->capture_default_str();
  cmd->add_flag("--keep-at-bound", o->keep_at_bound,
                "Fit the rows whose optimum is at the end of the gain range too");
  cmd->add_option("--threads", o->threads, "OpenMP threads (default: all cores)");
  cmd->add_flag("--fresh", o->fresh, "Discard checkpoints of another run instead of refusing them");
  cmd->add_option("--laws", o->laws,
                  fmt::format("The study of the physical coupling (docs/physical.md): these "
                              "follower laws ({}), one run each per grip, side by side",
                              fmt::join(FollowerLawNames(), ", ")))
      ->delimiter(',');
  cmd->add_option("--grips", o->grips, "With --laws: these grips (pin, rigid; default both)")
      ->delimiter(',');
  return [o, cmd]() {
    if (!cmd->parsed()) return -1;
    const bool study = !o->laws.empty() || !o->grips.empty();
    // The study's grid avoids the masses the physical coupling refuses.
    if (study && o->masses == kDefaultMasses) o->masses = kDefaultBeamMasses;
    // Every input is checked before anything is written.
    RunFolderOptions run;
    run.scenario = LoadScenario(o->scenario, o->sets, o->monte_carlo);
    // A beam of its own refuses m_P < 0.1 kg: its default grid starts at 0.25 kg, as the study's.
    if (o->masses == kDefaultMasses) o->masses = DefaultMasses(run.scenario.simulation.coupling);
    run.scenario_path = o->scenario.value_or("");
    const int threads = ParseThreads(o->threads);
    run.masses = ParseAxisFlag("--masses", "payload.mass", o->masses);
    run.gains = ParseAxisFlag("--pz", "follower.p_z", o->gains);
    for (const std::string& text : o->more_gains) {  // tuned jointly with P_Z
      SweepAxis axis;
      std::vector<std::string> warnings;
      if (std::string p = ParseKeyAxisText("--gain", text, &axis.param, &axis.values, &warnings);
          !p.empty()) {
        throw InputError(p);
      }
      for (const std::string& w : warnings) Warn(w);
      if (axis.param->key == "follower.p_z" || axis.param->key == "payload.mass") {
        throw InputError(fmt::format("--gain {}: give it with {}", axis.param->key,
                                     axis.param->key == "follower.p_z" ? "--pz" : "--masses"));
      }
      run.more_gains.push_back(std::move(axis));
    }
    // Validation over the table's own mass range unless told otherwise.
    const std::string validate_masses =
        o->validate_masses.value_or(DefaultValidationRange(run.masses.front(), run.masses.back()));
    run.validate_masses = ParseAxisFlag("--validate-masses", "payload.mass", validate_masses);
    std::size_t gain_points = run.gains.size();
    for (const SweepAxis& a : run.more_gains) gain_points *= a.values.size();
    CheckMemory("grid",
                JobMemoryBytes((run.masses.size() + run.validate_masses.size()) * gain_points));
    if (study && !run.more_gains.empty()) throw InputError("--gain: not with --laws");
    run.fit.rules = o->rules;
    if (Status p = ParseValue(*FindParameter("follower.p_z"), o->fixed, &run.fixed); !p.ok()) {
      throw InputError(fmt::format("--fixed-pz: {}", p.message()));
    }
    run.keep_at_bound = o->keep_at_bound;
    run.fresh = o->fresh;
    run.recipe = Recipe({o->masses, o->gains, validate_masses, o->fixed, o->rules, o->keep_at_bound,
                         o->more_gains});
    run.spellings = &CliSpellings();
    StudyOptions options;
    if (study) {
      if (o->laws.empty()) throw InputError("--grips: goes with --laws");
      if (o->grips.empty()) o->grips = {"pin", "rigid"};
      // Each name a choice of the schema key it stands for.
      const auto choices = [](const char* flag, const char* key,
                              const std::vector<std::string>& names, auto* out) {
        using Enum = typename std::remove_pointer_t<decltype(out)>::value_type;
        for (const std::string& name : names) {
          double v = 0.0;
          if (Status p = ParseValue(*FindParameter(key), name, &v); !p.ok()) {
            throw InputError(fmt::format("{}: {}", flag, p.message()));
          }
          out->push_back(static_cast<Enum>(static_cast<int>(v)));
        }
      };
      choices("--laws", "follower.law", o->laws, &options.laws);
      choices("--grips", "grip.kind", o->grips, &options.grips);
      options.run = run;
      if (std::string p = ValidateStudy(options); !p.empty()) throw InputError(p);
    } else if (std::string p = run.Validate(); !p.empty()) {
      throw InputError(p);
    }
    // Every file the run writes, checked against the scenario it reads and against each other
    // before the folder is even created. (The figure data's names depend on the model's domain,
    // so its time series are checked when it is known.)
    IoPlan plan;
    if (o->scenario) plan.AddInput("--scenario", *o->scenario);
    const fs::path dir = CheckOutputFolder(o->out, study ? StudyFiles() : RunFolderFiles(), plan);
    std::error_code ec;
    if (fs::is_directory(dir, ec)) {
      if (study) {
        AddFigureOutputs(plan, "--out", dir.string(), kStudyFigureNames);
      } else {
        AddFigureOutputs(plan, "--out", dir.string());
      }
    }
    CheckPlan(plan);
    CreateOutputFolder(o->out);
    JobRunner runner;
    RunFolderHooks hooks;
    hooks.on_stage = [](const std::string& line) { std::cout << line << "\n" << std::flush; };
    hooks.on_warning = Warn;
    hooks.draw = [](const std::string& d) { return DrawOrSay(RunPlotScript, d); };
    // An interrupted run or study says how far it got; the rerun resumes.
    const auto stopped = [&](const std::string& how_far) {
      if (World().root()) {
        std::cerr << fmt::format("tandemtune: {}: run the same command again to resume\n", how_far);
      }
      return runner.interruption.exit_code();
    };
    if (study) {
      const StudySummary s =
          RunStudy(options, dir.string(), runner.Context(threads), hooks,
                   [](const std::string& d) { return DrawOrSay(RunStudyPlotScript, d); });
      if (!s.error.empty()) throw InputError(s.error);
      if (s.interrupted) return stopped(s.stopped);
      std::cout << fmt::format("done: {} cases; {}/study.md compares them, {} figures\n",
                               s.cases.size(), EchoPath(o->out), s.figures.figures.size());
      return kExitOk;
    }
    const RunFolderSummary r = RunFolder(run, dir.string(), runner.Context(threads), hooks);
    if (!r.error.empty()) throw InputError(r.error);
    if (r.interrupted) return stopped(r.stopped);
    const bool passed = r.validation.acceptance.passed;
    std::cout << fmt::format(
        "done in {:.1f} s. In {}:\n"
        "  report.md                          the report: tables, fit, figures, how to reproduce\n"
        "  sweep.csv, table.csv               the grid and the adaptation table\n"
        "  model.json                         the fitted schedule\n"
        "  pz_schedule.hpp, schedule.fis/.fll the schedule as C++ header, MATLAB/Octave, "
        "fuzzylite{}\n"
        "  validate.csv                       schedule vs fixed gain vs optimum, and its "
        "acceptance\n"
        "  figures/                           {} figures, PNG and SVG\n"
        "  scenario.yaml, timeseries_*.csv, schedule_curve.csv, membership.csv, plot.json\n",
        r.wall_s, EchoPath(o->out),
        passed ? " (it passed the acceptance)" : ": it FAILED the acceptance, not one to fly",
        r.figures.figures.size());
    return r.validation.acceptance.passed ? kExitOk : kExitNotAccepted;
  };
}

}  // namespace tandemtune::cli
