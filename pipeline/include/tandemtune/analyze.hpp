// `tandemtune analyze` (docs/physical.md): the closed loop linearised at hover, x' = A δx with A
// the exact Jacobian of the right-hand side at the initial state (model.hpp's EvaluateJacobian),
// and the summary of its eigenvalues at every point of a grid. Works for every coupling and law, so
// the paper coupling's spectrum can be set beside the physical one.
#pragma once

#include <cmath>
#include <cstddef>
#include <functional>
#include <string>
#include <vector>

#include "tandemtune/grid.hpp"
#include "tandemtune/scenario.hpp"
#include "tandemtune/stop.hpp"

namespace tandemtune {

/// The spectrum of A at one point. Modes with |λ| < tolerance are neutral (an integrator of a
/// position nothing holds, the quaternion's norm, a state the law does not read) and counted apart;
/// the others give the right-most mode.
struct ModeSummary {
  /// The linearisation can be judged: every entry of A finite, the eigenvalue solver converged, and
  /// no more neutral modes than the same composition (coupling, law, grip) has at the embedded
  /// defaults; a degenerate parameter (a rotor that never responds, a vanishing mass) makes
  /// whole parts neutral. An untrusted point is neither stable nor unstable.
  bool trusted = false;
  std::string untrusted;           ///< why not, when not: one phrase
  bool stable = false;             ///< trusted, and no mode grows (spectrum.hpp's Grows)
  double rightmost_real = 0.0;     ///< max Re λ over the non-neutral modes [1/s]
  double rightmost_hz = 0.0;       ///< its frequency |Im λ| / 2π [Hz]
  double rightmost_damping = 0.0;  ///< its damping ratio −Re λ / |λ| [-]
  double fastest = 0.0;            ///< max |λ|, the stiffness an explicit step must resolve [1/s]
  int neutral = 0;                 ///< modes with |λ| < tolerance
  int states = 0;                  ///< the size of A
  std::vector<double> real, imag;  ///< every eigenvalue, when asked for [1/s]
};

/// The spectrum of `scenario`'s closed loop at hover (its initial state).
ModeSummary LinearModes(const Scenario& scenario, double tolerance, bool keep_eigenvalues = false);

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
/// (the right-most columns empty where untrusted).
std::string AnalyzeCsv(const SweepGrid& grid, const std::vector<ModeSummary>& modes);

}  // namespace tandemtune
