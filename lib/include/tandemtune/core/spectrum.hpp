// The closed loop linearised at a state: the eigenvalues of the exact Jacobian ∂f/∂x (model.hpp's
// EvaluateJacobian), and the step at which classical RK4 keeps every mode's verdict
// (docs/performance.md, "The verdict guard"). The Jacobian is taken to the mixer's basis on each
// vehicle's rotor speeds (an orthogonal similarity, in which the axes of a vehicle at hover
// decouple) and split into its strongly connected blocks (a permutation to block-triangular form),
// whose eigenvalues together are the matrix's, so that the loop costs the small blocks'
// decompositions, not the whole one's.
#pragma once

#include <array>
#include <complex>
#include <cstddef>
#include <span>
#include <string>
#include <vector>

#include "tandemtune/core/model.hpp"
#include "tandemtune/core/scenario.hpp"

namespace tandemtune {

/// Every eigenvalue of ∂f/∂x at one state [1/s].
struct Spectrum {
  static constexpr std::size_t kMax = 128;  ///< the largest state (integrators.hpp's kMaxStateSize)
  std::size_t size = 0;                     ///< the number of eigenvalues, the state's size
  std::array<std::complex<double>, kMax> eigenvalues{};
  /// Every entry of the Jacobian finite and the eigenvalue solver converged: without it the
  /// eigenvalues are not the loop's and say nothing.
  bool trusted = false;
  /// max |λ|, the stiffness an explicit step must resolve [1/s].
  double Radius() const;
  std::span<const std::complex<double>> values() const { return {eigenvalues.data(), size}; }
};

/// Below this |λ| a mode is neutral: an integrator of a position nothing holds, the beam
/// quaternion's norm, a state no law reads (the default of `analyze --tolerance`) [1/s].
inline constexpr double kNeutralRate = 1e-4;

/// Whether a mode grows: not neutral (|λ| ≥ `neutral`), and Re λ above the round-off of an
/// eigenvalue of that size, 1e-7 max(1, |λ|) [1/s].
bool Grows(std::complex<double> lambda, double neutral = kNeutralRate);
/// Whether some mode of the spectrum grows (docs/model.md §12: "unstable at hover").
bool HasGrowingMode(const Spectrum& spectrum, double neutral = kNeutralRate);

/// The spectrum at `x` (model.layout->size() values). Allocates nothing after a thread's first
/// call: its scratch is the thread's own.
Spectrum LinearSpectrum(const Model& model, std::span<const double> x);
/// The same at the model's initial state, the hover rest state (docs/model.md §4, §9).
Spectrum HoverSpectrum(const Model& model);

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

/// The spectrum of `scenario`'s closed loop at hover (its initial state), judged.
ModeSummary LinearModes(const Scenario& scenario, double tolerance, bool keep_eigenvalues = false);

/// RK4's numerical damping of a mode λ at step h: Re λ − ln|R(hλ)|/h, R the method's stability
/// polynomial 1 + z + z²/2 + z³/6 + z⁴/24; positive where RK4 damps the mode more than the
/// truth does [1/s].
double Rk4NumericalDamping(std::complex<double> lambda, double h);

/// The verdict guard (docs/performance.md): the largest step h ≤ h_max with h ρ ≤ factor (ρ the
/// spectral radius: inside RK4's stability region) at which RK4's numerical damping changes no
/// mode with Re λ ≥ −10/horizon by more than a tenth of max(|Re λ|, 1/horizon): an unstable mode
/// stays unstable at nearly its rate, a neutral one stays neutral over the horizon. Searched in
/// steps of 2^(−1/8) from h_max.
double GuardedRk4Step(const Spectrum& spectrum, double h_max, double horizon, double factor);

}  // namespace tandemtune
