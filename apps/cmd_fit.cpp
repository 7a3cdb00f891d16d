// `tandemtune fit` and `tandemtune export`: the flags, files and output of the engine's FitSchedule
// (the schedule from an adaptation table) and of the studies library's RunExportJob (its files).
#include <fmt/format.h>

#include <iostream>
#include <memory>
#include <optional>

#include "cli_common.hpp"
#include "tandemtune/core/text.hpp"
#include "tandemtune/engine/fit_schedule.hpp"
#include "tandemtune/fit/model_json.hpp"
#include "tandemtune/studies/export.hpp"

namespace tandemtune::cli {

ScheduleSet ParseModelSet(const std::string& path, const std::string& text) {
  ScheduleSet set;
  if (Status problem = SetFromJson(text, &set); !problem.ok()) {
    throw InputError(fmt::format("{}: {}", EchoPath(path), problem.message()));
  }
  return set;
}

Action RegisterFitCommand(CLI::App& app) {
  struct Options {
    FitScheduleRequest request;  // the flags that are its fields
    std::string out = "model.json", membership = "partition", loo = "auto", form = "ts";
    std::optional<std::string> scenario;
    std::vector<std::string> sets;
  };
  auto o = std::make_shared<Options>();
  FitScheduleRequest& request = o->request;
  CLI::App* cmd =
      app.add_subcommand("fit", "Fit the Takagi-Sugeno gain schedule to an adaptation table");
  cmd->add_option("--table", request.table_file,
                  "Adaptation table CSV (tandemtune table's, or mass_kg,pz_opt_rpm_per_N)")
      ->required();
  cmd->add_option("--form", o->form,
                  "The schedule's form: ts (the Takagi-Sugeno model), analytic (the "
                  "acceleration-matching law scaled by kappa; needs --scenario), poly:N (degree "
                  "N) or lut:N (N knots)")
      ->capture_default_str();
  cmd->add_option("--rules", request.options.rules,
                  "Number of rules, 2-12 (2 points per rule at least)")
      ->capture_default_str();
  cmd->add_option("--membership", o->membership,
                  "partition (triangles meet at the centres) or free")
      ->capture_default_str();
  cmd->add_option("--restarts", request.options.restarts,
                  "Deterministic restarts besides the grid partition")
      ->capture_default_str();
  cmd->add_option("--smoothing", request.options.smoothing,
                  "Weight of the slope-jump penalty (0 = off)")
      ->capture_default_str();
  cmd->add_option("--loo", o->loo,
                  "Leave-one-out RMSE: refit (each point out, premises refitted), press (closed "
                  "form, premises fixed), auto (refit up to 100 points) or off")
      ->capture_default_str();
  cmd->add_option("--scenario", o->scenario,
                  "The scenario the table was tuned for, recorded in the model's provenance");
  cmd->add_option("--set", o->sets, "Override one parameter of that scenario: key=value");
  cmd->add_flag("--keep-at-bound", request.keep_at_bound,
                "Keep the rows whose optimum is at the end of the gain range (default: left out)");
  cmd->add_option("--out", o->out, "Model file (JSON)")->capture_default_str();
  return [o, cmd]() {
    if (!cmd->parsed()) return -1;
    FitScheduleRequest& request = o->request;
    ThrowIfProblem("--loo: ", ParseLooMethod(o->loo, &request.options.loo));
    ThrowIfProblem("--membership: ",
                   ParseMembershipMode(o->membership, &request.options.membership));
    OrThrow(request.Validate());
    ThrowIfProblem("--form: ", ParseFormSpec(o->form, &request.form));
    request.table_text = ReadInput("--table", request.table_file, kTableInput);
    std::optional<Scenario> scenario;
    if (o->scenario || !o->sets.empty()) {
      request.scenario = &scenario.emplace(LoadScenario(o->scenario, o->sets, MonteCarloFlags{}));
      request.scenario_file = o->scenario.value_or("(the embedded scenario)");
    }
    CheckFilePlan({{"--table", request.table_file}, {"--scenario", o->scenario}},
                  {{"--out", o->out}});
    Progress progress;
    request.progress = &progress;
    const FitScheduleResult fitted = FitSchedule(request);
    OrThrow(fitted.status);  // one line, no warnings before it
    for (const std::string& w : fitted.warnings) Warn(w);
    WriteOutput(o->out, SetToJson(fitted.set));
    for (const ScheduleModel& m : fitted.set.gains) {
      std::cout << FitReport(m, EchoPath(request.table_file));
    }
    std::cout << fmt::format("wrote {}\n", EchoPath(o->out));
    return kExitOk;
  };
}

Action RegisterExportCommand(CLI::App& app) {
  struct Options {
    ExportJob job;  // the flags that are its fields
    std::optional<std::string> header, fis, fll, controller, scenario;
    std::vector<std::string> nan_output, sets;
  };
  auto o = std::make_shared<Options>();
  ExportJob& job = o->job;
  CLI::App* cmd =
      app.add_subcommand("export", "Write the schedule as a C++ header, a .fis or a .fll file");
  cmd->add_option("--model", job.model_file, "Model file from tandemtune fit")->required();
  cmd->add_option("--header", o->header, "Self-contained C++11 header with <name>(mass)");
  cmd->add_option("--fis", o->fis, "MATLAB/Octave Sugeno FIS file");
  cmd->add_option("--fll", o->fll, "fuzzylite FLL file");
  cmd->add_option("--name", job.name,
                  "The schedule's name: the C++ function, its namespace and include guard, the "
                  "engine's name (a C identifier; default: the gain's, pz_schedule for P_Z)");
  cmd->add_flag("--float", job.single_precision,
                "The C++ header in single precision (float arithmetic)");
  cmd->add_option("--nan-output", o->nan_output,
                  "What a NaN input returns in the exported files: VALUE (a model of one gain) or "
                  "KEY=VALUE per gain (KEY the gain's scenario key), inside the table's gain range "
                  "(default: the output at the domain's lower end)");
  cmd->add_option("--controller", o->controller,
                  "Self-contained C++11 header with the follower's whole law discretised at "
                  "--rate, its gains scheduled by the model (docs/controller.md)");
  cmd->add_option("--rate", job.rate_hz, "The controller's sample rate [Hz]")
      ->capture_default_str();
  cmd->add_option("--scenario", o->scenario,
                  "With --controller: the scenario whose law it is (default: the embedded one)");
  cmd->add_option("--set", o->sets,
                  "With --controller: override one scenario parameter: key=value");
  cmd->add_option("--acceptance", job.acceptance_file,
                  "The summary of this model's validation (validate.csv.summary.json): the exports "
                  "name its acceptance outcome (default: not validated)");
  return [o, cmd]() {
    if (!cmd->parsed()) return -1;
    ExportJob& job = o->job;
    // The files asked for, (flag, path), in the order the job returns them.
    FlagPaths outputs;
    for (const auto& [flag, path] : FlagPaths{{"--controller", o->controller},
                                              {"--header", o->header},
                                              {"--fis", o->fis},
                                              {"--fll", o->fll}}) {
      if (path) outputs.emplace_back(flag, path);
    }
    job.controller = o->controller.has_value();
    job.header = o->header.has_value();
    job.fis = o->fis.has_value();
    job.fll = o->fll.has_value();
    // Refused before the name is checked and any file is read, once something is to be exported.
    if ((o->header || o->fis || o->fll) && !o->controller && (o->scenario || !o->sets.empty())) {
      throw InputError(
          fmt::format("{}: only with --controller", o->scenario ? "--scenario" : "--set"));
    }
    OrThrow(job.Validate());
    for (const std::string& text : o->nan_output) {
      ThrowIfProblem("--nan-output: ", ParseNanOutputText(text, &job.nan_outputs.emplace_back()));
    }
    job.model = ParseModelSet(job.model_file, ReadInput("--model", job.model_file, kModelInput));
    if (job.acceptance_file) {
      job.acceptance_text = ReadInput("--acceptance", *job.acceptance_file, kSummaryInput);
    }
    if (o->controller) job.scenario = LoadScenario(o->scenario, o->sets, MonteCarloFlags{});
    const ExportJobResult r = RunExportJob(job);
    OrThrow(r.status);
    for (const std::string& w : r.warnings) Warn(w);
    CheckFilePlan({{"--model", job.model_file},
                   {"--acceptance", job.acceptance_file},
                   {"--scenario", o->scenario}},
                  outputs);
    for (std::size_t i = 0; i < outputs.size(); ++i) {
      WriteOutput(*outputs[i].second, r.files[i].second);
      std::cout << fmt::format("wrote {}\n", EchoPath(*outputs[i].second));
    }
    return kExitOk;
  };
}

}  // namespace tandemtune::cli
