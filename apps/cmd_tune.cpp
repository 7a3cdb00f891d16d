// `tandemtune tune-schedule`: each schedule form fitted from a table (two-stage), then tuned end to
// end on the closed-loop objective summed over the design masses (NLopt), and both compared at
// held-out masses with the per-mass optimum there (docs/optimize.md, "Tuning the schedule itself").
#include <fmt/format.h>

#include <filesystem>
#include <iostream>
#include <memory>
#include <nlohmann/json.hpp>
#include <optional>

#include "cli_common.hpp"
#include "commands.hpp"
#include "long_run.hpp"
#include "plot_script.hpp"
#include "tandemtune/core/scenario_yaml.hpp"
#include "tandemtune/core/text.hpp"
#include "tandemtune/engine/csv_tables.hpp"
#include "tandemtune/fit/exporters.hpp"
#include "tandemtune/fit/model_json.hpp"
#include "tandemtune/studies/figures.hpp"
#include "tandemtune/studies/tune_schedule.hpp"

namespace tandemtune::cli {
namespace {

namespace fs = std::filesystem;

// "poly:2" → "poly2", for file names.
std::string FileStem(const std::string& form) {
  std::string out;
  for (char c : form) {
    if (c != ':') out += c;
  }
  return out;
}

std::vector<std::string> SplitList(const std::string& text) {
  std::vector<std::string> parts(1);
  for (char c : text) {
    if (c == ',') {
      parts.emplace_back();
    } else {
      parts.back() += c;
    }
  }
  return parts;
}

std::string MassList(const std::vector<double>& masses) {
  std::string out;
  for (std::size_t i = 0; i < masses.size(); ++i)
    out += fmt::format("{}{}", i ? ", " : "", masses[i]);
  return out;
}

}  // namespace

Action RegisterTuneScheduleCommand(CLI::App& app) {
  struct Options {
    std::string table, out = "out/tune", forms = "ts,analytic,poly:2,lut:3";
    std::optional<std::string> scenario, design, validate, gains, threads;
    std::vector<std::string> sets;
    int rules = 6, max_evals = 400;
    bool no_figures = false;
    MonteCarloFlags monte_carlo;
  };
  auto o = std::make_shared<Options>();
  CLI::App* cmd = app.add_subcommand(
      "tune-schedule",
      "Fit each schedule form to a table, tune it end to end on the closed loop, compare them");
  o->monte_carlo.Register(cmd);
  cmd->add_option("--table", o->table, "The adaptation table the two-stage schedules are fitted to")
      ->required();
  cmd->add_option("--scenario", o->scenario,
                  "Scenario YAML file the table was tuned for (default: the embedded scenario)");
  cmd->add_option("--set", o->sets, "Override one scenario parameter: key=value (repeatable)");
  cmd->add_option("--forms", o->forms, "The forms to compare: ts, analytic, poly:N, lut:N")
      ->capture_default_str();
  cmd->add_flag("--no-figures", o->no_figures, "Write no figures (no matplotlib needed)");
  cmd->add_option("--design-masses", o->design,
                  "Masses whose summed objective is minimised [kg] (default: the table's)");
  cmd->add_option("--validate-masses", o->validate,
                  "Held-out masses [kg] (default: midway between the design masses)");
  cmd->add_option("--gains", o->gains,
                  "Gain grid of the per-mass optimum at the held-out masses (default 40:10:210 "
                  "for P_Z)");
  cmd->add_option("--rules", o->rules, "Rules of the TS form")->capture_default_str();
  cmd->add_option("--max-evals", o->max_evals,
                  "Evaluations of the summed objective per form (each one run per design mass)")
      ->capture_default_str();
  cmd->add_option("--threads", o->threads, "OpenMP threads (default: all cores)");
  cmd->add_option("--out", o->out, "Output folder (created if missing)")->capture_default_str();
  return [o, cmd]() {
    if (!cmd->parsed()) return -1;
    const Scenario scenario = LoadScenario(o->scenario, o->sets, o->monte_carlo);
    const int threads = ParseThreads(o->threads);
    if (o->max_evals < 1) {
      throw InputError(fmt::format("--max-evals: must be >= 1 (got {})", o->max_evals));
    }
    std::vector<FormSpec> forms;
    std::vector<std::string> names;
    for (const std::string& text : SplitList(o->forms)) {
      FormSpec spec;
      if (Status p = ParseFormSpec(text, &spec); !p.ok())
        throw InputError("--forms: " + p.message());
      if (std::find(names.begin(), names.end(), ToString(spec)) != names.end()) {
        throw InputError(fmt::format("--forms: {} is given twice", ToString(spec)));
      }
      forms.push_back(spec);
      names.push_back(ToString(spec));
    }
    const std::string table_text = ReadInput("--table", o->table, kTableInput);
    AdaptationTable table;
    if (Status p = ParseAdaptationTable(table_text, &table); !p.ok()) {
      throw InputError(fmt::format("{}: {}", EchoPath(o->table), p.message()));
    }
    if (!table.more_outputs.empty() || table.input->key != "payload.mass") {
      throw InputError(fmt::format(
          "{}: tune-schedule tunes one gain over payload.mass; the table schedules {} over {}",
          EchoPath(o->table),
          table.more_outputs.empty() ? table.output->key
                                     : fmt::format("{} gains", table.more_outputs.size() + 1),
          table.input->key));
    }
    const ParameterInfo& gain = *table.output;
    ScheduleObjective design{scenario, &gain, table.by};
    if (o->design) design.masses = ParseAxisFlag("--design-masses", "payload.mass", *o->design);
    ScheduleObjective held_out{scenario, &gain, {}};
    if (o->validate) {
      held_out.masses = ParseAxisFlag("--validate-masses", "payload.mass", *o->validate);
    } else {
      for (std::size_t i = 0; i + 1 < design.masses.size(); ++i) {
        held_out.masses.push_back(0.5 * (design.masses[i] + design.masses[i + 1]));
      }
    }
    if (held_out.masses.empty()) throw InputError("--validate-masses: no held-out mass");
    if (!o->gains && gain.key != "follower.p_z") {
      throw InputError(fmt::format("--gains: required for a table of {}", gain.key));
    }
    ComparisonInputs inputs{
        held_out, ParseAxisFlag("--gains", gain.key, o->gains.value_or("40:10:210")), {}};
    const double scale = inputs.gains.back() - inputs.gains.front();
    if (!(scale > 0)) throw InputError("--gains: needs at least two gains");
    CheckMemory("grid", JobMemoryBytes(held_out.masses.size() * inputs.gains.size()));

    IoPlan plan;
    plan.AddInput("--table", o->table);
    if (o->scenario) plan.AddInput("--scenario", *o->scenario);
    std::vector<std::string> files = {"comparison.csv", "report.md",        "validation.csv",
                                      "plot.json",      "recommended.json", "recommended.hpp"};
    for (const std::string& n : names) {
      files.push_back(FileStem(n) + ".two_stage.json");
      files.push_back(FileStem(n) + ".direct.json");
    }
    const fs::path dir = CheckOutputFolder(o->out, files, plan);
    std::error_code ec;
    if (!o->no_figures && fs::is_directory(dir, ec)) {
      AddFigureOutputs(plan, "--out", dir.string(), kTuneFigureNames);
    }
    CheckPlan(plan);

    // The two-stage schedules first: a form the table cannot carry is refused before any run.
    std::vector<ScheduleModel> starts;
    for (const FormSpec& spec : forms) {
      FitScheduleRequest request;
      request.table_file = o->table;
      request.table_text = table_text;
      request.scenario = &scenario;
      request.scenario_file = o->scenario.value_or("(the embedded scenario)");
      request.options.rules = o->rules;
      request.form = spec;
      FitScheduleResult fitted = FitSchedule(std::move(request));
      if (!fitted.error.empty()) throw InputError(fitted.error);
      starts.push_back(std::move(fitted.set.gains.front()));
    }
    CreateOutputFolder(o->out);
    JobRunner runner;
    const JobContext context = runner.Context(threads);
    const auto interrupted = [&] {
      std::cerr << "tandemtune: tune-schedule interrupted; nothing written\n";
      return runner.interruption.exit_code();
    };
    std::cout << fmt::format("per-mass optimum at {} held-out masses\n", held_out.masses.size())
              << std::flush;
    const ValidationOptima optima = FindValidationOptima(inputs, context);
    if (!optima.error.empty()) throw InputError(optima.error);
    if (optima.interrupted) return interrupted();
    const std::vector<std::string> warnings =
        ComparisonWarnings(table.by, table.gains, inputs, design.masses, gain, &optima);
    for (const std::string& w : warnings) Warn(w);
    std::vector<FormComparisonRow> rows;
    std::vector<ScheduleModel> row_models;                     // each row's schedule
    std::vector<std::pair<std::string, std::string>> outputs;  // file, text
    for (std::size_t k = 0; k < forms.size(); ++k) {
      DirectTuneOptions options;
      options.max_evals = o->max_evals;
      options.scale = scale;
      options.threads = threads;
      options.stop = context.stop;
      runner.progress.Begin("tune " + names[k], static_cast<std::size_t>(o->max_evals), 0,
                            "evaluations");
      options.on_eval = [&](int, double) { runner.progress.Advance(); };
      const DirectTuneResult tuned = TuneScheduleDirect(design, starts[k], options);
      runner.progress.End();
      if (tuned.stopped) return interrupted();
      // The acceleration-matching law itself, κ = 1 (M35), beside the fitted and the tuned κ: what
      // the physics gives with nothing fitted.
      if (forms[k].form == ScheduleForm::kAnalytic) {
        ScheduleModel law = starts[k];
        law.law.kappa = 1.0;
        FormComparisonRow row;
        row.form = names[k];
        row.stage = "law (kappa = 1)";
        bool stopped = false;
        std::vector<double> at_design =
            EvaluateSchedule(design, law, threads, context.stop, &stopped);
        for (double v : at_design) row.design_sum += v;
        CompareWithOptima(EvaluateSchedule(held_out, law, threads, context.stop, &stopped), optima,
                          &row);
        if (stopped) return interrupted();
        rows.push_back(row);
        row_models.push_back(law);
      }
      for (const bool direct : {false, true}) {
        const ScheduleModel& m = direct ? tuned.model : starts[k];
        FormComparisonRow row;
        row.form = names[k];
        row.stage = direct ? "direct" : "two-stage";
        row.parameters = m.Parameters();
        row.design_sum = direct ? tuned.best : tuned.start;
        row.evals = direct ? tuned.evals : 0;
        bool stopped = false;
        CompareWithOptima(EvaluateSchedule(held_out, m, threads, context.stop, &stopped), optima,
                          &row);
        if (stopped) return interrupted();
        rows.push_back(row);
        row_models.push_back(m);
        outputs.emplace_back(FileStem(names[k]) + (direct ? ".direct.json" : ".two_stage.json"),
                             ModelToJson(m));
      }
      std::cout << fmt::format("{}: summed objective {:.3f} -> {:.3f} mm in {} evaluations ({})\n",
                               names[k], 1000 * tuned.start, 1000 * tuned.best, tuned.evals,
                               tuned.nlopt_result)
                << std::flush;
    }
    const std::string markdown = ComparisonMarkdown(rows, scenario.tuning.metric);
    std::string report = fmt::format(
        "# Schedule forms: two-stage against end-to-end\n\n"
        "- Scenario: {}; the gain {} over payload.mass; objective {}.\n"
        "- Two-stage: each form fitted to the table {}.\n"
        "- Direct: from the two-stage schedule, NLopt LN_SBPLX (bounded, each parameter within ± "
        "{} of its start) on the objective summed over the {} design masses ({} kg), at most {} "
        "evaluations.\n"
        "- Validation at {} held-out masses ({} kg), against the per-mass optimum there (grid {} "
        "to {}, then refined); a ratio of 1 is the optimum, and below 1 where the optimum lies at "
        "the end of that grid and the schedule beyond it.\n\n",
        o->scenario ? Echo(*o->scenario) : "the embedded scenario", gain.key,
        ObjectiveLabel(scenario.tuning), EchoPath(o->table), scale, design.masses.size(),
        MassList(design.masses), o->max_evals, held_out.masses.size(), MassList(held_out.masses),
        inputs.gains.front(), inputs.gains.back());
    if (!warnings.empty()) {
      report += "## Warnings\n\n";
      for (const std::string& w : warnings) report += "- " + w + "\n";
      report += "\n";
    }
    report += markdown;
    // The form to fly, its model and its header (docs/optimize.md, "Which form to fly").
    const FormRecommendation pick =
        RecommendForm(rows, scenario.acceptance.max_error, scenario.tuning.metric);
    std::string recommendation = "\n## What to fly\n\n";
    if (pick.row < rows.size()) {
      ScheduleModel chosen = row_models[pick.row];
      recommendation += fmt::format(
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
      outputs.emplace_back("recommended.json", ModelToJson(chosen));
      outputs.emplace_back("recommended.hpp", ExportCppHeader(chosen, header));
    } else {
      recommendation += pick.why + ": there is nothing to recommend.\n";
    }
    nlohmann::json plot = {
        {"recommended_form", pick.row < rows.size() ? rows[pick.row].form : ""},
        {"recommended_stage", pick.row < rows.size() ? rows[pick.row].stage : ""},
        {"max_error", scenario.acceptance.max_error},
        {"unit", scenario.tuning.metric == MetricKind::kIae ? "m*s" : "m"}};
    outputs.emplace_back("comparison.csv", ComparisonCsv(rows));
    outputs.emplace_back("validation.csv", ComparisonValidationCsv(rows, optima));
    outputs.emplace_back("plot.json", plot.dump(2) + "\n");
    for (const auto& [name, text] : outputs) WriteOutput((dir / name).string(), text);
    DrawnFigures figures;
    if (!o->no_figures) {
      figures = DrawOrSay([](const std::string& d) { return RunFolderScript("tune_plot.py", d); },
                          dir.string());
    }
    if (!figures.problem.empty()) {
      recommendation += fmt::format("\nNo figures were drawn: {}\n", figures.problem);
    }
    WriteOutput((dir / "report.md").string(), report + recommendation);
    std::cout << "\n"
              << markdown << recommendation.substr(1)
              << fmt::format("wrote {} files in {}\n", outputs.size() + 1 + figures.figures.size(),
                             EchoPath(o->out));
    return kExitOk;
  };
}

}  // namespace tandemtune::cli
