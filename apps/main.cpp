// tandemtune: the one command-line tool. It owns flags, files, threads and progress; the libraries
// own the numbers. Exit codes: docs/cli.md.
#include <fmt/format.h>

#include <CLI/CLI.hpp>
#include <iostream>

#include "cli_common.hpp"
#include "tandemtune/core/text.hpp"
#include "tandemtune/core/version.hpp"
#include "tandemtune/fit/ts_fit.hpp"
#ifdef TANDEMTUNE_HAVE_MPI
#include "tandemtune/mpi/mpi_distributor.hpp"
#endif

int main(int argc, char** argv) {
  using namespace tandemtune::cli;
#ifdef TANDEMTUNE_HAVE_MPI
  tandemtune::MpiDistributor mpi(&argc, &argv);  // MPI only when an MPI launcher started us
  SetWorld(&mpi);
  struct Unset {
    ~Unset() { SetWorld(nullptr); }
  } unset;
#endif
  tandemtune::SilenceSolverLogging();  // Ceres reports through its summaries, not on stderr
  // Under MPI, rank 0 speaks for all: the others compute in silence.
  if (!World().root()) std::cout.setstate(std::ios::failbit);
  const bool speak = World().root();
  CLI::App app{"tandemtune: gain scheduling for two quadrotors carrying one beam", "tandemtune"};
  app.set_version_flag("--version", std::string(tandemtune::kVersion));
  app.require_subcommand(1);
  std::vector<Action> actions = {
      RegisterScenarioCommand(app),  RegisterSimulateCommand(app), RegisterSweepCommand(app),
      RegisterTableCommand(app),     RegisterFitCommand(app),      RegisterExportCommand(app),
      RegisterValidateCommand(app),  RegisterRunCommand(app),      RegisterPlotCommand(app),
      RegisterBenchCommand(app),     RegisterAnalyzeCommand(app),  RegisterTuneScheduleCommand(app),
      RegisterCalibrateCommand(app), RegisterSilCommand(app)};
  try {
    app.parse(argc, argv);
  } catch (const CLI::Success& e) {  // --help, --help-all, --version
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    if (speak)
      std::cerr << fmt::format("tandemtune: error: {} (see tandemtune --help)\n",
                               tandemtune::OneLine(tandemtune::Echo(e.what(), 1024)));
    return kExitUsage;
  }
  try {
    for (const Action& action : actions) {
      const int code = action();
      if (code >= 0) return code;
    }
  } catch (const InputError& e) {
    if (speak) {
      std::cerr << fmt::format("tandemtune: error: {}\n", tandemtune::OneLine(Spelled(e.what())));
    }
    return kExitUsage;
  } catch (const std::exception& e) {
    std::cerr << fmt::format("tandemtune: internal error{}: {}\n",
                             World().size() > 1 ? fmt::format(" on rank {}", World().rank()) : "",
                             tandemtune::OneLine(Spelled(e.what())));
    return kExitInternal;
  }
  return kExitInternal;
}
