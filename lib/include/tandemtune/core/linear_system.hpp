// The closed loop linearised at hover with its named inputs and outputs (linear_ports.hpp), and the
// classical loop-at-a-time analysis of it (docs/analysis.md): frequency responses, a loop broken at
// a command and its gain, phase, delay and disk margins, the sensitivity peaks. The matrices are
// the exact Jacobians of the right-hand side (ceres::Jet); the frequency responses solve with the
// Hessenberg form of A, O(n²) per frequency.
#pragma once

#include <cmath>
#include <complex>
#include <string>
#include <vector>

#include "tandemtune/core/linear_ports.hpp"
#include "tandemtune/core/model.hpp"
#include "tandemtune/core/status.hpp"

namespace tandemtune {

/// δx' = A δx + B u, y = C δx + D u; dense, column-major. Times in s, frequencies in rad/s.
struct LinearSystem {
  int states = 0, inputs = 0, outputs = 0;
  std::vector<double> a, b, c, d;        ///< n × n, n × inputs, outputs × n, outputs × inputs
  std::vector<std::string> state_names;  ///< "leader_z", "follower_w1", "sensor_3", …
  double A(int i, int j) const { return a[static_cast<std::size_t>(j * states + i)]; }
  double B(int i, int k) const { return b[static_cast<std::size_t>(k * states + i)]; }
  double C(int i, int j) const { return c[static_cast<std::size_t>(j * outputs + i)]; }
  double D(int i, int k) const { return d[static_cast<std::size_t>(k * outputs + i)]; }
};

/// The model's closed loop at its initial state (the hover rest state, docs/model.md §4, §9) with
/// every input and output of linear_ports.hpp. The wind's inputs act through `drag` on each
/// vehicle and `beam_drag` on the physical beam [N·s/m] (the scenario's disturbance.wind.drag and
/// beam_drag; the design model itself carries none).
LinearSystem LinearizeAtHover(const Model& model, double drag, double beam_drag);

/// One input to one output of a linear system, or a loop's open-loop response, evaluated at
/// s = jω. Holds the Hessenberg form of its A.
class FrequencyResponse {
 public:
  /// None yet (OpenLoop makes one): 0 states, 0 at every frequency.
  FrequencyResponse() = default;
  /// From input `input` to output `output` with every loop closed.
  FrequencyResponse(const LinearSystem& system, int input, int output);
  /// The loop broken at its command (linear_ports.hpp's LoopInfo): L(s) = −C_L (sI − A + B_L C_L)⁻¹
  /// B_L, the negative-feedback convention, so that the closed loop is 1/(1 + L). Invalid
  /// (field `loop`) where the command depends on its own input directly (D_LL ≠ 0).
  static Status OpenLoop(const LinearSystem& system, const LoopInfo& loop, FrequencyResponse* out);

  std::complex<double> At(double w) const;
  int states() const { return n_; }

 private:
  void Reduce(std::vector<double> a, const double* b, const double* c, double d, double sign);
  int n_ = 0;
  std::vector<double> a_;      ///< A balanced, S⁻¹ A S, column-major
  std::vector<double> h_;      ///< its Hessenberg form Qᵀ (S⁻¹ A S) Q, column-major
  std::vector<double> q_;      ///< Q, column-major
  std::vector<double> b_, c_;  ///< S⁻¹ b and c S
  double d_ = 0.0, sign_ = 1.0;
};

/// The margins of a loop L (the negative-feedback convention) over [w_min, w_max] [rad/s]: every
/// crossing found on a logarithmic grid of `per_decade` points a decade and refined by bisection
/// to the round-off of ω, the peaks by golden-section search. A margin with no crossing is +inf
/// (or 0 for gm_down) and its frequency NaN.
struct LoopMargins {
  /// The smallest factor k > 1 on L at which the loop reaches −1: 1/|L| at a phase crossover
  /// (Im L = 0, −1 < Re L < 0) [-], and where [rad/s].
  double gm_up = HUGE_VAL, w_gm_up = NAN;
  /// The largest factor k < 1 that does so: 1/|L| at a phase crossover with Re L < −1 [-].
  double gm_down = 0.0, w_gm_down = NAN;
  /// The smallest 180° + ∠L at a gain crossover (|L| = 1), ∠L in (−180°, 180°] and the margin
  /// taken into (−180°, 180°] [deg], and where [rad/s].
  double pm_deg = HUGE_VAL, w_pm = NAN;
  /// The smallest PM_i / ω_i over the gain crossovers with PM_i > 0; 0 if one has PM_i ≤ 0 [s].
  double delay_margin = HUGE_VAL;
  /// The balanced disk margin (σ = 0): α = 2 / max_ω |S − T|, S = 1/(1 + L), T = L/(1 + L) [-];
  /// the gains in [(2 − α)/(2 + α), (2 + α)/(2 − α)] and the phases within ±2 atan(α/2) keep
  /// the loop stable, together. Where the peak is [rad/s].
  double disk_alpha = HUGE_VAL, w_disk = NAN;
  double disk_gm_low = 0.0, disk_gm_high = HUGE_VAL, disk_pm_deg = 90.0;
  /// The peaks of |S| and |T| [-], and where [rad/s].
  double ms = 0.0, w_ms = NAN, mt = 0.0, w_mt = NAN;
};

/// The frequency grid the margins search by default [rad/s] and its density [points a decade].
inline constexpr double kMarginMinFrequency = 1e-3, kMarginMaxFrequency = 1e4;
inline constexpr int kMarginPointsPerDecade = 200;

/// Without `peaks`, only the crossings and their margins (Ms, Mt and the disk margin stay unset).
LoopMargins Margins(const FrequencyResponse& loop, double w_min = kMarginMinFrequency,
                    double w_max = kMarginMaxFrequency, int per_decade = kMarginPointsPerDecade,
                    bool peaks = true);

}  // namespace tandemtune
