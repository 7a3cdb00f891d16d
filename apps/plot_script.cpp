#include "plot_script.hpp"

#include "cli_common.hpp"

namespace tandemtune::cli {
namespace {

DrawnFigures Run(const char* script, const std::vector<std::string>& args) {
  if (!World().root()) return {};  // under MPI, rank 0 draws
  FigureScriptResult r = RunFigureScript(script, args);
  OrThrow(r.status);
  return std::move(r.figures);
}

}  // namespace

DrawnFigures RunFolderScript(const char* script, const std::string& dir) {
  return Run(script, {dir});
}

DrawnFigures RunPlotScript(const std::string& dir) {
  return Run("plot.py", {dir});
}

DrawnFigures RunStudyPlotScript(const std::string& dir) {
  return Run("study_plot.py", {dir});
}

DrawnFigures RunCalibrationPlotScript(const std::string& dir) {
  return Run("calibration_plot.py", {dir});
}

DrawnFigures DrawOrSay(const std::function<DrawnFigures(const std::string&)>& draw,
                       const std::string& dir) {
  try {
    return draw(dir);
  } catch (const InputError&) {
    throw;
  } catch (const std::runtime_error& e) {
    DrawnFigures none;
    none.problem = OneLine(e.what(), 300);
    Warn("no figures drawn: " + none.problem);
    return none;
  }
}

void DrawStabilityMap(const std::vector<std::string>& csvs, const std::string& png) {
  std::vector<std::string> args = {png};
  args.insert(args.end(), csvs.begin(), csvs.end());
  Run("stability_map.py", args);
}

}  // namespace tandemtune::cli
