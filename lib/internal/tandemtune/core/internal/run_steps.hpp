// The pieces of a run that the scalar integrators (rk4.cpp, simulator.cpp's MetricSink) and the
// batch kernel (batch_kernel.hpp) share, written once and templated on the scalar: a double, or a
// SIMD batch of one run per lane. Each is a fixed sequence of IEEE operations (no contraction:
// -ffp-contract=off), so a lane's bits are the scalar run's.
#pragma once

#include <cmath>
#include <cstddef>
#include <limits>

#include "tandemtune/core/lanes.hpp"
#include "tandemtune/core/simulator.hpp"

namespace tandemtune {

/// One classical RK4 step of h (docs/model.md §5): x advances, given k1 = f(x) already evaluated;
/// `f(x, dx)` evaluates the right-hand side three more times into k2, k3, k4 through `tmp`.
template <class T, class F>
void Rk4Step(F&& f, T* x, const T* k1, T* k2, T* k3, T* k4, T* tmp, std::size_t n, double h) {
  for (std::size_t i = 0; i < n; ++i) tmp[i] = x[i] + 0.5 * h * k1[i];
  f(tmp, k2);
  for (std::size_t i = 0; i < n; ++i) tmp[i] = x[i] + 0.5 * h * k2[i];
  f(tmp, k3);
  for (std::size_t i = 0; i < n; ++i) tmp[i] = x[i] + h * k3[i];
  f(tmp, k4);
  for (std::size_t i = 0; i < n; ++i) x[i] += (h / 6.0) * (k1[i] + 2.0 * (k2[i] + k3[i]) + k4[i]);
}

/// The Err_z metrics of docs/model.md §5 and §12, accumulated over the samples k = 0 … N from the
/// components a run's sink reads (`z`: z_L, z_F, and with the effort the follower's four rotor
/// speeds). t = 0 is excluded from all but the IAE trapezoid, which starts there.
template <class T>
struct ErrorAccumulator {
  T peak = T(0.0), max = T(-std::numeric_limits<double>::infinity());
  T min = T(std::numeric_limits<double>::infinity()), sum_squares = T(0.0), iae = T(0.0);
  T effort_squares = T(0.0), peak_rate = T(0.0), previous_abs = T(0.0);
  T final = T(std::numeric_limits<double>::quiet_NaN());
  T third_quarter = T(0.0), last_quarter = T(0.0);  // the envelope's peaks there (§12)
  T previous_rotor[4] = {T(0.0), T(0.0), T(0.0), T(0.0)};
  std::size_t count = 0;  // the samples after t = 0

  /// Sample k of N = `outputs`; `effort`: z holds the rotor speeds too.
  void Add(std::size_t k, std::size_t outputs, const T* z, double output_step, bool effort) {
    using lanes::Select;
    const T err = z[0] - z[1];
    const T abs_err = Abs(err);
    if (k > 0) {
      peak = Select(peak < abs_err, abs_err, peak);
      max = Select(max < err, err, max);
      min = Select(err < min, err, min);
      sum_squares += err * err;
      iae += 0.5 * (previous_abs + abs_err) * output_step;
      ++count;
      // §12: the envelope's last two quarters, (N/2, 3N/4] and (3N/4, N].
      if (4 * k > 3 * outputs) {
        last_quarter = Select(last_quarter < abs_err, abs_err, last_quarter);
      } else if (2 * k > outputs) {
        third_quarter = Select(third_quarter < abs_err, abs_err, third_quarter);
      }
      if (effort) {  // docs/robust.md: the follower's rotor-speed rates
        for (std::size_t i = 0; i < 4; ++i) {
          const T d = (z[2 + i] - previous_rotor[i]) / output_step;
          effort_squares += d * d;
          const T rate = Abs(d);
          peak_rate = Select(peak_rate < rate, rate, peak_rate);
        }
      }
    }
    previous_abs = abs_err;
    final = err;
    if (effort) {
      for (std::size_t i = 0; i < 4; ++i) previous_rotor[i] = z[2 + i];
    }
  }

  static double Abs(double v) { return std::abs(v); }
  template <class B>
  static B Abs(const B& v) {
    return xsimd::abs(v);
  }
};

/// Calls f(from.x, to.x) for every accumulated value x (a batch's lanes are read out this way).
template <class A, class B, class F>
void ForEachValue(const ErrorAccumulator<A>& from, ErrorAccumulator<B>& to, F&& f) {
  f(from.peak, to.peak), f(from.max, to.max), f(from.min, to.min);
  f(from.sum_squares, to.sum_squares), f(from.iae, to.iae);
  f(from.effort_squares, to.effort_squares), f(from.peak_rate, to.peak_rate);
  f(from.previous_abs, to.previous_abs);
  f(from.final, to.final), f(from.third_quarter, to.third_quarter);
  f(from.last_quarter, to.last_quarter);
  for (std::size_t i = 0; i < 4; ++i) f(from.previous_rotor[i], to.previous_rotor[i]);
  to.count = from.count;
}

/// The metrics of a finished run from its accumulator (one lane's, for a batch); `effort`: it
/// accumulated the effort; the tilt is the caller's. Not inline: defined in simulator.cpp with the
/// baseline instruction set, so that a batch kernel compiled for another one (batch_<isa>.cpp)
/// emits no copy of it the linker could keep for the whole program.
Metrics ToMetrics(const ErrorAccumulator<double>& a, bool effort, std::size_t outputs);

}  // namespace tandemtune
