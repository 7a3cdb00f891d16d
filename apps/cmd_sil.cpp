// `tandemtune sil`: the generated follower controller compiled by the system's compiler and flown
// by the simulator in place of the continuous law (docs/controller.md, "Software in the loop"); or,
// with --rates, what the sample rate costs.
#include <fmt/format.h>
#include <stdlib.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <iostream>
#include <memory>
#include <optional>

#include "cli_common.hpp"
#include "commands.hpp"
#include "long_run.hpp"
#include "plot_script.hpp"
#include "tandemtune/core/composition.hpp"
#include "tandemtune/core/scenario_yaml.hpp"
#include "tandemtune/core/text.hpp"
#include "tandemtune/core/uncertainty.hpp"
#include "tandemtune/engine/csv_tables.hpp"
#include "tandemtune/engine/file_io.hpp"
#include "tandemtune/studies/controller_export.hpp"
#include "tandemtune/studies/sil.hpp"

namespace tandemtune::cli {
namespace {

namespace fs = std::filesystem;

inline constexpr const char* kSilFigureNames[] = {"sil", "rate_cost"};

// A private folder for the compiler's files, removed with the object.
class BuildFolder {
 public:
  BuildFolder() {
    const char* tmp = std::getenv("TMPDIR");
    std::string pattern =
        std::string(tmp != nullptr && *tmp != '\0' ? tmp : "/tmp") + "/tandemtune-sil-XXXXXX";
    if (mkdtemp(pattern.data()) == nullptr) {
      throw std::runtime_error("cannot create a folder for the compiler: " + pattern);
    }
    path_ = pattern;
  }
  ~BuildFolder() {
    std::error_code ec;
    fs::remove_all(path_, ec);
  }
  const std::string& path() const { return path_; }

 private:
  std::string path_;
};

std::unique_ptr<CompiledController> CompileOrThrow(const std::string& flag,
                                                   const std::string& header,
                                                   const std::string& compiler,
                                                   const std::string& dir) {
  std::unique_ptr<CompiledController> c;
  if (std::string p = CompiledController::Compile(header, compiler, dir, &c); !p.empty()) {
    throw InputError(fmt::format("{}: {}: {}", flag, EchoPath(header), OneLine(p, 400)));
  }
  return c;
}

}  // namespace

Action RegisterSilCommand(CLI::App& app) {
  struct Options {
    std::optional<std::string> controller, model, scenario, threads, rates, compiler;
    std::vector<std::string> sets;
    std::string masses = "0.25,1,2.5,5", out = "out/sil";
    double max_step = 1e-3;
    bool no_figures = false;
    MonteCarloFlags monte_carlo;
  };
  auto o = std::make_shared<Options>();
  CLI::App* cmd = app.add_subcommand(
      "sil", "Fly the exported controller's code in the simulator against the continuous law");
  cmd->add_option("--controller", o->controller,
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
  cmd->add_option("--compiler", o->compiler,
                  "The C++ compiler that builds the header (default: $CXX, else c++)");
  cmd->add_option("--max-step", o->max_step, "The plant's longest RK4 step between two samples [s]")
      ->capture_default_str();
  cmd->add_option("--threads", o->threads, "OpenMP threads (default: all cores)");
  cmd->add_flag("--no-figures", o->no_figures, "Write no figures (no matplotlib needed)");
  cmd->add_option("--out", o->out, "Output folder (created if missing)")->capture_default_str();
  return [o, cmd]() {
    if (!cmd->parsed()) return -1;
    if (o->controller.has_value() == o->rates.has_value()) {
      throw InputError("sil: give one of --controller FILE or --rates LIST");
    }
    if (o->rates && !o->model) throw InputError("--rates: needs --model (the schedule to export)");
    if (!(o->max_step > 0.0) || !std::isfinite(o->max_step) || o->max_step > 0.1) {
      throw InputError(fmt::format("--max-step: must be in (0, 0.1] s (got {})", o->max_step));
    }
    const Scenario scenario = LoadScenario(o->scenario, o->sets, o->monte_carlo);
    const int threads = ParseThreads(o->threads);
    const std::vector<double> masses = ParseAxisFlag("--masses", "payload.mass", o->masses);
    std::vector<double> rates;
    if (o->rates) {
      for (const std::string_view item : CsvCells(*o->rates)) {
        double r = 0.0;
        if (!CsvNumber(item, &r).ok() || !(r > 0.0)) {
          throw InputError(fmt::format(
              "--rates: expected rates in Hz separated by commas (got '{}')", Echo(item)));
        }
        rates.push_back(r);
      }
    }
    std::optional<ScheduleSet> set;
    if (o->model) set = ParseModelSet(*o->model, ReadInput("--model", *o->model, kModelInput));
    std::string compiler = o->compiler.value_or("");
    if (compiler.empty()) {
      const char* cxx = std::getenv("CXX");
      compiler = cxx != nullptr && *cxx != '\0' ? cxx : "c++";
    }
    IoPlan plan;
    if (o->scenario) plan.AddInput("--scenario", *o->scenario);
    if (o->model) plan.AddInput("--model", *o->model);
    if (o->controller) plan.AddInput("--controller", *o->controller);
    const fs::path dir =
        CheckOutputFolder(o->out, {"sil.csv", "sil_series.csv", "rates.csv", "report.md"}, plan);
    std::error_code ec;
    if (!o->no_figures && fs::is_directory(dir, ec)) {
      AddFigureOutputs(plan, "--out", dir.string(), kSilFigureNames);
    }
    CheckPlan(plan);

    BuildFolder build;
    Interruption interruption;
    SilRequest request;
    request.scenario = scenario;
    request.set = set ? &*set : nullptr;
    request.masses = masses;
    request.max_step = o->max_step;
    request.threads = threads;
    request.stop = interruption.token();
    SilReportInfo info;
    info.scenario_hash = ScenarioHash(scenario);
    info.law = std::string(FollowerLawNames()[static_cast<std::size_t>(scenario.follower.law)]);
    info.max_step = o->max_step;
    std::optional<SilResult> sil;
    std::optional<std::vector<RateCostRow>> rate_rows;
    if (o->controller) {
      const auto controller =
          CompileOrThrow("--controller", *o->controller, compiler, build.path());
      request.controller = controller.get();
      info.header = *o->controller;
      info.command = controller->command();
      info.rate_hz = controller->rate_hz();
      info.single_precision = controller->single_precision();
      const std::string text = ReadInput("--controller", *o->controller, kModelInput);
      info.provenance = OneLine(text.substr(0, text.find('\n')), 300);
      SilResult result;
      if (std::string p = RunSil(request, &result); !p.empty()) {
        throw InputError(p);
      }
      if (result.stopped) {
        std::cerr << "tandemtune: sil interrupted; nothing written\n";
        return interruption.exit_code();
      }
      sil = std::move(result);
    } else {
      std::vector<RateCostRow> rows;
      request.series = false;
      for (double rate : rates) {
        for (bool single : {false, true}) {
          ControllerExportOptions exported;
          exported.rate_hz = rate;
          exported.single_precision = single;
          std::string text;
          if (const ControllerExportProblem p = ExportController(scenario, *set, exported, &text)) {
            throw InputError((p.field == "rate_hz" ? "--rates: " : "--model: ") + p.message);
          }
          const std::string header = fmt::format("{}/controller_{}_{}.hpp", build.path(), rate,
                                                 single ? "float" : "double");
          if (Status p = WriteFileAtomic(header, text); !p.ok()) {
            throw std::runtime_error(header + ": " + p.message());
          }
          const auto controller = CompileOrThrow("--rates", header, compiler, build.path());
          if (info.command.empty()) info.command = controller->command();
          request.controller = controller.get();
          SilResult result;
          if (std::string p = RunSil(request, &result); !p.empty()) throw InputError(p);
          if (result.stopped) {
            std::cerr << "tandemtune: sil interrupted; nothing written\n";
            return interruption.exit_code();
          }
          for (SilRow& r : result.rows) rows.push_back({rate, single, std::move(r)});
          std::cerr << fmt::format("sil: {} Hz {} done\n", rate, single ? "float" : "double");
        }
      }
      rate_rows = std::move(rows);
    }
    OutputFolder folder(o->out);
    folder.Keep();
    if (sil) {
      WriteOutput((dir / "sil.csv").string(), SilCsv(*sil));
      WriteOutput((dir / "sil_series.csv").string(), SilSeriesCsv(*sil));
    }
    if (rate_rows) WriteOutput((dir / "rates.csv").string(), RateCostCsv(*rate_rows));
    if (!o->no_figures) {
      const DrawnFigures figures = DrawOrSay(
          [](const std::string& d) { return RunFolderScript("sil_plot.py", d); }, dir.string());
      info.figures = figures.figures;
      info.figures_problem = figures.problem;
    }
    WriteOutput((dir / "report.md").string(),
                SilReport(info, sil ? &*sil : nullptr, rate_rows ? &*rate_rows : nullptr));
    const auto mm = [](double v) {
      return std::isfinite(v) ? fmt::format("{:.3f}", 1e3 * v) : "-";
    };
    if (sil) {
      std::cout << fmt::format("{:>9}  {:>14}  {:>14}  {:>10}\n", "mass [kg]", "continuous [mm]",
                               "code [mm]", "diff [mm]");
      for (const SilRow& r : sil->rows) {
        std::cout << fmt::format("{:>9}  {:>14}  {:>14}  {:>10}\n", r.mass, mm(r.err_continuous),
                                 mm(r.err_sil), mm(r.err_sil - r.err_continuous));
      }
    }
    std::cout << fmt::format("wrote {}/report.md\n", EchoPath(o->out));
    bool ok = true;
    if (sil) {
      for (const SilRow& r : sil->rows) ok = ok && r.sil_status == RunStatus::kOk;
    }
    return ok ? kExitOk : kExitRunFailed;
  };
}

}  // namespace tandemtune::cli
