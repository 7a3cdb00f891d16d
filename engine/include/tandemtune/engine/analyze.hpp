// `tandemtune analyze` (docs/physical.md, docs/analysis.md): the closed loop linearised at hover,
// x' = A δx with A the exact Jacobian of the right-hand side at the initial state (model.hpp's
// EvaluateJacobian), and the summary of its eigenvalues at every point of a grid; with a loop
// broken at a command, its margins and sensitivity peaks; with an input and an output, a frequency
// response; and the linearised loops as an Octave/MATLAB script. Works for every coupling and law,
// so the paper coupling's spectrum can be set beside the physical one.
#pragma once

#include <cmath>
#include <complex>
#include <cstddef>
#include <functional>
#include <string>
#include <vector>

#include "tandemtune/core/linear_system.hpp"
#include "tandemtune/core/scenario.hpp"
#include "tandemtune/core/spectrum.hpp"
#include "tandemtune/core/status.hpp"
#include "tandemtune/core/stop.hpp"
#include "tandemtune/engine/csv_tables.hpp"
#include "tandemtune/engine/jobs.hpp"
#include "tandemtune/optimize/grid.hpp"

namespace tandemtune {

/// Every point of the grid, in parallel (OpenMP, `threads`); `on_point` after each (any thread,
/// serialised). Once `stop` asks, no further point starts and the result is empty.
std::vector<ModeSummary> AnalyzeGrid(const Scenario& base, const SweepGrid& grid, double tolerance,
                                     int threads,
                                     const std::function<void(std::size_t)>& on_point = {},
                                     StopToken stop = {});

/// Over a grid's spectra: how many points are stable, how many cannot be judged, and the
/// right-most real part of the trusted ones [1/s] (−∞ for no point).
struct GridStability {
  std::size_t stable = 0;
  std::size_t untrusted = 0;
  double worst_real = -HUGE_VAL;
};
GridStability Summarize(const std::vector<ModeSummary>& modes);

/// The CSV of `tandemtune analyze`: the grid's columns, then stable (yes, no, or untrusted),
/// rightmost_real_per_s, rightmost_hz, rightmost_damping, fastest_per_s, neutral_modes, states
/// (the right-most columns empty where untrusted); with `margins` (one per point) of the loop
/// `loop`, then loop and the margins' columns (docs/analysis.md), "inf" where a margin has no
/// crossing and "nan" for its frequency.
std::string AnalyzeCsv(const SweepGrid& grid, const std::vector<ModeSummary>& modes,
                       const std::vector<LoopMargins>& margins = {}, std::string_view loop = "");
/// The same as columns: AnalyzeCsv is its Text().
CsvTable AnalyzeTable(const SweepGrid& grid, const std::vector<ModeSummary>& modes,
                      const std::vector<LoopMargins>& margins = {}, std::string_view loop = "");

/// A frequency response asked by name: an input to an output with every loop closed, or a loop's
/// open-loop response L (from "open").
struct ResponseSpec {
  bool open = false;
  int input = -1, output = -1,
      loop = -1;         ///< indices into LinearInputs, LinearOutputs, LinearLoops
  std::string from, to;  ///< the names: "reference_z", "err_z"; "open", "follower_z"
  std::string unit;      ///< the output's unit over the input's: "m/m", "m/N"
};
/// "INPUT:OUTPUT" or "open:LOOP" (linear_ports.hpp); invalid (field bode) with the names there are.
Status ParseResponse(std::string_view text, ResponseSpec* out);

/// "W_MIN:W_MAX:POINTS": POINTS frequencies logarithmically from W_MIN to W_MAX [rad/s]; invalid
/// (field frequencies) unless 0 < W_MIN < W_MAX and 2 ≤ POINTS ≤ 100000.
Status ParseFrequencies(std::string_view text, std::vector<double>* out);

/// What `analyze` is asked besides its grid.
struct AnalyzeOptions {
  /// Eigenvalues with |λ| below it are neutral modes, counted apart [1/s].
  double tolerance = 1e-4;
  /// A loop to break (linear_ports.hpp's LinearLoops), or "" for none: its margins at each point.
  std::string margins;
  /// A frequency response at each point (ParseResponse), or "" for none.
  std::string bode;
  /// Its frequencies (ParseFrequencies).
  std::string frequencies = "0.01:1000:300";
  /// Keep each point's linearised loop (AnalyzeJobResult::systems), for OctaveLoops.
  bool keep_systems = false;
  /// Invalid unless the tolerance is a positive number (field tolerance), the loop and the
  /// response are named as linear_ports.hpp names them (fields margins, bode) and the frequencies
  /// parse (field frequencies).
  Status Validate() const;
  /// Invalid where the scenario gives an asked input no path: a wind with no drag (field bode).
  Status CheckAgainst(const Scenario& base) const;
};

/// The frequency responses of `analyze --bode`: the grid's columns, then from, to, unit, w_rad_s,
/// magnitude, magnitude_db and phase_deg (unwrapped along each point's frequencies, starting in
/// (−180°, 180°]), one row per point and frequency.
std::string ResponseCsv(const SweepGrid& grid, const ResponseSpec& spec,
                        const std::vector<double>& frequencies,
                        const std::vector<std::vector<std::complex<double>>>& responses);

/// The linearised loops as a script Octave (with its control package) and MATLAB run: the names of
/// the inputs, outputs, states and loops, and per grid point loops{k} with the point's
/// coordinates, A, B, C, D and sys = ss(A, B, C, D) with the names (docs/analysis.md).
std::string OctaveLoops(const SweepGrid& grid, const std::vector<LinearSystem>& systems);

/// A grid linearised at hover: every point's summary, the CSV and its stability; empty when the
/// context's stop asked.
struct AnalyzeJobResult {
  std::vector<ModeSummary> modes;
  std::vector<LoopMargins> margins;                          ///< per point, with options.margins
  std::vector<double> frequencies;                           ///< with options.bode [rad/s]
  std::vector<std::vector<std::complex<double>>> responses;  ///< per point and frequency
  std::vector<LinearSystem> systems;  ///< per point, with options.keep_systems
  std::string csv;                    ///< AnalyzeCsv
  std::string response_csv;           ///< ResponseCsv, with options.bode
  GridStability stability;
  int states = 0;  ///< the size of A
  double wall_s = 0.0;
};
/// AnalyzeGrid over the job's grid with the context's threads and stop, one progress step per
/// point ("analyze").
AnalyzeJobResult RunAnalyzeJob(const GridJob& job, const AnalyzeOptions& options,
                               const JobContext& context);

/// The line a front end prints once the analysis has written `out`, ending in a newline:
/// "analyze: 6 points of 50 states in 0.013 s with 2 threads: 6 stable, right-most real part
/// -0.4338 1/s at worst; wrote a.csv".
std::string AnalyzeDoneLine(const GridJob& job, const AnalyzeJobResult& result, int threads,
                            const std::string& out);

}  // namespace tandemtune
