// Uses the installed libraries: one closed-loop run, a refinement and a fit.
#include <cstdio>

#include "tandemtune/core/simulator.hpp"
#include "tandemtune/fit/ts_fit.hpp"
#include "tandemtune/optimize/refine.hpp"

int main() {
  using namespace tandemtune;
  const Scenario scenario;  // the article's run: 5 kg at P_Z = 200
  Workspace workspace;
  const RunResult run = Simulate(BuildModel(scenario), scenario.simulation, workspace);
  const RefineBound bound{FindParameter("follower.p_z"), 110.0, 120.0, 115.0, 2.5};
  const RefineResult best = Minimize(scenario, std::span(&bound, 1), RefineOptions{}, workspace);
  // A misspelt key or inverted bounds are an error, never a crash.
  const RefineBound misspelt{FindParameter("follower.pz"), 110.0, 120.0, 115.0, 2.5};
  const RefineBound inverted{FindParameter("follower.p_z"), 120.0, 110.0, 115.0, 2.5};
  const std::string refused =
      Minimize(scenario, std::span(&misspelt, 1), RefineOptions{}, workspace).status.message() +
      "; " +
      Minimize(scenario, std::span(&inverted, 1), RefineOptions{}, workspace).status.message();
  std::printf("refused: %s\n", refused.c_str());
  const double masses[] = {0, 1, 2, 3, 4, 5}, gains[] = {210, 174, 151, 135, 123, 114};
  TsFitOptions options;
  options.rules = 2;
  ScheduleModel model;
  const std::string error = FitTsModel(masses, gains, options, &model).message();
  std::printf("status %s peak %.6f best %.3f fit '%s' %.3f\n", ToString(run.status),
              run.metrics.peak_abs, best.x[0], error.c_str(), model.Evaluate(2.5));
  return run.status == RunStatus::kOk && error.empty() && best.value < run.metrics.peak_abs &&
                 refused ==
                     "bounds[0]: no parameter (a misspelt key?); bounds[0]: lower 120 is above "
                     "upper 110"
             ? 0
             : 1;
}
