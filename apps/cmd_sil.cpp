// `tandemtune sil`: the flags, files and output of the studies library's RunSilJob: the generated
// follower controller compiled and flown in place of the continuous law, or with --rates what the
// sample rate costs (docs/controller.md, "Software in the loop").
#include <fmt/format.h>

#include <iostream>
#include <memory>
#include <optional>

#include "cli_common.hpp"
#include "tandemtune/core/text.hpp"
#include "tandemtune/studies/sil.hpp"

namespace tandemtune::cli {

Action RegisterSilCommand(CLI::App& app) {
  struct Options {
    SilJob job;  // the flags that are its fields
    std::optional<std::string> model, scenario, threads, rates;
    std::vector<std::string> sets;
    std::string masses = "0.25,1,2.5,5", out = "out/sil";
    bool no_figures = false;
    MonteCarloFlags monte_carlo;
  };
  auto o = std::make_shared<Options>();
  CLI::App* cmd = app.add_subcommand(
      "sil", "Fly the exported controller's code in the simulator against the continuous law");
  cmd->add_option("--controller", o->job.controller,
                  "The header from export --controller, compiled and flown");
  cmd->add_option("--rates", o->rates,
                  "Instead of --controller: export the model's law at each of these rates [Hz], "
                  "in double and float, and fly each (what the rate costs)");
  cmd->add_option("--model", o->model,
                  "The schedule the continuous law flies (needed with --rates; default: the "
                  "scenario's gains)");
  cmd->add_option("--scenario", o->scenario, "Scenario YAML file (default: the embedded one)");
  cmd->add_option("--set", o->sets, "Override one scenario parameter: key=value (repeatable)");
  o->monte_carlo.Register(cmd);
  cmd->add_option("--masses", o->masses, "Payload masses [kg]: a list or LO:STEP:HI")
      ->capture_default_str();
  cmd->add_option("--compiler", o->job.compiler,
                  "The C++ compiler that builds the header (default: $CXX, else c++)");
  cmd->add_option("--max-step", o->job.max_step,
                  "The plant's longest RK4 step between two samples [s]")
      ->capture_default_str();
  cmd->add_option("--threads", o->threads, "OpenMP threads (default: all cores)");
  cmd->add_flag("--no-figures", o->no_figures, "Write no figures (no matplotlib needed)");
  cmd->add_option("--out", o->out, "Output folder (created if missing)")->capture_default_str();
  return [o, cmd]() {
    if (!cmd->parsed()) return -1;
    SilJob& job = o->job;
    job.scenario = LoadScenario(o->scenario, o->sets, o->monte_carlo);
    const int threads = ParseThreads(o->threads);
    job.masses = ParseAxisFlag("--masses", "payload.mass", o->masses);
    if (o->rates) OrThrow(ParseRateList(*o->rates, &job.rates));
    if (o->model) {
      job.model = ParseModelSet(*o->model, ReadInput("--model", *o->model, kModelInput));
    }
    OrThrow(job.Validate());
    const std::string dir = CheckFolderPlan(
        {{"--scenario", o->scenario}, {"--model", o->model}, {"--controller", job.controller}},
        o->out, {"sil.csv", "sil_series.csv", "rates.csv", "report.md"}, o->no_figures,
        kSilFigureNames);
    JobRunner runner;
    job.context = runner.Context(threads);
    job.on_progress = [](const std::string& line) { std::cerr << "sil: " << line << "\n"; };
    const SilJobResult r = RunSilJob(job);
    if (int code = StoppedExit(r.status, "sil", runner.interruption); code >= 0) return code;
    OutputFolder folder(o->out);
    folder.Keep();
    WriteFiles(dir, r.files);
    WriteFiles(dir, {{"report.md", r.Report(DrawOrSay("sil_plot.py", dir, o->no_figures))}});
    for (const std::string& line : r.console) std::cout << line << "\n";
    std::cout << fmt::format("wrote {}/report.md\n", EchoPath(o->out));
    return r.code_ok ? kExitOk : kExitRunFailed;
  };
}

}  // namespace tandemtune::cli
