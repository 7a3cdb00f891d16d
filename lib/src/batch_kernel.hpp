// The lock-step kernel of batch.hpp, for one xsimd architecture. Included only by the files
// batch_<isa>.cpp, each compiled for its instruction set; everything here depends on the batch
// type, so nothing compiled for one instruction set is shared with code compiled for another.
//
// It repeats, lane by lane, what the scalar path does (rk4.cpp, simulator.cpp's MetricSink):
// the same RK4 stages, the same Hermite weights, the same metric updates, in the same order,
// so each lane's bits are the scalar run's. A lane that leaves the valid region is only marked:
// Simulate reruns it alone (with its step halving and its reason); until the batch ends the lane
// is held at its initial state so that it costs nothing and disturbs nothing.
#pragma once

#include <algorithm>
#include <array>
#include <cmath>
#include <cstring>
#include <limits>

#include "tandemtune/batch.hpp"
#include "tandemtune/closed_loop.hpp"
#include "tandemtune/disturbance.hpp"
#include "tandemtune/integrators.hpp"

namespace tandemtune::batch_detail {

// The members ForEachParameter does not list are compared by SameStructure; a member added to a
// model must go into one of the two (model.hpp), and these sizes remind whoever adds one.
static_assert(sizeof(VehicleModel) == 160 && sizeof(ReferenceModel) == 64 &&
                  sizeof(LeaderLawModel) == 48 && sizeof(SensorModel) == 8 &&
                  sizeof(AdmittanceModel) == 136 && sizeof(BeamModel) == 120 &&
                  sizeof(DisturbanceModel) == 176 && sizeof(Model) == 952,
              "a model member was added: list it in ForEachParameter or SameStructure");

template <class Arch>
class Kernel final : public BatchKernel {
 public:
  using B = xsimd::batch<double, Arch>;
  using Mask = xsimd::batch_bool<double, Arch>;
  static constexpr std::size_t W = B::size;

  std::size_t width() const override { return W; }
  const char* instruction_set() const override { return Arch::name(); }

  void Run(std::span<const Model* const> models, const SimulationParams& numerics,
           std::span<RunResult> results, std::span<bool> rerun, StopToken stop) override {
    const std::size_t n = models.size();
    for (std::size_t j = 0; j < W; ++j) lanes_[j] = models[std::min(j, n - 1)];  // pad
    Pack();
    dynamics::WithLoop(models[0]->system, [&](auto loop) {
      Integrate<decltype(loop)>(n, numerics, results, rerun, stop);
    });
  }

 private:
  static B Lane(const B& b, std::size_t j, double v) {
    alignas(64) double a[W];
    b.store_aligned(a);
    a[j] = v;
    return B::load_aligned(a);
  }

  /// The batch model: the structure of lane 0, the parameters of each lane.
  void Pack() {
    const Model& m = *lanes_[0];
    ModelT<B>& p = packed_;
    p.system = m.system;
    p.layout = m.layout;
    p.leader.rotor_limits = m.leader.rotor_limits;
    p.follower.rotor_limits = m.follower.rotor_limits;
    std::copy(m.admittance.far_end, m.admittance.far_end + 3, p.admittance.far_end);
    p.beam.rigid = m.beam.rigid;
    const DisturbanceModel& d = m.disturbance;
    DisturbanceModelT<B>& e = p.disturbance;
    e.active = d.active, e.held = d.held, e.fixed_step = d.fixed_step, e.wind = d.wind;
    e.seed = d.seed, e.sample = d.sample, e.hold_step = d.hold_step;
    e.force_noise = d.force_noise, e.force_bandwidth = d.force_bandwidth;
    e.accel_noise = d.accel_noise, e.leader_noise = d.leader_noise;
    e.turbulence = d.turbulence, e.gust_tau_horizontal = d.gust_tau_horizontal;
    e.gust_tau_vertical = d.gust_tau_vertical;
    p.track_effort = m.track_effort;
    p.track_tilt = m.track_tilt;
    for (std::size_t j = 0; j < W; ++j) {
      ForEachParameter(*lanes_[j], p, [j](const double& from, B& to) { to = Lane(to, j, from); });
    }
  }

  void PackInputs() {
    alignas(64) double v[12][W];
    for (std::size_t j = 0; j < W; ++j) {
      const DisturbanceInputs& in = noise_[j].inputs();
      for (int i = 0; i < 3; ++i) {
        v[i][j] = in.force[i], v[3 + i][j] = in.accel[i];
        v[6 + i][j] = in.leader_position[i], v[9 + i][j] = in.gust[i];
      }
    }
    for (int i = 0; i < 3; ++i) {
      inputs_.force[i] = B::load_aligned(v[i]), inputs_.accel[i] = B::load_aligned(v[3 + i]);
      inputs_.leader_position[i] = B::load_aligned(v[6 + i]);
      inputs_.gust[i] = B::load_aligned(v[9 + i]);
    }
  }

  /// Per-lane metric accumulators: MetricSink's, one lane each.
  struct Metric {
    B peak = B(0.0), max = B(-std::numeric_limits<double>::infinity());
    B min = B(std::numeric_limits<double>::infinity()), sum_squares = B(0.0), iae = B(0.0);
    B effort_squares = B(0.0), previous_abs = B(0.0), final = B(0.0);
    B third_quarter = B(0.0), last_quarter = B(0.0);  // the envelope's (docs/model.md §12)
    B previous_rotor[4] = {B(0.0), B(0.0), B(0.0), B(0.0)};
  };

  template <class Loop>
  void Derivatives(const B* x, B* dx, bool held) const {
    Loop::Derivatives(packed_, x, dx, held ? &inputs_ : nullptr);
  }

  template <class Loop>
  void Advance(B* x, const B* k1, double h, bool held) {
    constexpr std::size_t n = Loop::kSize;
    for (std::size_t i = 0; i < n; ++i) tmp_[i] = x[i] + 0.5 * h * k1[i];
    Derivatives<Loop>(tmp_.data(), k2_.data(), held);
    for (std::size_t i = 0; i < n; ++i) tmp_[i] = x[i] + 0.5 * h * k2_[i];
    Derivatives<Loop>(tmp_.data(), k3_.data(), held);
    for (std::size_t i = 0; i < n; ++i) tmp_[i] = x[i] + h * k3_[i];
    Derivatives<Loop>(tmp_.data(), k4_.data(), held);
    for (std::size_t i = 0; i < n; ++i) {
      x[i] += (h / 6.0) * (k1[i] + 2.0 * (k2_[i] + k3_[i]) + k4_[i]);
    }
  }

  /// MetricSink::OnSample on the components the metric reads (z_L, z_F, the follower's rotors).
  void Sample(std::size_t k, std::size_t outputs, const B* z, double output_step, bool effort,
              Metric& m) const {
    const B err = z[0] - z[1];
    const B abs_err = xsimd::abs(err);
    if (k > 0) {
      m.peak = xsimd::select(m.peak < abs_err, abs_err, m.peak);
      m.max = xsimd::select(m.max < err, err, m.max);
      m.min = xsimd::select(err < m.min, err, m.min);
      m.sum_squares += err * err;
      m.iae += 0.5 * (m.previous_abs + abs_err) * output_step;
      if (4 * k > 3 * outputs) {
        m.last_quarter = xsimd::select(m.last_quarter < abs_err, abs_err, m.last_quarter);
      } else if (2 * k > outputs) {
        m.third_quarter = xsimd::select(m.third_quarter < abs_err, abs_err, m.third_quarter);
      }
      if (effort) {
        for (std::size_t i = 0; i < 4; ++i) {
          const B d = (z[2 + i] - m.previous_rotor[i]) / output_step;
          m.effort_squares += d * d;
        }
      }
    }
    m.previous_abs = abs_err;
    m.final = err;
    if (effort) {
      for (std::size_t i = 0; i < 4; ++i) m.previous_rotor[i] = z[2 + i];
    }
  }

  /// The lanes of x that MetricSink::DivergenceReason would reject (non-finite, an attitude or a
  /// position beyond its limit, the coupling's own rules).
  template <class Loop>
  Mask Diverged(const B* x) const {
    namespace vs = vehicle_state;
    Mask bad(false);
    for (std::size_t i = 0; i < Loop::kSize; ++i) bad = bad || ((x[i] - x[i]) != B(0.0));
    for (std::size_t vehicle : {Loop::kLeader, Loop::kFollower}) {
      for (std::size_t i = 0; i < 2; ++i) {
        bad = bad || (xsimd::abs(x[vehicle + vs::kEuler + i]) >= packed_.divergence_angle);
      }
      for (std::size_t i = 0; i < 3; ++i) {
        bad = bad || (xsimd::abs(x[vehicle + vs::kPos + i]) > packed_.divergence_half_width);
      }
    }
    if constexpr (Loop::kSensor > Loop::kCoupling) {  // the coupling has states and rules
      alignas(64) double lanes[Loop::kSize][W];
      for (std::size_t i = 0; i < Loop::kSize; ++i) x[i].store_aligned(lanes[i]);
      alignas(64) double flag[W];
      xsimd::select(bad, B(1.0), B(0.0)).store_aligned(flag);
      std::array<double, Loop::kSize> one;
      for (std::size_t j = 0; j < W; ++j) {
        for (std::size_t i = 0; i < Loop::kSize; ++i) one[i] = lanes[i][j];
        if (CouplingDivergence(*lanes_[j], one)) flag[j] = 1.0;
      }
      bad = B::load_aligned(flag) != B(0.0);
    }
    return bad;
  }

  /// The lanes whose rotor command of either vehicle sits at its floor or at rotor_max at state x
  /// with derivative dx: RotorSaturated's test, lane by lane.
  template <class Loop>
  Mask Saturated(const B* x, const B* dx) const {
    const B tolerance(1e-6);
    Mask saturated(false);
    // The blocks' offsets as values: a reference to the static members would emit them as data
    // this kernel shares with the rest of the program.
    constexpr std::size_t leader = Loop::kLeader, follower = Loop::kFollower;
    for (const auto& [vehicle, block] :
         {std::pair{&packed_.leader, leader}, std::pair{&packed_.follower, follower}}) {
      const B floor = vehicle->rotor_limits ? vehicle->rotor_min : B(0.0);
      for (std::size_t i = 0; i < 4; ++i) {
        const std::size_t k = block + vehicle_state::kRotor + i;
        const B command = x[k] + dx[k] / vehicle->rotor_rate;
        saturated = saturated || (command <= floor + tolerance);
        if (vehicle->rotor_limits) {
          saturated = saturated || (command >= vehicle->rotor_max - tolerance);
        }
      }
    }
    return saturated;
  }

  /// Marks the newly diverged lanes (and those of `also`), holds them at their initial state;
  /// false when no real lane is left.
  template <class Loop>
  bool Check(B* x, std::size_t n, std::span<bool> rerun, Mask& dead, Mask also = Mask(false)) {
    const Mask bad = (Diverged<Loop>(x) || also) && !dead;
    if (xsimd::any(bad)) {
      alignas(64) double flag[W];
      xsimd::select(bad, B(1.0), B(0.0)).store_aligned(flag);
      for (std::size_t j = 0; j < n; ++j) rerun[j] = rerun[j] || flag[j] != 0.0;
      dead = dead || bad;
    }
    if (xsimd::any(dead)) {
      for (std::size_t i = 0; i < Loop::kSize; ++i) x[i] = xsimd::select(dead, x_init_[i], x[i]);
      for (std::size_t j = 0; j < n; ++j) {
        if (!rerun[j]) return true;
      }
      return false;
    }
    return true;
  }

  template <class Loop>
  void Integrate(std::size_t n, const SimulationParams& numerics, std::span<RunResult> results,
                 std::span<bool> rerun, StopToken stop) {
    constexpr std::size_t size = Loop::kSize;
    static_assert(size <= kMaxStateSize);
    static_assert(W <= 64, "SimulateEach marks at most 64 lanes");
    std::fill(rerun.begin(), rerun.end(), false);
    B* x = x_.data();
    {
      alignas(64) double lanes[size][W];
      std::array<double, size> one;
      for (std::size_t j = 0; j < W; ++j) {
        InitialState(*lanes_[j], one);
        for (std::size_t i = 0; i < size; ++i) lanes[i][j] = one[i];
      }
      for (std::size_t i = 0; i < size; ++i) x[i] = x_init_[i] = B::load_aligned(lanes[i]);
    }
    const bool held = packed_.disturbance.held;
    const bool effort = packed_.track_effort;
    const std::size_t components[6] = {packed_.layout->leader_height(),
                                       packed_.layout->follower_height(),
                                       packed_.layout->follower() + vehicle_state::kRotor,
                                       packed_.layout->follower() + vehicle_state::kRotor + 1,
                                       packed_.layout->follower() + vehicle_state::kRotor + 2,
                                       packed_.layout->follower() + vehicle_state::kRotor + 3};
    const std::size_t wanted = effort ? 6 : 2;
    const double output_step = numerics.output_step;
    const auto outputs = static_cast<std::size_t>(std::llround(numerics.horizon / output_step));
    Metric metric;
    Mask dead(false);
    B z[6];
    const auto gather = [&](const B* state) {
      for (std::size_t c = 0; c < wanted; ++c) z[c] = state[components[c]];
    };
    if (!Check<Loop>(x, n, rerun, dead)) return;
    if (held) {
      for (std::size_t j = 0; j < W; ++j) noise_[j].Reset(lanes_[j]->disturbance);
    }
    gather(x);
    Sample(0, outputs, z, output_step, effort, metric);
    if (held) {
      for (std::size_t j = 0; j < W; ++j) noise_[j].Advance(0);
      PackInputs();
    }
    IntegratorStats stats;
    if (numerics.integrator == IntegratorKind::kRk4Dense) {
      const auto steps =
          static_cast<std::size_t>(std::llround(numerics.horizon / numerics.dense_step));
      const double h = numerics.horizon / static_cast<double>(steps);
      B* f1 = k1_.data();
      Derivatives<Loop>(x, f1, false);
      ++stats.rhs_evals;
      std::size_t k = 1;
      for (std::size_t step = 0; step < steps; ++step) {
        if (stop.stop_requested()) return Stopped(n, results, rerun);
        const double t0 = static_cast<double>(step) * h;
        std::copy(x, x + size, x0_.data());
        std::copy(f1, f1 + size, f0_.data());
        Advance<Loop>(x, f1, h, false);
        ++stats.steps;
        stats.rhs_evals += 3;
        if (!Check<Loop>(x, n, rerun, dead)) return;
        Derivatives<Loop>(x, f1, false);
        ++stats.rhs_evals;
        // A saturated rotor command: the scalar run takes it to the reference (SimulateResolved).
        if (const Mask saturated = Saturated<Loop>(x, f1) && !dead; xsimd::any(saturated)) {
          if (!Check<Loop>(x, n, rerun, dead, saturated)) return;
          Derivatives<Loop>(x, f1, false);  // the held lanes' own, as after any other check
        }
        // HermiteSamples (integrators.hpp), on the wanted components.
        ForEachSample(t0, h, step + 1 == steps, output_step, outputs, k,
                      [&](std::size_t j, double, double s) {
                        const HermiteBasis b(s);
                        for (std::size_t c = 0; c < wanted; ++c) {
                          const std::size_t i = components[c];
                          z[c] = b.h00 * x0_[i] + b.h10 * h * f0_[i] + b.h01 * x[i] +
                                 b.h11 * h * f1[i];
                        }
                        Sample(j, outputs, z, output_step, effort, metric);
                        return true;
                      });
      }
    } else {  // kRk4: substeps of rk4_step per output interval, sampled at its end
      const auto substeps = static_cast<long>(std::llround(output_step / numerics.rk4_step));
      const double h = output_step / static_cast<double>(substeps);
      for (std::size_t k = 1; k <= outputs; ++k) {
        if (stop.stop_requested()) return Stopped(n, results, rerun);
        for (long j = 0; j < substeps; ++j) {
          Derivatives<Loop>(x, k1_.data(), held);
          Advance<Loop>(x, k1_.data(), h, held);
        }
        stats.steps += substeps;
        stats.rhs_evals += 4 * substeps;
        if (!Check<Loop>(x, n, rerun, dead)) return;
        gather(x);
        Sample(k, outputs, z, output_step, effort, metric);
        if (held) {
          for (std::size_t j = 0; j < W; ++j) noise_[j].Advance(k);
          PackInputs();
        }
      }
    }
    // docs/model.md §12: a stalled leader, judged on each lane's horizon state like the scalar
    // run's, is left to the scalar run to report.
    {
      alignas(64) double lanes[size][W];
      for (std::size_t i = 0; i < size; ++i) x[i].store_aligned(lanes[i]);
      std::array<double, size> one;
      for (std::size_t j = 0; j < n; ++j) {
        if (rerun[j]) continue;
        for (std::size_t i = 0; i < size; ++i) one[i] = lanes[i][j];
        rerun[j] = LeaderStalled(*lanes_[j], one);
      }
    }
    Finish(n, numerics, outputs, stats, metric, results, rerun);
  }

  void Stopped(std::size_t n, std::span<RunResult> results, std::span<bool> rerun) const {
    constexpr double nan = std::numeric_limits<double>::quiet_NaN();
    for (std::size_t j = 0; j < n; ++j) {
      results[j] = RunResult{};
      results[j].status = RunStatus::kStopped;
      results[j].reason = "stopped on request";
      results[j].metrics = Metrics{nan, nan, nan, nan, nan, nan};
      rerun[j] = false;
    }
  }

  void Finish(std::size_t n, const SimulationParams& numerics, std::size_t outputs,
              const IntegratorStats& stats, const Metric& m, std::span<RunResult> results,
              std::span<const bool> rerun) const {
    alignas(64) double peak[W], max[W], min[W], squares[W], iae[W], final[W], effort[W];
    alignas(64) double third[W], last[W];
    m.peak.store_aligned(peak), m.max.store_aligned(max), m.min.store_aligned(min);
    m.sum_squares.store_aligned(squares), m.iae.store_aligned(iae);
    m.final.store_aligned(final), m.effort_squares.store_aligned(effort);
    m.third_quarter.store_aligned(third), m.last_quarter.store_aligned(last);
    const auto count = static_cast<double>(outputs);
    for (std::size_t j = 0; j < n; ++j) {
      if (rerun[j]) continue;
      RunResult& r = results[j];
      r = RunResult{};
      r.status = RunStatus::kOk;
      r.stats = stats;
      r.samples = outputs + 1;
      r.end_time = static_cast<double>(outputs) * numerics.output_step;
      Metrics& out = r.metrics;
      out.peak_abs = peak[j], out.max = max[j], out.min = min[j];
      out.rms =
          outputs > 0 ? std::sqrt(squares[j] / count) : std::numeric_limits<double>::quiet_NaN();
      out.iae = iae[j];
      out.final_value = final[j];
      if (packed_.track_effort && outputs > 0) out.effort = std::sqrt(effort[j] / (4 * count));
      if (outputs >= 8) {  // MetricSink::metrics()
        out.tail_peak = last[j];
        if (third[j] > 0.0) out.growth = last[j] / third[j];
      }
      r.step = numerics.integrator == IntegratorKind::kRk4Dense ? numerics.dense_step
                                                                : numerics.rk4_step;
    }
  }

  std::array<const Model*, W> lanes_{};
  ModelT<B> packed_;
  DisturbanceInputsT<B> inputs_;
  std::array<DisturbanceGenerator, W> noise_;
  alignas(64) std::array<B, kMaxStateSize> x_{}, x_init_{}, x0_{}, f0_{}, k1_{}, k2_{}, k3_{},
      k4_{}, tmp_{};
};

}  // namespace tandemtune::batch_detail
