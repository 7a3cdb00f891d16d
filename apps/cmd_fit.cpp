// `tandemtune fit` and `tandemtune export`: the TS schedule from an adaptation table, and
// the schedule as a C++ header, MATLAB .fis and fuzzylite .fll.
#include <fmt/format.h>

#include <iostream>
#include <memory>
#include <optional>

#include "cli_common.hpp"
#include "commands.hpp"
#include "long_run.hpp"
#include "tandemtune/core/scenario_yaml.hpp"
#include "tandemtune/core/text.hpp"
#include "tandemtune/engine/acceptance.hpp"
#include "tandemtune/engine/csv_tables.hpp"
#include "tandemtune/fit/exporters.hpp"
#include "tandemtune/fit/model_json.hpp"
#include "tandemtune/fit/ts_fit.hpp"
#include "tandemtune/studies/controller_export.hpp"

namespace tandemtune::cli {

ScheduleSet FitScheduleOrThrow(FitScheduleRequest request) {
  Progress progress;
  request.progress = &progress;
  FitScheduleResult result = FitSchedule(std::move(request));
  if (!result.error.empty()) throw InputError(result.error);  // one line, no warnings before it
  for (const std::string& w : result.warnings) Warn(w);
  return std::move(result.set);
}

ScheduleSet ParseModelSet(const std::string& path, const std::string& text) {
  ScheduleSet set;
  const std::string problem = SetFromJson(text, &set).message();
  if (!problem.empty()) throw InputError(fmt::format("{}: {}", EchoPath(path), problem));
  return set;
}

Action RegisterFitCommand(CLI::App& app) {
  struct Options {
    std::string table, out = "model.json", membership = "partition", loo = "auto", form = "ts";
    std::optional<std::string> scenario;
    std::vector<std::string> sets;
    bool keep_at_bound = false;
    TsFitOptions fit;
  };
  auto o = std::make_shared<Options>();
  CLI::App* cmd =
      app.add_subcommand("fit", "Fit the Takagi-Sugeno gain schedule to an adaptation table");
  cmd->add_option("--table", o->table,
                  "Adaptation table CSV (tandemtune table's, or mass_kg,pz_opt_rpm_per_N)")
      ->required();
  cmd->add_option("--form", o->form,
                  "The schedule's form: ts (the Takagi-Sugeno model), analytic (the "
                  "acceleration-matching law scaled by kappa; needs --scenario), poly:N (degree "
                  "N) or lut:N (N knots)")
      ->capture_default_str();
  cmd->add_option("--rules", o->fit.rules, "Number of rules, 2-12 (2 points per rule at least)")
      ->capture_default_str();
  cmd->add_option("--membership", o->membership,
                  "partition (triangles meet at the centres) or free")
      ->capture_default_str();
  cmd->add_option("--restarts", o->fit.restarts,
                  "Deterministic restarts besides the grid partition")
      ->capture_default_str();
  cmd->add_option("--smoothing", o->fit.smoothing, "Weight of the slope-jump penalty (0 = off)")
      ->capture_default_str();
  cmd->add_option("--loo", o->loo,
                  "Leave-one-out RMSE: refit (each point out, premises refitted), press (closed "
                  "form, premises fixed), auto (refit up to 100 points) or off")
      ->capture_default_str();
  cmd->add_option("--scenario", o->scenario,
                  "The scenario the table was tuned for, recorded in the model's provenance");
  cmd->add_option("--set", o->sets, "Override one parameter of that scenario: key=value");
  cmd->add_flag("--keep-at-bound", o->keep_at_bound,
                "Keep the rows whose optimum is at the end of the gain range (default: left out)");
  cmd->add_option("--out", o->out, "Model file (JSON)")->capture_default_str();
  return [o, cmd]() {
    if (!cmd->parsed()) return -1;
    if (Status p = ParseLooMethod(o->loo, &o->fit.loo); !p.ok()) {
      throw InputError("--loo: " + p.message());
    }
    if (Status p = ParseMembershipMode(o->membership, &o->fit.membership); !p.ok()) {
      throw InputError("--membership: " + p.message());
    }
    if (!(o->fit.smoothing >= 0) || !std::isfinite(o->fit.smoothing)) {
      throw InputError(fmt::format("--smoothing: must be >= 0 (got {})", o->fit.smoothing));
    }
    FitScheduleRequest request;
    if (Status p = ParseFormSpec(o->form, &request.form); !p.ok()) {
      throw InputError("--form: " + p.message());
    }
    request.table_file = o->table;
    request.table_text = ReadInput("--table", o->table, kTableInput);
    std::optional<Scenario> scenario;
    if (o->scenario || !o->sets.empty()) {
      std::vector<Override> overrides;
      for (const std::string& s : o->sets) overrides.push_back(ParseSetOption(s));
      scenario = LoadScenario(o->scenario, overrides);
      request.scenario = &*scenario;
      request.scenario_file = o->scenario.value_or("(the embedded scenario)");
    }
    request.options = o->fit;
    request.keep_at_bound = o->keep_at_bound;
    IoPlan plan;
    plan.AddInput("--table", o->table);
    if (o->scenario) plan.AddInput("--scenario", *o->scenario);
    plan.AddOutput("--out", o->out);
    CheckPlan(plan);
    const ScheduleSet set = FitScheduleOrThrow(std::move(request));
    WriteOutput(o->out, SetToJson(set));
    for (const ScheduleModel& model : set.gains) std::cout << FitReport(model, EchoPath(o->table));
    std::cout << fmt::format("wrote {}\n", EchoPath(o->out));
    return kExitOk;
  };
}

Action RegisterExportCommand(CLI::App& app) {
  struct Options {
    std::string model;
    std::optional<std::string> header, fis, fll, name;
    std::vector<std::string> nan_output;
    std::optional<std::string> acceptance;
    ExportOptions exported;
    std::optional<std::string> controller, scenario;
    std::vector<std::string> sets;
    ControllerExportOptions law;
  };
  auto o = std::make_shared<Options>();
  CLI::App* cmd =
      app.add_subcommand("export", "Write the schedule as a C++ header, a .fis or a .fll file");
  cmd->add_option("--model", o->model, "Model file from tandemtune fit")->required();
  cmd->add_option("--header", o->header, "Self-contained C++11 header with <name>(mass)");
  cmd->add_option("--fis", o->fis, "MATLAB/Octave Sugeno FIS file");
  cmd->add_option("--fll", o->fll, "fuzzylite FLL file");
  cmd->add_option("--name", o->name,
                  "The schedule's name: the C++ function, its namespace and include guard, the "
                  "engine's name (a C identifier; default: the gain's, pz_schedule for P_Z)");
  cmd->add_flag("--float", o->exported.single_precision,
                "The C++ header in single precision (float arithmetic)");
  cmd->add_option("--nan-output", o->nan_output,
                  "What a NaN input returns in the exported files: VALUE (a model of one gain) or "
                  "KEY=VALUE per gain (KEY the gain's scenario key), inside the table's gain range "
                  "(default: the output at the domain's lower end)");
  cmd->add_option("--controller", o->controller,
                  "Self-contained C++11 header with the follower's whole law discretised at "
                  "--rate, its gains scheduled by the model (docs/controller.md)");
  cmd->add_option("--rate", o->law.rate_hz, "The controller's sample rate [Hz]")
      ->capture_default_str();
  cmd->add_option("--scenario", o->scenario,
                  "With --controller: the scenario whose law it is (default: the embedded one)");
  cmd->add_option("--set", o->sets,
                  "With --controller: override one scenario parameter: key=value");
  cmd->add_option("--acceptance", o->acceptance,
                  "The summary of this model's validation (validate.csv.summary.json): the exports "
                  "name its acceptance outcome (default: not validated)");
  return [o, cmd]() {
    if (!cmd->parsed()) return -1;
    if (!o->header && !o->fis && !o->fll && !o->controller) {
      throw InputError("export: give at least one of --header, --fis, --fll, --controller");
    }
    if (!o->controller && (o->scenario || !o->sets.empty())) {
      throw InputError(
          fmt::format("{}: only with --controller", o->scenario ? "--scenario" : "--set"));
    }
    if (o->name) {
      o->exported.name = *o->name;
      if (Status p = o->exported.Validate(); !p.ok()) throw InputError(p.message());
    }
    std::vector<NanOutputArg> nan_outputs;
    for (const std::string& text : o->nan_output) {
      NanOutputArg arg;
      if (Status p = ParseNanOutputText(text, &arg); !p.ok()) {
        throw InputError("--nan-output: " + p.message());
      }
      nan_outputs.push_back(std::move(arg));
    }
    ScheduleSet set = ParseModelSet(o->model, ReadInput("--model", o->model, kModelInput));
    if (o->acceptance) {  // the outcome of this model's validation, checked to be this model's
      AcceptanceSummary verdict;
      const std::string text = ReadInput("--acceptance", *o->acceptance, kSummaryInput);
      if (std::string p = ParseAcceptanceSummary(text, &verdict); !p.empty()) {
        throw InputError(fmt::format("--acceptance: {}: {}", EchoPath(*o->acceptance), p));
      }
      if (verdict.model_hash != ModelHash(set)) {
        throw InputError(fmt::format(
            "--acceptance: {} is the validation of another model (its hash {}, {}'s {})",
            EchoPath(*o->acceptance), Echo(verdict.model_hash), EchoPath(o->model),
            ModelHash(set)));
      }
      // Every gain carries the same provenance (ScheduleSet::Check).
      for (ScheduleModel& g : set.gains) {
        g.provenance.acceptance =
            AcceptanceHeadline(verdict, g.input_key == "payload.mass" ? "masses" : "values");
      }
    }
    if (!o->name) o->exported.name = DefaultScheduleName(set);
    if (Status p = SetNanOutputs(set, nan_outputs, "--nan-output", &o->exported); !p.ok()) {
      throw InputError(p.message());
    }
    if (o->fis) {
      if (Status p = FisUnsupported(set); !p.ok()) throw InputError("--fis: " + p.message());
    }
    std::string controller_text;
    if (o->controller) {
      std::vector<Override> overrides;
      for (const std::string& text : o->sets) overrides.push_back(ParseSetOption(text));
      const Scenario scenario = LoadScenario(o->scenario, overrides);
      o->law.single_precision = o->exported.single_precision;
      if (o->name) o->law.name = *o->name;
      if (const ControllerExportProblem p =
              ExportController(scenario, set, o->law, &controller_text)) {
        // The request's fields as this command spells them.
        const std::string flag = p.field == "rate_hz" ? "--rate: "
                                 : p.field == "name"  ? "--name: "
                                 : p.field == "model" ? "--model: "
                                                      : "--scenario: ";
        throw InputError(flag + p.message);
      }
      if (o->law.rate_hz < RecommendedControllerRate(scenario)) {
        Warn(
            fmt::format("--rate {} Hz leaves the law's fastest filter fewer than two samples per "
                        "time constant; {:.4g} Hz or more keeps its discretisation close to the "
                        "continuous law (docs/controller.md)",
                        o->law.rate_hz, RecommendedControllerRate(scenario)));
      }
    }
    std::vector<std::pair<std::string, std::string>> outputs;  // flag, path
    if (o->controller) outputs.emplace_back("--controller", *o->controller);
    if (o->header) outputs.emplace_back("--header", *o->header);
    if (o->fis) outputs.emplace_back("--fis", *o->fis);
    if (o->fll) outputs.emplace_back("--fll", *o->fll);
    IoPlan plan;
    plan.AddInput("--model", o->model);
    if (o->acceptance) plan.AddInput("--acceptance", *o->acceptance);
    if (o->scenario) plan.AddInput("--scenario", *o->scenario);
    for (const auto& [flag, path] : outputs) plan.AddOutput(flag, path);
    CheckPlan(plan);
    for (const auto& [flag, path] : outputs) {
      const std::string text = flag == "--controller" ? controller_text
                               : flag == "--header"   ? ExportCppHeader(set, o->exported)
                               : flag == "--fis"      ? ExportFis(set, o->exported)
                                                      : ExportFll(set, o->exported);
      WriteOutput(path, text);
      std::cout << fmt::format("wrote {}\n", EchoPath(path));
    }
    return kExitOk;
  };
}

}  // namespace tandemtune::cli
