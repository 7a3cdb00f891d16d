// Which integrator and which step a run uses (docs/performance.md, "The verdict guard", "The stiff
// path"): `auto` resolved, the user's fixed step checked, the reference and the stiff path's BDF,
// and whether a run can be a lane of a batch. Every caller asks here (run_numerics.cpp); nothing
// else decides.
#pragma once

#include <span>
#include <string_view>

#include "tandemtune/core/scenario.hpp"

namespace tandemtune {

template <class P>
struct ModelT;
using Model = ModelT<double>;

/// The numerics a run actually uses: `auto` resolved for the coupling (rk4_dense for paper; for
/// physical, CVODE BDF at stiff_rtol, stiff_atol and stiff_max_order with the Jacobian of
/// cvode_jacobian), the linear solver's auto resolved for the Jacobian, and on the physical
/// coupling RK4 at stiff_rk4_step. Every other field as given.
/// With `rotor_limits` (RotorBounds), auto on the paper coupling is rk4 at rk4_step:
/// saturated commands put kinks in the right-hand side that rk4_dense's 30 ms steps do not
/// resolve (docs/robust.md has the measurement).
/// With `held_noise` (HasHeldNoise), auto is rk4 on both couplings: the noise changes at every
/// output sample, and only a fixed step that lands on the samples integrates it as held
/// (docs/model.md §11).
SimulationParams ResolveIntegrator(const SimulationParams& numerics, bool rotor_limits = false,
                                   bool held_noise = false);
/// The same with the flags the scenario implies.
SimulationParams ResolveIntegrator(const Scenario& scenario);

/// The numerics a run of `model` uses: ResolveIntegrator, and on the physical coupling with
/// `integrator: auto` and `stiff_method: explicit`, rk4_dense at h = T / ⌈T / min(dense_step,
/// stiff_step_factor / ρ)⌉ (the step count rounded up to a multiple of 16, so that the runs of
/// one mass share it and batch together), ρ = SpectralRadiusEstimate at the initial state, unless
/// stiff_step_factor / ρ < stiff_min_step (then BDF, as ResolveIntegrator has it).
SimulationParams ResolveRun(const Model& model, const SimulationParams& numerics);

/// The accurate reference every default verdict is checked against (docs/performance.md, "The
/// verdict guard"): CVODE BDF at rtol kReferenceRtol and atol kReferenceAtol, order 5, the exact
/// Jacobian; `integrator: auto` integrates a loop unstable at hover with it.
SimulationParams ReferenceNumerics(const Model& model, const SimulationParams& numerics);
inline constexpr double kReferenceRtol = 1e-9, kReferenceAtol = 1e-11;

/// Whether a run with these numerics (resolved: ResolveRun) can be a lane of a batch: a fixed-step
/// RK4 (rk4 or rk4_dense), with held noise only on rk4 (the step that lands on the hold). Others
/// run alone.
bool Batchable(const Model& model, const SimulationParams& resolved);

/// CVODE BDF at the stiff path's tolerances (stiff_rtol, stiff_atol, stiff_max_order), the rest
/// as `numerics` says.
SimulationParams StiffNumerics(const SimulationParams& numerics, bool rotor_limits);

/// The integrators' scenario names, in the order of IntegratorKind.
std::span<const std::string_view> IntegratorNames();

/// The member of SimulationParams that holds a fixed-step integrator's step (rk4_step for rk4,
/// dense_step for rk4_dense and dp5), or nullptr for an adaptive one.
double* FixedStep(SimulationParams& numerics);

}  // namespace tandemtune
