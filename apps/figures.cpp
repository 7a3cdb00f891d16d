#include "figures.hpp"

#include <fmt/format.h>
#include <sys/wait.h>
#include <unistd.h>

#include <array>
#include <cerrno>
#include <cmath>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <stdexcept>

#include "article_data.hpp"
#include "cli_common.hpp"
#include "distributed.hpp"
#include "jobs.hpp"
#include "tandemtune/model.hpp"
#include "tandemtune/simulator.hpp"
#include "tandemtune/text.hpp"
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

std::string TimeSeriesName(double mass, const char* kind) {
  return fmt::format("timeseries_{}kg_{}.csv", mass, kind);
}

bool IsArticleScenario(const Scenario& s) {
  return s == Scenario{};
}

}  // namespace

void AddFigureOutputs(IoPlan& plan, const std::string& label, const std::string& dir) {
  std::error_code ec;
  if (!fs::exists(fs::path(dir) / "figures", ec)) return;  // plot.py creates it: nothing to clash
  for (const char* name : kFigureNames) {
    for (const char* ext : {".png", ".svg"}) {
      plan.AddOutput(label, (fs::path(dir) / "figures" / (std::string(name) + ext)).string());
    }
  }
}

std::vector<double> WaveformMasses(const TsModel& model) {
  const double lo = model.domain_min, hi = model.domain_max;
  std::vector<double> masses;
  if (std::abs(hi - 5.0) < 1e-9) {
    for (double m : {4.0, 4.5, 5.0}) {  // the article's Figs. 16 and 17
      if (m >= lo) masses.push_back(m);
    }
  } else {
    // Half, three quarters and all of the heaviest payload, to two decimals.
    for (double share : {0.5, 0.75, 1.0}) {
      const double m = share == 1.0 ? hi : std::round(100.0 * share * hi) / 100.0;
      if (m >= lo && (masses.empty() || m > masses.back())) masses.push_back(m);
    }
  }
  if (masses.empty()) masses.push_back(hi);
  return masses;
}

std::vector<std::string> FigureDataFiles(const FigureData& data) {
  std::vector<std::string> files = {"schedule_curve.csv", "membership.csv", "plot.json"};
  for (double m : WaveformMasses(*data.model)) {
    for (const char* kind : {"fixed", "schedule"}) files.push_back(TimeSeriesName(m, kind));
  }
  if (IsArticleScenario(*data.scenario)) {
    for (const char* name : {"article_table1.csv", "article_table2.csv", "article_table3.csv"}) {
      files.emplace_back(name);
    }
  }
  return files;
}

bool WriteFigureData(const FigureData& data, const std::string& dir, StopToken stop) {
  const TsModel& model = *data.model;
  const Scenario& base = *data.scenario;
  const auto at = [&](const std::string& name) { return (fs::path(dir) / name).string(); };
  // The schedule and P* = 1/(4 √(kF g m)) (docs/model.md §5) on 501 masses across its domain.
  std::string curve = "mass_kg,pz_schedule_rpm_per_N,pz_star_rpm_per_N\n";
  std::string membership = "mass_kg";
  for (const TsRule& r : model.rules) membership += "," + r.label;
  membership += '\n';
  for (int i = 0; i <= 500; ++i) {
    const double m = model.domain_min + (model.domain_max - model.domain_min) * i / 500.0;
    Scenario s = base;
    s.payload.mass = m;
    curve += fmt::format("{},{},{}\n", m, model.Evaluate(m), AccelerationMatchingGain(s));
    membership += fmt::format("{}", m);
    for (const TsRule& r : model.rules) membership += fmt::format(",{}", r.premise.Degree(m));
    membership += '\n';
  }
  WriteOutput(at("schedule_curve.csv"), curve);
  WriteOutput(at("membership.csv"), membership);
  const MetricKind metric = base.tuning.metric;
  const nlohmann::json labels = {{"metric", ToString(metric)},
                                 {"metric_label", MetricLabel(metric)},
                                 {"metric_unit", MetricUnit(metric)},
                                 {"article_scenario", IsArticleScenario(base)},
                                 {"fixed_pz_rpm_per_N", data.fixed_pz}};
  WriteOutput(at("plot.json"), labels.dump(2) + "\n");
  if (IsArticleScenario(base)) {
    std::string a1 = "pz_rpm_per_N,err_cm\n", a2 = "mass_kg,pz_opt_rpm_per_N\n",
                a3 = "mass_kg,pz_fixed_rpm_per_N,err_fixed_cm,pz_opt_rpm_per_N,err_min_cm\n";
    for (const auto& r : article::kTable1) a1 += fmt::format("{},{}\n", r.pz_rpm_per_N, r.err_cm);
    for (const auto& r : article::kTable2) {
      a2 += fmt::format("{},{}\n", r.mass_kg, r.pz_opt_rpm_per_N);
    }
    for (const auto& r : article::kTable3) {
      a3 += fmt::format("{},{},{},{},{}\n", r.mass_kg, r.pz_fixed_rpm_per_N, r.err_fixed_cm,
                        r.pz_opt_rpm_per_N, r.err_min_cm);
    }
    WriteOutput(at("article_table1.csv"), a1);
    WriteOutput(at("article_table2.csv"), a2);
    WriteOutput(at("article_table3.csv"), a3);
  }
  for (double m : WaveformMasses(model)) {
    for (const char* kind : {"fixed", "schedule"}) {
      Scenario s = base;
      s.payload.mass = m;
      s.follower.p_z =
          std::string(kind) == "fixed" ? data.fixed_pz : ScheduledGain(model, "the model", m);
      if (SimulateToCsv(s, at(TimeSeriesName(m, kind)), stop).status == RunStatus::kStopped) {
        return false;
      }
    }
  }
  return true;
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

}  // namespace tandemtune::cli
