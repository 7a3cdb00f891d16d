// The lock-step kernel of batch.hpp, for one xsimd architecture. Included only by the files
// batch_<isa>.cpp, each compiled for its instruction set; everything here depends on the batch
// type, so nothing compiled for one instruction set is shared with code compiled for another.
//
// It runs, lane by lane, what the scalar path runs: the one RK4 step and the one metric
// accumulator of run_steps.hpp, the same Hermite weights, in the same order, so each lane's bits
// are the scalar run's. A lane that leaves the valid region is only marked:
// Simulate reruns it alone (with its step halving and its reason); until the batch ends the lane
// is held at its initial state so that it costs nothing and disturbs nothing.
#pragma once

#include <algorithm>
#include <array>
#include <cmath>
#include <cstring>
#include <limits>

#include "tandemtune/core/batch.hpp"
#include "tandemtune/core/closed_loop.hpp"
#include "tandemtune/core/composition.hpp"
#include "tandemtune/core/disturbance.hpp"
#include "tandemtune/core/internal/integrators.hpp"
#include "tandemtune/core/internal/run_steps.hpp"
#include "tandemtune/core/part_lists.hpp"

namespace tandemtune::batch_detail {

template <class Arch>
class Kernel final : public BatchKernel {
 public:
  using B = xsimd::batch<double, Arch>;
  using Mask = xsimd::batch_bool<double, Arch>;
  static constexpr std::size_t W = B::size;

  std::size_t width() const override { return W; }
  const char* instruction_set() const override { return Arch::name(); }

  bool Supports(const Composition& c) const override {
    if (c.builtin != Composition::kNotBuiltin) return true;
    return std::is_same_v<Arch, xsimd::sse2> && c.batch_baseline != nullptr;
  }

  void Run(std::span<const Model* const> models, const SimulationParams& numerics,
           std::span<RunResult> results, std::span<bool> rerun, StopToken stop) override {
    const std::size_t n = models.size();
    for (std::size_t j = 0; j < W; ++j) lanes_[j] = models[std::min(j, n - 1)];  // pad
    Pack();
    const Composition& c = *models[0]->composition;
    const bool builtin = dynamics::WithLibraryLoop(c.builtin, [&](auto loop) {
      Integrate<decltype(loop)>(n, numerics, results, rerun, stop);
    });
    if (!builtin && c.batch_baseline != nullptr)
      c.batch_baseline(*this, n, numerics, results, rerun, stop);
  }

  /// The entry of a composition registered outside the library (compose.hpp): this kernel's
  /// Integrate of Loop, for the composition's batch_baseline.
  template <class Loop>
  static void RunLoop(BatchKernel& kernel, std::size_t n, const SimulationParams& numerics,
                      std::span<RunResult> results, std::span<bool> rerun, const StopToken& stop) {
    static_cast<Kernel&>(kernel).template Integrate<Loop>(n, numerics, results, rerun, stop);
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
    CopyStructure(*lanes_[0], packed_);
    for (std::size_t j = 0; j < W; ++j) {
      ForEachParameter(*lanes_[j], packed_,
                       [j](const double& from, B& to) { to = Lane(to, j, from); });
    }
  }

  /// The lanes' held inputs over interval k, as the disturbances declare them
  /// (disturbance_parts.hpp): read from the lane's record, or from its live generator.
  void PackInputs(std::size_t k) {
    constexpr std::size_t size = DisturbanceInputs::kSize;
    if (shared_record_) {  // every lane lane 0's record: its slots broadcast, the rest stay +0
      const HeldNoiseRecord* r = record_[0];
      const double* values = r->values + k * r->active;
      for (std::size_t a = 0; a < r->active; ++a) inputs_.values[r->slots[a]] = B(values[a]);
      return;
    }
    alignas(64) double v[size][W];
    for (std::size_t j = 0; j < W; ++j) {
      const std::size_t from = noise_of_[j];
      if (const HeldNoiseRecord* r = record_[from]; r != nullptr) {
        for (std::size_t i = 0; i < size; ++i) v[i][j] = 0.0;
        const double* values = r->values + k * r->active;
        for (std::size_t a = 0; a < r->active; ++a) v[r->slots[a]][j] = values[a];
        continue;
      }
      const DisturbanceInputs& in = noise_[from].inputs();
      for (std::size_t i = 0; i < size; ++i) v[i][j] = in.values[i];
    }
    for (std::size_t i = 0; i < size; ++i) inputs_.values[i] = B::load_aligned(v[i]);
  }

  /// Each sequence drawn live to interval k.
  void AdvanceNoise(std::size_t k) {
    for (std::size_t j = 0; j < W; ++j) {
      if (noise_of_[j] == j && record_[j] == nullptr) noise_[j].Advance(k);
    }
  }

  using Metric = ErrorAccumulator<B>;

  template <class Loop>
  void Derivatives(const B* x, B* dx, bool held) const {
    Loop::Derivatives(packed_, x, dx, held ? &inputs_ : nullptr);
  }

  template <class Loop>
  void Advance(B* x, const B* k1, double h, bool held) {
    Rk4Step([&](const B* at, B* dx) { Derivatives<Loop>(at, dx, held); }, x, k1, k2_.data(),
            k3_.data(), k4_.data(), tmp_.data(), Loop::kSize, h);
  }

  /// The lanes of x that StateDeparture (integrators.hpp) would reject (non-finite, an attitude or
  /// a position beyond its limit, the coupling's own rules).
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

  /// Where a fixed-step run stands when it is checked after its sample k − 1 was delivered: what
  /// its scalar run's result holds if it departs there.
  struct Departing {
    std::size_t k;
    double end_time;
    IntegratorStats stats;
    double step;
    std::span<RunResult> results;
  };

  /// Marks the newly diverged lanes (and those of `also`), holds them at their initial state;
  /// false when no real lane is left. With `departing`, a newly diverged lane gets its scalar
  /// run's result instead (the same state, so the same reason, StateDeparture); SimulateEach makes
  /// the step-doubling check.
  template <class Loop>
  bool Check(B* x, std::size_t n, std::span<bool> rerun, Mask& dead, Mask also = Mask(false),
             const Departing* departing = nullptr) {
    const Mask bad = (Diverged<Loop>(x) || also) && !dead;
    if (xsimd::any(bad)) {
      alignas(64) double flag[W];
      xsimd::select(bad, B(1.0), B(0.0)).store_aligned(flag);
      alignas(64) double lanes[Loop::kSize][W];
      if (departing != nullptr) {
        for (std::size_t i = 0; i < Loop::kSize; ++i) x[i].store_aligned(lanes[i]);
      }
      std::array<double, Loop::kSize> one;
      for (std::size_t j = 0; j < n; ++j) {
        if (flag[j] == 0.0) continue;
        if (departing != nullptr) {
          for (std::size_t i = 0; i < Loop::kSize; ++i) one[i] = lanes[i][j];
          if (Depart(j, one, *departing)) continue;
        }
        rerun[j] = true;
      }
      dead = dead || bad;
    }
    if (xsimd::any(dead)) {
      for (std::size_t i = 0; i < Loop::kSize; ++i) x[i] = xsimd::select(dead, x_init_[i], x[i]);
      for (std::size_t j = 0; j < n; ++j) {
        if (!rerun[j] && !departed_[j]) return true;
      }
      return false;
    }
    return true;
  }

  /// Lane j's result as its scalar run's where it departs at `at` in `state`; false (to be rerun)
  /// where the scalar test finds no reason.
  bool Depart(std::size_t j, std::span<const double> state, const Departing& at) {
    const Departure why = StateDeparture(*lanes_[j], state);
    if (!why) return false;
    RunResult& r = at.results[j];
    r = RunResult{};
    r.status = why.status;
    r.reason = why.reason;
    r.samples = at.k;
    r.end_time = at.end_time;
    constexpr double nan = std::numeric_limits<double>::quiet_NaN();
    r.metrics = Metrics{nan, nan, nan, nan, nan, nan};
    r.stats = at.stats;
    r.step = at.step;
    departed_[j] = true;
    return true;
  }

  /// With tuning.tilt_weight > 0: each real lane's largest |tilt| so far, taken with the sink's
  /// test (MetricSink::OnSample) on the lane's whole sample, lanes[i][j] (component i, lane j).
  template <std::size_t size>
  void TrackTilt(const double (&lanes)[size][W], std::size_t n) {
    std::array<double, size> one;
    for (std::size_t j = 0; j < n; ++j) {
      for (std::size_t i = 0; i < size; ++i) one[i] = lanes[i][j];
      const double tilt = std::fabs(BeamTilt(*lanes_[j], one));
      tilt_[j] = tilt_[j] < tilt ? tilt : tilt_[j];  // std::max(tilt_, tilt), as the sink
    }
  }

  /// TrackTilt on a state of the batch.
  template <std::size_t size>
  void TrackTilt(const B* x, std::size_t n) {
    alignas(64) double lanes[size][W];
    for (std::size_t i = 0; i < size; ++i) x[i].store_aligned(lanes[i]);
    TrackTilt<size>(lanes, n);
  }

  template <class Loop>
  void Integrate(std::size_t n, const SimulationParams& numerics, std::span<RunResult> results,
                 std::span<bool> rerun, StopToken stop) {
    constexpr std::size_t size = Loop::kSize;
    static_assert(size <= kMaxStateSize);
    static_assert(W <= 64, "SimulateEach marks at most 64 lanes");
    std::fill(rerun.begin(), rerun.end(), false);
    for (bool& d : departed_) d = false;  // no std::array member: nothing shared (batch_test.cpp)
    for (double& t : tilt_) t = 0.0;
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
    const bool tilt = packed_.track_tilt;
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
    if (held) {  // a lane whose noise an earlier lane draws reads that lane's
      for (std::size_t j = 0; j < W; ++j) {
        noise_of_[j] = j;
        for (std::size_t i = 0; i < j; ++i) {
          if (SameHeldNoise(lanes_[i]->disturbance, lanes_[j]->disturbance)) {
            noise_of_[j] = i;
            break;
          }
        }
        if (noise_of_[j] != j) continue;
        // The sequence replayed where this workspace has recorded it (or records it now).
        record_[j] = records_.Find(lanes_[j]->disturbance, outputs + 1);
        if (record_[j] == nullptr) noise_[j].Reset(lanes_[j]->disturbance);
      }
      shared_record_ = record_[0] != nullptr;
      for (std::size_t j = 0; j < W; ++j) shared_record_ = shared_record_ && noise_of_[j] == 0;
      if (shared_record_) {
        for (std::size_t i = 0; i < DisturbanceInputs::kSize; ++i) inputs_.values[i] = B(0.0);
      }
    }
    gather(x);
    metric.Add(0, outputs, z, output_step, effort);
    if (tilt) TrackTilt<size>(x, n);
    if (held) {
      AdvanceNoise(0);
      PackInputs(0);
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
        // The tilt reads the whole sample, as the scalar sink's (SampleComponents is empty then).
        ForEachSample(t0, h, step + 1 == steps, output_step, outputs, k,
                      [&](std::size_t j, double, double s) {
                        const HermiteBasis b(s);
                        const auto interpolate = [&](std::size_t i) {
                          return b.h00 * x0_[i] + b.h10 * h * f0_[i] + b.h01 * x[i] +
                                 b.h11 * h * f1[i];
                        };
                        for (std::size_t c = 0; c < wanted; ++c) z[c] = interpolate(components[c]);
                        metric.Add(j, outputs, z, output_step, effort);
                        if (tilt) {
                          alignas(64) double lanes[size][W];
                          for (std::size_t i = 0; i < size; ++i) {
                            interpolate(i).store_aligned(lanes[i]);
                          }
                          TrackTilt<size>(lanes, n);
                        }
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
        const Departing departing{k, static_cast<double>(k - 1) * output_step, stats,
                                  numerics.rk4_step, results};
        if (!Check<Loop>(x, n, rerun, dead, Mask(false), &departing)) return;
        gather(x);
        metric.Add(k, outputs, z, output_step, effort);
        if (tilt) TrackTilt<size>(x, n);
        if (held) {
          AdvanceNoise(k);
          PackInputs(k);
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
        if (rerun[j] || departed_[j]) continue;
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
    for (std::size_t j = 0; j < n; ++j) {
      if (rerun[j] || departed_[j]) continue;
      ErrorAccumulator<double> one;  // lane j's accumulator
      ForEachValue(m, one, [j](const B& from, double& to) {
        alignas(64) double lanes[W];
        from.store_aligned(lanes);
        to = lanes[j];
      });
      RunResult& r = results[j];
      r = RunResult{};
      r.status = RunStatus::kOk;
      r.stats = stats;
      r.samples = outputs + 1;
      r.end_time = static_cast<double>(outputs) * numerics.output_step;
      r.metrics = ToMetrics(one, packed_.track_effort, outputs);
      if (packed_.track_tilt) r.metrics.tilt = tilt_[j];
      r.step = numerics.integrator == IntegratorKind::kRk4Dense ? numerics.dense_step
                                                                : numerics.rk4_step;
    }
  }

  std::array<const Model*, W> lanes_{};
  ModelT<B> packed_;
  DisturbanceInputsT<B> inputs_;
  std::array<DisturbanceGenerator, W> noise_;
  std::array<std::size_t, W> noise_of_{};  ///< the lane whose generator draws lane j's noise
  std::array<const HeldNoiseRecord*, W> record_{};  ///< lane j's recorded sequence, or nullptr
  std::array<bool, W> departed_{};                  ///< lane j departed and has its result (Depart)
  std::array<double, W> tilt_{};  ///< lane j's largest |tilt| over its samples (TrackTilt) [rad]
  bool shared_record_ = false;    ///< every lane reads lane 0's record (PackInputs)
  HeldNoiseRecords records_;
  alignas(64) std::array<B, kMaxStateSize> x_{}, x_init_{}, x0_{}, f0_{}, k1_{}, k2_{}, k3_{},
      k4_{}, tmp_{};
};

}  // namespace tandemtune::batch_detail

namespace tandemtune {

/// The baseline (SSE2) kernel's entry for a loop registered outside the library:
/// RegisterFollowerLaw<Law, BaselineBatch>() (compose.hpp) lets that kernel run its lanes. Only
/// for x86-64, where SSE2 is every CPU's and needs no flags of its own.
template <class Loop>
struct BaselineBatch {
  static constexpr BatchLoopFn kEntry = &batch_detail::Kernel<xsimd::sse2>::template RunLoop<Loop>;
};

}  // namespace tandemtune
