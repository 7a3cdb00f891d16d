// The figures `tandemtune bench` reports: sweep throughput on a table grid (one thread and N
// threads alternating, so that their ratio is measured under the same load), the right-hand
// side's cost, the fast path's worst error against CVODE at rtol 1e-10 on the whole grid, the
// time to accuracy of every integrator, and optionally the cost against grid size and horizon.
// Medians of several repeats. For a regression gate use the Google Benchmark suite (bench/).
#pragma once

#include <cstddef>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "tandemtune/core/scenario.hpp"
#include "tandemtune/core/status.hpp"
#include "tandemtune/engine/grid_request.hpp"

namespace tandemtune {

struct BenchOptions {
  std::vector<double> masses, gains;  ///< the grid [kg], [rpm/N]
  /// The physical path's gains at 5 kg [rpm/N]; empty: 40:1:210 (171 runs).
  std::vector<double> physical_gains;
  int threads = 1;
  int repeats = 5;
  bool scaling = false;
  /// Also the realistic tables (docs/performance.md, "Realistic tables"), each batched and one run
  /// at a time: the grid with held sensor noise and a thrust-constant spread, and the realistic
  /// scenario on the physical coupling over `realistic_physical_masses` ×
  /// `realistic_physical_gains` (empty: 0.25:0.25:5 kg × 40:10:210 rpm/N), both with
  /// `realistic_samples` samples at their 95th percentile.
  bool realistic = false;
  int realistic_samples = 100;
  std::vector<double> realistic_physical_masses, realistic_physical_gains;
};

/// The realistic tables' scenarios (docs/performance.md, "Realistic tables"), `samples` samples at
/// the 95th percentile: the default paper path with 0.3 N of force-sensor noise held at the output
/// step and ±5 % thrust constant; data/scenarios/realistic.yaml's world on the physical coupling
/// with the far_end law and pins.
Scenario RealisticPaperScenario(int samples);
Scenario RealisticPhysicalScenario(int samples);

struct BenchReport {
  std::size_t grid_runs = 0;
  double horizon_s = 0.0, dense_step_s = 0.0;
  double wall_s = 0.0, wall_1_thread_s = 0.0;  ///< medians of one sweep of the grid
  double rhs_ns = 0.0;                         ///< one right-hand side, mid-climb
  double max_err_vs_cvode_m = 0.0, cvode_wall_s = 0.0;
  struct Accuracy {
    std::string integrator;
    double setting = 0.0;  ///< the step [s], or CVODE's rtol
    double ms_per_run = 0.0, max_err_m = 0.0;
    bool batched = false;  ///< the batches of batch.hpp; else one run at a time
    /// Over the whole grid, and on the robust subset's objectives (10 samples at each point of
    /// the 126-run subset), against CVODE at rtol 1e-10; NaN where not measured (CVODE itself).
    double grid_max_err_m = 0.0, robust_max_err_m = 0.0;
    long rhs_per_run = 0;
  };
  std::size_t accuracy_runs = 0;
  std::vector<Accuracy> time_to_accuracy;
  struct Scaling {
    std::size_t runs = 0;
    double horizon_s = 0.0, wall_s = 0.0;
    long peak_rss_kib = 0;
    std::string path = "paper";  ///< paper, physical (far_end, pin, 5 kg), robust (N samples)
    int samples = 1;
  };
  std::vector<Scaling> scaling;
  long peak_rss_kib = 0;
  // Batches of runs (batch.hpp) against one run at a time, measured in the same invocation.
  std::size_t batch_width = 1;
  std::string batch_isa;
  double scalar_wall_s = 0.0, scalar_wall_1_thread_s = 0.0;  ///< the same sweep, no batches
  double max_err_batch_vs_scalar_m = 0.0;                    ///< 0: bit for bit
  double rhs_per_run = 0.0;  ///< the grid's first run's right-hand sides
  /// The physical coupling (far_end law, pin grip) at 5 kg over P_Z 40:1:210: `integrator: auto`
  /// (the explicit stiff path in batches), the same without batches, and BDF.
  std::size_t physical_runs = 0;
  double physical_wall_s = 0.0, physical_scalar_wall_s = 0.0, physical_bdf_wall_s = 0.0;
  double physical_step_s = 0.0;
  double physical_rhs_per_run = 0.0;  ///< the explicit path's right-hand sides per run
  double physical_max_err_m = 0.0, physical_bdf_max_err_m = 0.0;  ///< vs BDF at rtol 1e-10
  double physical_reference_wall_s = 0.0;
  /// ARKODE's DIRK at rtol 1e-4 (one timing: it is the slowest of the three).
  double physical_dirk_wall_s = 0.0, physical_dirk_max_err_m = 0.0;
  /// A whole table (grid and refinement): batched (the median of the repeats) and one run at a
  /// time (one timing); identical when every row's gain, error and evaluation count are the same
  /// bits. `runs`: the samples' and the nominal runs at every grid point.
  struct Table {
    std::size_t runs = 0;
    double batched_s = 0.0, scalar_s = 0.0;
    bool identical = false;
  };
  /// The 100-sample robust table over the grid (docs/performance.md, "Monte Carlo tables").
  Table robust;
  /// The realistic tables (BenchOptions::realistic), batched at most 3 times.
  Table realistic, realistic_physical;
};

/// Runs the measurements; `on_line` receives each result line as soon as it is measured.
/// Invalid with what is wrong with the options.
Status RunBenchmark(const BenchOptions& options,
                    const std::function<void(const std::string&)>& on_line, BenchReport* report);

/// The report as JSON (the `--json` file of `tandemtune bench`).
std::string BenchJson(const BenchOptions& options, const BenchReport& report);

}  // namespace tandemtune

namespace tandemtune {

/// `tandemtune bench --coupling physical` (docs/physical.md): one physical run per (law, grip) at
/// each mass, by every integrator setting of the stiff and the fixed-step paths, against CVODE BDF
/// at rtol 1e-10; and the default path's sweep throughput on a small grid.
struct PhysicalBenchOptions {
  std::vector<double> masses = {5.0};  ///< [kg]
  double gain = 140.0;                 ///< P_Z [rpm/N]
  int threads = 1;
  int repeats = 5;
};

struct PhysicalBenchReport {
  struct Row {
    std::string law, grip, integrator;  ///< integrator: "bdf autodiff rtol 1e-05", "rk4 0.001 s"
    bool is_default = false;            ///< the setting `integrator: auto` uses
    double mass = 0.0;
    std::string status;
    double ms_per_run = 0.0;  ///< median over the repeats, one thread
    long rhs_evals = 0, jacobians = 0, factorizations = 0;
    double peak_m = 0.0, err_vs_reference_m = 0.0;
  };
  std::vector<Row> rows;
  std::size_t sweep_runs = 0;
  double sweep_wall_s = 0.0, sweep_wall_1_thread_s = 0.0;
};

Status RunPhysicalBenchmark(const PhysicalBenchOptions& options,
                            const std::function<void(const std::string&)>& on_line,
                            PhysicalBenchReport* report);

std::string PhysicalBenchJson(const PhysicalBenchOptions& options,
                              const PhysicalBenchReport& report);

/// `bench` as a front end is given it: the grid as range texts, the coupling by name, and the
/// file its JSON goes to. Messages name the inputs by these fields.
struct BenchRequest {
  /// The grid [kg], [rpm/N]. With the physical coupling the defaults stand for 5 kg and 140 rpm/N,
  /// and `pz` gives one gain.
  std::string masses = kDefaultMasses, pz = kDefaultGains;
  std::string coupling = "paper";   ///< paper (the sweep grid) or physical
  std::optional<std::string> json;  ///< the report's file, checked as an output
  int threads = 1;
  int repeats = 5;
  bool scaling = false;
  /// BenchOptions::realistic; the physical table's grid is masses × pz where they are given.
  bool realistic = false;
  int realistic_samples = 100;  ///< at least 1
  Status Validate() const;
};

/// A request turned into the options of its benchmark (PlanBench).
struct BenchPlan {
  Status status;                      ///< BenchRequest::Validate's
  std::vector<std::string> warnings;  ///< the grid's (a range that stops short of its end)
  bool physical = false;
  BenchOptions paper;
  PhysicalBenchOptions physical_options;
};
BenchPlan PlanBench(const BenchRequest& request);

/// The plan's measurements (RunBenchmark or RunPhysicalBenchmark), each line to `on_line` as it
/// is measured; `json` the report as JSON.
struct BenchResult {
  Status status;
  std::string json;
};
BenchResult RunBench(const BenchPlan& plan, const std::function<void(const std::string&)>& on_line);

}  // namespace tandemtune
