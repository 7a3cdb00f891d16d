// The one place that decides a run's numerics (run_numerics.hpp): `auto` resolved, the verdict
// guard's step, the reference and the stiff path's BDF, batchability.
#include "tandemtune/core/run_numerics.hpp"

#include <array>
#include <cmath>
#include <memory>
#include <span>
#include <string_view>

#include "tandemtune/core/composition.hpp"
#include "tandemtune/core/internal/integrators.hpp"
#include "tandemtune/core/model.hpp"
#include "tandemtune/core/simulator.hpp"
#include "tandemtune/core/spectrum.hpp"

namespace tandemtune {

SimulationParams ResolveIntegrator(const Scenario& s) {
  return ResolveIntegrator(s.simulation, RotorBounds(s).on, HasHeldInputs(s));
}

SimulationParams ResolveIntegrator(const SimulationParams& numerics, bool rotor_limits,
                                   bool held_noise) {
  SimulationParams r = numerics;
  if (IsStiff(r.coupling)) r.rk4_step = r.stiff_rk4_step;
  if (r.cvode_linear_solver == LinearSolverKind::kAuto) {
    r.cvode_linear_solver = r.cvode_jacobian == JacobianKind::kAutodiff ? LinearSolverKind::kSparse
                                                                        : LinearSolverKind::kDense;
  }
  if (r.integrator != IntegratorKind::kAuto) return r;
  if (held_noise) {
    r.integrator = IntegratorKind::kRk4;
  } else if (IsStiff(r.coupling)) {
    r.integrator = IntegratorKind::kCvode;
    r.cvode_method = CvodeMethod::kBdf;
    r.rtol = r.stiff_rtol;
    r.atol = r.stiff_atol;
    r.cvode_max_order = r.stiff_max_order;
  } else {
    r.integrator = rotor_limits ? IntegratorKind::kRk4 : IntegratorKind::kRk4Dense;
  }
  return r;
}

namespace {

// Every integrator (scenario.hpp's IntegratorKind, in its order): its scenario name, how a
// Workspace makes it, and the member holding its step if it has a fixed one. A new integrator is
// its enum value, its row here and its file.
struct IntegratorRow {
  IntegratorKind kind;
  std::string_view name;
  std::unique_ptr<Workspace::Integrator> (*make)();
  double SimulationParams::*fixed_step;
};
const IntegratorRow kIntegrators[] = {
    {IntegratorKind::kRk4, "rk4", &MakeRk4Integrator, &SimulationParams::rk4_step},
    {IntegratorKind::kCvode, "cvode", &MakeCvodeIntegrator, nullptr},
    {IntegratorKind::kRk4Dense, "rk4_dense", &MakeRk4DenseIntegrator,
     &SimulationParams::dense_step},
    // auto is resolved before any run (ResolveRun); it makes nothing.
    {IntegratorKind::kAuto, "auto", nullptr, nullptr},
    {IntegratorKind::kDp5, "dp5", [] { return MakeDp5Integrator(false); },
     &SimulationParams::dense_step},
    {IntegratorKind::kDopri5, "dopri5", [] { return MakeDp5Integrator(true); }, nullptr},
    {IntegratorKind::kDirk, "dirk", &MakeArkodeIntegrator, nullptr},
};
constexpr std::size_t kIntegratorCount = std::size(kIntegrators);
static_assert(kIntegratorCount == kIntegratorKinds);

const std::array<std::string_view, kIntegratorCount> kIntegratorNames = [] {
  std::array<std::string_view, kIntegratorCount> names{};
  for (std::size_t i = 0; i < kIntegratorCount; ++i) names[i] = kIntegrators[i].name;
  return names;
}();

const IntegratorRow& RowOf(IntegratorKind kind) {
  const auto i = static_cast<std::size_t>(kind);
  return kIntegrators[i < kIntegratorCount ? i : 0];
}

}  // namespace

std::span<const std::string_view> IntegratorNames() {
  return kIntegratorNames;
}

std::unique_ptr<Workspace::Integrator> MakeIntegrator(IntegratorKind kind) {
  const IntegratorRow& row = RowOf(kind);
  return row.make != nullptr ? row.make() : nullptr;
}

double* FixedStep(SimulationParams& numerics) {
  const IntegratorRow& row = RowOf(numerics.integrator);
  return row.fixed_step != nullptr ? &(numerics.*row.fixed_step) : nullptr;
}

namespace {

// CVODE BDF at the given tolerances and maximum order; the rest as `numerics` says.
SimulationParams Bdf(SimulationParams bdf, double rtol, double atol, int max_order) {
  bdf.integrator = IntegratorKind::kCvode;
  bdf.cvode_method = CvodeMethod::kBdf;
  bdf.rtol = rtol;
  bdf.atol = atol;
  bdf.cvode_max_order = max_order;
  return bdf;
}

}  // namespace

SimulationParams StiffNumerics(const SimulationParams& numerics, bool rotor_limits) {
  return ResolveIntegrator(
      Bdf(numerics, numerics.stiff_rtol, numerics.stiff_atol, numerics.stiff_max_order),
      rotor_limits, false);
}

namespace {

// The accurate reference: CVODE BDF at rtol 1e-9, atol 1e-11, the exact Jacobian
// (docs/performance.md, "The verdict guard").
SimulationParams ReferenceBdf(const SimulationParams& numerics, bool rotor_limits) {
  SimulationParams bdf = Bdf(numerics, kReferenceRtol, kReferenceAtol, 5);
  bdf.cvode_jacobian = JacobianKind::kAutodiff;
  bdf.cvode_linear_solver = LinearSolverKind::kAuto;
  return ResolveIntegrator(bdf, rotor_limits, false);
}

}  // namespace

SimulationParams ReferenceNumerics(const Model& model, const SimulationParams& numerics) {
  return ReferenceBdf(numerics, model.leader.rotor_limits);
}

SimulationParams ResolveRun(const Model& model, const SimulationParams& numerics) {
  const bool limits = model.leader.rotor_limits, held = model.disturbance.fixed_step;
  SimulationParams r = ResolveIntegrator(numerics, limits, held);
  if (numerics.integrator != IntegratorKind::kAuto) return r;  // the user's integrator stands
  // The verdict guard (docs/performance.md): the explicit step from the loop's modes at hover,
  // so that RK4's numerical damping hides no growth and makes none.
  const Spectrum spectrum = HoverSpectrum(model);
  if (!spectrum.trusted) return r;  // a non-finite Jacobian: the run says the rest
  if (HasGrowingMode(spectrum)) {
    // A loop unstable at hover: where its growth ends (a limit, saturated rotors, a tilt) is
    // sensitive to every error, so the reference integrates it; held noise keeps RK4 on the
    // samples, at an eighth of the guarded step.
    if (!held) return ReferenceBdf(numerics, limits);
    const double h =
        GuardedRk4Step(spectrum, r.rk4_step, numerics.horizon, numerics.stiff_step_factor) / 8.0;
    r.rk4_step = numerics.output_step / std::ceil(numerics.output_step / h);
    return r;
  }
  const bool explicit_stiff =
      r.integrator == IntegratorKind::kCvode && numerics.stiff_method == StiffMethod::kExplicit;
  if (r.integrator == IntegratorKind::kRk4) {  // held noise or rotor bounds: steps on the samples
    const double h =
        GuardedRk4Step(spectrum, r.rk4_step, numerics.horizon, numerics.stiff_step_factor);
    if (h == r.rk4_step) return r;
    if (!held && h < numerics.stiff_min_step) return StiffNumerics(numerics, limits);
    r.rk4_step = numerics.output_step / std::ceil(numerics.output_step / h);
    return r;
  }
  if (r.integrator != IntegratorKind::kRk4Dense && !explicit_stiff) return r;  // BDF asked for
  const double h =
      GuardedRk4Step(spectrum, numerics.dense_step, numerics.horizon, numerics.stiff_step_factor);
  if (r.integrator == IntegratorKind::kRk4Dense && h == numerics.dense_step) return r;
  if (h < numerics.stiff_min_step) return StiffNumerics(numerics, limits);
  // The step count rounded up to a multiple of 16, so that the runs of one mass share it and
  // batch together.
  constexpr double kMultiple = 16.0;
  const double steps = kMultiple * std::ceil(numerics.horizon / h / kMultiple);
  r.integrator = IntegratorKind::kRk4Dense;
  r.dense_step = numerics.horizon / steps;
  return r;
}

bool Batchable(const Model& model, const SimulationParams& resolved) {
  const bool fixed = resolved.integrator == IntegratorKind::kRk4Dense ||
                     resolved.integrator == IntegratorKind::kRk4;
  // A logged manoeuvre's held reference is the scalar sink's (metric_sink.hpp), not the kernels'.
  return fixed && model.layout != nullptr && !model.logged &&
         (!model.disturbance.held || resolved.integrator == IntegratorKind::kRk4);
}

}  // namespace tandemtune
