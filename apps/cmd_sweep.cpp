// `tandemtune sweep` and `tandemtune table` (issue 3): the grid of closed-loop runs and the
// adaptation table, with checkpoint and resume (SPEC §6–§7).
#include <fmt/format.h>

#include <chrono>
#include <cmath>
#include <iostream>
#include <memory>
#include <optional>

#include "cli_common.hpp"
#include "commands.hpp"
#include "long_run.hpp"
#include "sweep_stage.hpp"
#include "tandemtune/scenario_yaml.hpp"

namespace tandemtune::cli {
namespace {

// The flags `sweep` and `table` share.
struct GridFlags {
  std::optional<std::string> scenario, threads;
  std::string masses = kDefaultMasses, gains = kDefaultGains;
  std::vector<std::string> sets, sweeps;
  std::string out;
  bool fresh = false;

  void Register(CLI::App* cmd, const std::string& default_out, bool with_sweep) {
    out = default_out;
    cmd->add_option("--scenario", scenario,
                    "Scenario YAML file (default: the embedded paper scenario)");
    cmd->add_option("--masses", masses, "Payload masses [kg]: a:step:b or a,b,c")
        ->capture_default_str();
    cmd->add_option("--pz", gains, "Follower gains P_Z [rpm/N]: a:step:b or a,b,c")
        ->capture_default_str();
    cmd->add_option("--set", sets, "Override one scenario parameter: key=value (repeatable)");
    if (with_sweep) {
      cmd->add_option(
          "--sweep", sweeps,
          "Sweep another parameter too: key=a:step:b or key=a,b,c (repeatable; inner axes)");
    }
    cmd->add_option("--threads", threads, "OpenMP threads (default: all cores)");
    cmd->add_option("--out", out, "Output CSV file")->capture_default_str();
    cmd->add_flag("--fresh", fresh, "Discard a checkpoint of another run instead of refusing it");
  }

  struct Prepared {
    Scenario base;
    SweepGrid grid;
    int threads = 1;
  };

  // Every input is checked here, before any file is touched.
  Prepared Prepare(bool table) const {
    Prepared p;
    std::vector<Override> overrides;
    for (const std::string& s : sets) overrides.push_back(ParseSetOption(s));
    p.base = LoadScenario(scenario, overrides);
    std::vector<double> m = ParseAxisFlag("--masses", "payload.mass", masses);
    std::vector<double> g = ParseAxisFlag("--pz", "follower.p_z", gains);
    std::string problem;
    if (table) {
      problem = MakeTableGrid(std::move(m), std::move(g), &p.grid);
    } else {
      problem = p.grid.AddAxis({FindParameter("payload.mass"), std::move(m)});
      if (problem.empty()) problem = p.grid.AddAxis({FindParameter("follower.p_z"), std::move(g)});
    }
    if (!problem.empty()) throw InputError(problem);
    for (const std::string& s : sweeps) {
      const std::size_t eq = s.find('=');
      if (eq == std::string::npos || eq == 0) {
        throw InputError(fmt::format("--sweep: expected key=values, got '{}'", s));
      }
      const std::string key = s.substr(0, eq);
      const ParameterInfo* param = FindParameter(key);
      if (param == nullptr) throw InputError(fmt::format("--sweep {}: unknown parameter", key));
      if (key == "payload.mass" || key == "follower.p_z") {
        throw InputError(
            fmt::format("--sweep {}: use {}", key, key == "payload.mass" ? "--masses" : "--pz"));
      }
      std::vector<double> values = ParseAxisFlag("--sweep " + key, key, s.substr(eq + 1));
      problem = p.grid.AddAxis({param, std::move(values)});
      if (!problem.empty()) throw InputError(fmt::format("--sweep {}", problem));
    }
    problem = p.grid.ValidatePoints(p.base);
    if (!problem.empty()) throw InputError(fmt::format("grid: {}", problem));
    p.threads = ParseThreads(threads);
    std::vector<std::string> inputs;
    if (scenario) inputs.push_back(*scenario);
    CheckOutputPath("--out", out, inputs);
    return p;
  }

  // Everything that determines the result file, for the checkpoint key (SPEC §7).
  std::string Key(const std::string& command, const Prepared& p, const std::string& extra) const {
    return HashKey(fmt::format("tandemtune {} {}\n{}{}{}", TANDEMTUNE_VERSION, command,
                               ScenarioToYaml(p.base), p.grid.Describe(), extra));
  }
};

double Seconds(std::chrono::steady_clock::time_point since) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - since).count();
}

int Interrupted(const Interruption& interruption, const Checkpoint& checkpoint, std::size_t done,
                std::size_t total) {
  std::cerr << fmt::format(
      "tandemtune: interrupted with {} of {} points done; {} keeps them: run the same command "
      "again "
      "to resume\n",
      done, total, checkpoint.path());
  return interruption.exit_code();
}

nlohmann::json BaseSummary(const std::string& command, const GridFlags::Prepared& p,
                           const StageResult& stage, double wall) {
  const double computed = static_cast<double>(stage.summary.computed);
  return {{"tool", "tandemtune"},
          {"version", TANDEMTUNE_VERSION},
          {"command", command},
          {"threads", p.threads},
          {"grid_points", p.grid.size()},
          {"computed_points", stage.summary.computed},
          {"resumed_points", stage.resumed},
          {"sweep_wall_s", wall},
          {"sweep_runs_per_s", wall > 0 ? computed / wall : 0.0},
          {"sweep_rhs_evals", stage.summary.rhs_evals}};
}

}  // namespace

Action RegisterSweepCommand(CLI::App& app) {
  auto flags = std::make_shared<GridFlags>();
  CLI::App* cmd =
      app.add_subcommand("sweep", "Run the closed loop at every (mass, P_Z, ...) grid point");
  flags->Register(cmd, "sweep.csv", true);
  return [flags, cmd]() {
    if (!cmd->parsed()) return -1;
    const GridFlags::Prepared p = flags->Prepare(false);
    Interruption interruption;
    Checkpoint checkpoint(flags->out + ".checkpoint", flags->Key("sweep", p, ""), flags->fresh);
    const auto start = std::chrono::steady_clock::now();
    const StageResult stage =
        RunSweepStage(p.base, p.grid, p.threads, checkpoint, interruption, "sweep");
    const double wall = Seconds(start);
    if (stage.interrupted) {
      return Interrupted(interruption, checkpoint, stage.resumed + stage.summary.computed,
                         p.grid.size());
    }

    // SPEC §7 and issue 3: mass, gain, tuning metric, status, every metric, then the other axes.
    std::string csv =
        "mass_kg,pz_rpm_per_N,err_m,status,peak_abs_m,max_m,min_m,rms_m,iae_m_s,final_m";
    const auto& axes = p.grid.axes();
    for (std::size_t a = 2; a < axes.size(); ++a) {
      csv += ',';
      csv += ColumnName(*axes[a].param);
    }
    csv += '\n';
    std::vector<std::size_t> at(axes.size());
    for (std::size_t i = 0; i < p.grid.size(); ++i) {
      p.grid.Coordinates(i, at.data());
      const PointResult& r = stage.points[i];
      const Metrics& m = r.metrics;
      csv += fmt::format("{:.17g},{:.17g},{},{},{},{},{},{},{},{}", axes[0].values[at[0]],
                         axes[1].values[at[1]], Cell(r.objective), ToString(r.status),
                         Cell(m.peak_abs), Cell(m.max), Cell(m.min), Cell(m.rms), Cell(m.iae),
                         Cell(m.final_value));
      for (std::size_t a = 2; a < axes.size(); ++a) {
        csv += ',';
        csv += FormatValue(*axes[a].param, axes[a].values[at[a]]);
      }
      csv += '\n';
    }
    WriteFileAtomic(flags->out, csv);
    WriteSummary(flags->out, BaseSummary("sweep", p, stage, wall));
    checkpoint.Remove();
    std::cout << fmt::format(
        "sweep: {} points ({} resumed) in {:.3f} s with {} threads; wrote {}\n", p.grid.size(),
        stage.resumed, wall, p.threads, flags->out);
    return kExitOk;
  };
}

Action RegisterTableCommand(CLI::App& app) {
  auto flags = std::make_shared<GridFlags>();
  auto refine = std::make_shared<RefineOptions>();
  CLI::App* cmd = app.add_subcommand(
      "table",
      "The adaptation table: best P_Z per mass, grid and NLopt-refined (the article's Table 2)");
  flags->Register(cmd, "table.csv", false);
  cmd->add_option("--xtol", refine->xtol_abs, "Refinement tolerance on P_Z [rpm/N]")
      ->capture_default_str();
  cmd->add_option("--ftol", refine->ftol_abs, "Refinement tolerance on the metric [m]; 0 = off")
      ->capture_default_str();
  cmd->add_option("--max-evals", refine->max_evals, "Closed-loop runs per refinement at most")
      ->capture_default_str();
  return [flags, refine, cmd]() {
    if (!cmd->parsed()) return -1;
    const GridFlags::Prepared p = flags->Prepare(true);
    if (!(refine->xtol_abs > 0) || !std::isfinite(refine->xtol_abs)) {
      throw InputError(fmt::format("--xtol: must be > 0 (got {})", refine->xtol_abs));
    }
    if (!(refine->ftol_abs >= 0) || !std::isfinite(refine->ftol_abs)) {
      throw InputError(fmt::format("--ftol: must be >= 0 (got {})", refine->ftol_abs));
    }
    if (refine->max_evals < 1) {
      throw InputError(fmt::format("--max-evals: must be >= 1 (got {})", refine->max_evals));
    }
    Interruption interruption;
    const std::string extra =
        fmt::format("refine {} {:.17g} {:.17g} {}\n", static_cast<int>(refine->algorithm),
                    refine->xtol_abs, refine->ftol_abs, refine->max_evals);
    Checkpoint checkpoint(flags->out + ".checkpoint", flags->Key("table", p, extra), flags->fresh);
    const auto start = std::chrono::steady_clock::now();
    const StageResult stage =
        RunSweepStage(p.base, p.grid, p.threads, checkpoint, interruption, "sweep ");
    const double sweep_wall = Seconds(start);
    const std::size_t total = p.grid.size() + p.grid.axes()[0].values.size();
    if (stage.interrupted) {
      return Interrupted(interruption, checkpoint, stage.resumed + stage.summary.computed, total);
    }

    // Refinement, one row per mass; rows already in the checkpoint are kept.
    const std::vector<double>& masses = p.grid.axes()[0].values;
    std::vector<TableRow> rows(masses.size());
    std::vector<std::uint8_t> skip(masses.size(), 0);
    std::size_t rows_resumed = 0;
    for (const std::string& record : checkpoint.records()) {
      std::size_t row = 0;
      TableRow r;
      if (DecodeRow(record, &row, &r) && row < rows.size() && skip[row] == 0) {
        r.mass = masses[row];
        rows[row] = r;
        skip[row] = 1;
        ++rows_resumed;
      }
    }
    Progress progress("refine", masses.size(), rows_resumed);
    TableOptions options;
    options.threads = p.threads;
    options.refine = *refine;
    options.skip = skip;
    options.cancel = interruption.flag();
    std::size_t rows_refined = 0;
    options.on_row = [&](std::size_t row, const TableRow& r) {
      checkpoint.Append(EncodeRow(row, r));
      ++rows_refined;
      interruption.CountPoint();
      progress.Advance();
    };
    const auto refine_start = std::chrono::steady_clock::now();
    const bool complete = RefineTable(p.base, p.grid, stage.points, rows, options);
    progress.Finish();
    const double refine_wall = Seconds(refine_start);
    if (!complete) {
      return Interrupted(interruption, checkpoint, p.grid.size() + rows_resumed + rows_refined,
                         total);
    }

    std::string csv =
        "mass_kg,pz_grid_rpm_per_N,err_grid_m,pz_opt_rpm_per_N,err_opt_m,evals,status,nlopt_"
        "result\n";
    long evals = 0;
    for (const TableRow& r : rows) {
      const bool has_numbers = r.status == RowStatus::kOk || r.status == RowStatus::kAtBound;
      csv += fmt::format("{:.17g},{},{},{},{},{},{},{}\n", r.mass,
                         has_numbers ? Cell(r.pz_grid) : "", has_numbers ? Cell(r.err_grid) : "",
                         has_numbers ? Cell(r.pz_opt) : "", has_numbers ? Cell(r.err_opt) : "",
                         r.evals, ToString(r.status), has_numbers ? r.nlopt_name : "");
      evals += r.evals;
    }
    WriteFileAtomic(flags->out, csv);
    nlohmann::json summary = BaseSummary("table", p, stage, sweep_wall);
    summary["refine_wall_s"] = refine_wall;
    summary["refine_evals"] = evals;
    summary["resumed_rows"] = rows_resumed;
    summary["wall_s"] = Seconds(start);
    WriteSummary(flags->out, summary);
    checkpoint.Remove();
    std::cout << fmt::format(
        "table: {} masses x {} gains ({} points resumed) and {} refinement runs in "
        "{:.3f} s with {} threads; wrote {}\n",
        masses.size(), p.grid.axes()[1].values.size(), stage.resumed, evals, Seconds(start),
        p.threads, flags->out);
    return kExitOk;
  };
}

}  // namespace tandemtune::cli
