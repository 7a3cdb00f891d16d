#include "tandemtune/studies/study.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <map>
#include <nlohmann/json.hpp>
#include <stdexcept>

#include "tandemtune/core/model.hpp"
#include "tandemtune/core/text.hpp"
#include "tandemtune/engine/analyze.hpp"
#include "tandemtune/engine/csv_tables.hpp"
#include "tandemtune/engine/file_io.hpp"
#include "tandemtune/engine/timeseries.hpp"

namespace tandemtune {
namespace {

namespace fs = std::filesystem;

void Write(const fs::path& path, const std::string& text) {
  if (Status p = WriteFileAtomic(path.string(), text); !p.ok()) {
    throw std::runtime_error(p.message());
  }
}

std::string Mm(double metres) {
  return std::isfinite(metres) ? fmt::format("{:.2f}", 1e3 * metres) : "–";
}

// A case's line of the study table: its verdict, how many grid runs end ok, stable or not over the
// grid, the optimum at the report masses, its acceptance.
std::string CaseRow(const StudyCase& c, bool physical) {
  std::string row = fmt::format(
      "| {} | {} | {} | {} of {}{} | {} of {}{} ({:.3g} 1/s) |", ToString(c.law),
      physical ? ToString(c.grip) : "paper coupling", CaseVerdict(c), c.ok_runs, c.grid_runs,
      c.endings.empty() || c.ok_runs == 0 ? "" : fmt::format(" ({})", c.endings), c.stable_points,
      c.grid_runs, c.untrusted_points > 0 ? fmt::format(", {} untrusted", c.untrusted_points) : "",
      c.worst_real);
  for (const TableRow& t : c.optimum) {
    if (HasOptimum(t.status)) {
      row += fmt::format(" {:.1f}{} / {} |", t.gain_opt, t.status == RowStatus::kAtBound ? "†" : "",
                         Mm(t.err_opt));
    } else {
      row += fmt::format(" {} |", ToString(t.status));
    }
  }
  row += fmt::format(" {} |\n",
                     c.run.status.ok()
                         ? "acceptance " + AcceptanceHeadline(c.run.validation.acceptance, "masses")
                         : Echo(c.run.status.message(), 80));
  return row;
}

}  // namespace

std::string CaseVerdict(const StudyCase& c) {
  if (c.ok_runs == 0) return fmt::format("no run ends ok ({})", c.endings);
  if (c.law == FollowerLawKind::kPosition) {
    return "a benchmark: P_Z does not act on it, no schedule to judge";
  }
  if (!c.run.status.ok()) return "no schedule (see its row)";
  const AcceptanceSummary& a = c.run.validation.acceptance;
  if (a.passed) return "carries the beam";
  if (a.judged == 0) return "not judged";
  // The first failure's first reason, shortened: what a reader needs to see first.
  const std::string& why = a.failures.front().reasons;
  return fmt::format("fails acceptance at {} of {} masses ({})", a.judged - a.passed_values,
                     a.judged, Echo(why.substr(0, why.find(';')), 60));
}

std::vector<double> StudyReportMasses(const StudyOptions& o) {
  if (!o.report_masses.empty() || o.run.masses.empty()) return o.report_masses;
  const double heaviest = *std::max_element(o.run.masses.begin(), o.run.masses.end());
  std::vector<double> out;
  for (double share : {0.2, 0.5, 1.0}) {
    const auto nearest =
        std::min_element(o.run.masses.begin(), o.run.masses.end(), [&](double a, double b) {
          return std::abs(a - share * heaviest) < std::abs(b - share * heaviest);
        });
    if (std::find(out.begin(), out.end(), *nearest) == out.end()) out.push_back(*nearest);
  }
  std::sort(out.begin(), out.end());
  return out;
}

Status ValidateStudy(const StudyOptions& o) {
  if (o.laws.empty())
    return Status::InvalidField("laws", "give at least one of force, far_end, position");
  if (o.grips.empty()) return Status::InvalidField("grips", "give at least one of pin, rigid");
  if (o.run.masses.empty()) return Status::InvalidField("masses", "give at least one mass");
  for (double m : StudyReportMasses(o)) {
    if (std::find(o.run.masses.begin(), o.run.masses.end(), m) == o.run.masses.end()) {
      return Status::InvalidField(
          "masses",
          fmt::format("the study reports the optimum at {} kg, which is not on the grid", m));
    }
  }
  Scenario physical = o.run.scenario;
  physical.simulation.coupling = Coupling::kPhysical;
  RunFolderOptions run = o.run;
  run.scenario = physical;
  return run.Validate();
}

std::vector<std::string> StudyFiles() {
  return {"study.md", "study.json", "plot.json"};
}

StudySummary RunStudy(const StudyOptions& o, const std::string& dir, const JobContext& context,
                      const RunFolderHooks& hooks,
                      const std::function<DrawnFigures(const std::string& dir)>& draw_study) {
  StudySummary summary;
  const std::vector<double> report_masses = StudyReportMasses(o);
  Distributor& world = context.distributor != nullptr ? *context.distributor : OneProcess();
  // The cases: the article's law on the paper coupling first, for reference, then every (law,
  // grip) of the physical one.
  struct Plan {
    std::string name;
    Coupling coupling;
    FollowerLawKind law;
    GripKind grip;
  };
  std::vector<Plan> plans = {
      {"paper_force", Coupling::kPaper, FollowerLawKind::kForce, GripKind::kPin}};
  for (FollowerLawKind law : o.laws) {
    for (GripKind grip : o.grips) {
      plans.push_back(
          {fmt::format("{}_{}", ToString(law), ToString(grip)), Coupling::kPhysical, law, grip});
    }
  }
  const auto say = [&](const std::string& line) {
    if (hooks.on_stage) hooks.on_stage(line);
  };
  SweepGrid grid;
  if (Status p = MakeTableGrid(o.run.masses, o.run.gains, &grid); !p.ok()) {
    summary.status = Status::Invalid(p.message());
    return summary;
  }
  for (std::size_t k = 0; k < plans.size(); ++k) {
    const Plan& plan = plans[k];
    const fs::path sub = fs::path(dir) / plan.name;
    if (world.root()) fs::create_directories(sub);
    StudyCase c;
    c.name = plan.name;
    c.law = plan.law;
    c.grip = plan.grip;
    RunFolderOptions run = o.run;
    run.scenario.simulation.coupling = plan.coupling;
    run.scenario.follower.law = plan.law;
    run.scenario.grip.kind = plan.grip;
    say(fmt::format("== case {} of {}: {} ({})", k + 1, plans.size(), plan.name, sub.string()));

    // Its spectrum at hover over the grid: which modes, which sign.
    const std::vector<ModeSummary> modes =
        AnalyzeGrid(run.scenario, grid, o.tolerance, context.threads);
    c.grid_runs = grid.size();
    const GridStability stability = Summarize(modes);
    c.stable_points = stability.stable;
    c.untrusted_points = stability.untrusted;
    c.worst_real = stability.worst_real;
    if (world.root()) Write(sub / "analyze.csv", AnalyzeCsv(grid, modes));

    c.run = RunFolder(run, sub.string(), context, hooks);
    if (c.run.status.code() == Status::Code::kInterrupted) {
      summary.status = c.run.status;
      summary.cases.push_back(std::move(c));
      return summary;
    }
    std::map<std::string, std::size_t> endings;
    for (const PointResult& p : c.run.table.points) {
      c.ok_runs += p.status == RunStatus::kOk;
      if (p.status != RunStatus::kOk) ++endings[ToString(p.status)];
    }
    for (const auto& [status, count] : endings) {
      c.endings += fmt::format("{}{} {}", c.endings.empty() ? "" : ", ", count, status);
    }
    for (double m : report_masses) {
      TableRow row;
      for (const TableRow& t : c.run.table.rows) {
        if (t.by == m) row = t;
      }
      c.optimum.push_back(row);
    }
    // The waveform at the middle report mass, at its optimum (else at the fixed gain): Err_z and,
    // in the physical coupling, the beam's tilt.
    const double mass = report_masses[report_masses.size() / 2];
    const TableRow& at = c.optimum[report_masses.size() / 2];
    Scenario s = run.scenario;
    s.payload.mass = mass;
    s.follower.p_z = HasOptimum(at.status) ? at.gain_opt : run.fixed;
    if (world.root()) {
      Status error;
      SimulateToCsv(s, (sub / "waveform.csv").string(), context.stop, &error);
      if (!error.ok()) throw std::runtime_error(error.message());
    }
    summary.cases.push_back(std::move(c));
  }

  // The study's own report and figures.
  std::string md =
      "# The physical coupling: which follower law carries the beam\n\n"
      "One row per follower law and grip, each a whole `tandemtune run` in its subfolder; the "
      "first "
      "row is the article's law on the paper coupling, for reference. *Runs ok*: sweep points that "
      "neither diverged nor failed. *Stable at hover*: grid points whose closed loop, linearised "
      "at "
      "hover (`analyze.csv`), has no growing mode, and the right-most real part over the grid. "
      "The optimum columns: the refined P_Z [rpm/N] and its peak |Err_z| [mm] (†: at the end of "
      "the gain range, a bound). *Verdict*: the law carries the beam when its fitted schedule "
      "passes the acceptance (`acceptance.*`, docs/model.md §12) at every validation mass inside "
      "its domain: its error within acceptance.max_error, every run ending ok (the beam within "
      "acceptance.max_tilt, the leader climbing), no growing envelope, stable at hover where the "
      "linearisation can be judged.\n\n";
  md += "| law | grip | verdict | runs ok | stable at hover (right-most Re λ) |";
  for (double m : report_masses) md += fmt::format(" optimum at {} kg |", m);
  md += " schedule |\n|---|---|---|---|---|";
  for (std::size_t i = 0; i < report_masses.size(); ++i) md += "---|";
  md += "---|\n";
  for (std::size_t k = 0; k < summary.cases.size(); ++k) {
    md += CaseRow(summary.cases[k], k > 0);
  }
  md += fmt::format(
      "\nGrid: {} masses × {} gains; waveforms at {} kg. docs/physical.md explains the model, the "
      "laws and what these numbers mean.\n",
      o.run.masses.size(), o.run.gains.size(), report_masses[report_masses.size() / 2]);
  nlohmann::json plot = {{"report_mass", report_masses[report_masses.size() / 2]}};
  nlohmann::json cases = nlohmann::json::array();
  for (const StudyCase& c : summary.cases) {
    cases.push_back({{"name", c.name},
                     {"law", ToString(c.law)},
                     {"grip", c.name == "paper_force" ? "paper" : ToString(c.grip)}});
  }
  plot["cases"] = cases;
  nlohmann::json pstar = nlohmann::json::array();
  for (double m : o.run.masses) {
    Scenario s = o.run.scenario;
    s.payload.mass = m;
    pstar.push_back({m, AccelerationMatchingGain(s)});
  }
  plot["pstar"] = pstar;
  nlohmann::json study = nlohmann::json::array();
  for (const StudyCase& c : summary.cases) {
    nlohmann::json optimum = nlohmann::json::array();
    for (std::size_t i = 0; i < c.optimum.size(); ++i) {
      optimum.push_back({{"mass_kg", report_masses[i]},
                         {"status", ToString(c.optimum[i].status)},
                         {"pz_opt", c.optimum[i].gain_opt},
                         {"err_opt_m", c.optimum[i].err_opt}});
    }
    study.push_back({{"case", c.name},
                     {"verdict", CaseVerdict(c)},
                     {"acceptance", c.run.status.ok() ? nlohmann::json::parse(AcceptanceJson(
                                                            c.run.validation.acceptance))
                                                      : nlohmann::json(nullptr)},
                     {"runs_ok", c.ok_runs},
                     {"other_endings", c.endings},
                     {"grid_runs", c.grid_runs},
                     {"stable_at_hover", c.stable_points},
                     {"rightmost_real_per_s", c.worst_real},
                     {"optimum", optimum},
                     {"error", c.run.status.message()}});
  }
  if (world.root()) {
    Write(fs::path(dir) / "plot.json", plot.dump(2) + "\n");
    if (draw_study) summary.figures = draw_study(dir);
    if (!summary.figures.figures.empty()) {
      md += "\n## Figures\n\n";
      for (const std::string& f : summary.figures.figures) md += fmt::format("![{}]({})\n", f, f);
    }
    Write(fs::path(dir) / "study.md", md);
    Write(fs::path(dir) / "study.json", study.dump(2) + "\n");
  }
  return summary;
}

}  // namespace tandemtune
