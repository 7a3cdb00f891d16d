// A composed closed loop as the rest of the library sees it (docs/design.md, "Compositions"): the
// names of its parts, its state layout, the properties asked of its parts, and the functions
// generated for it from ClosedLoop<...> (compose.hpp). A Model points at one; every function that
// depends on the composition calls through it, so nothing compares an enum of compositions.
#pragma once

#include <cstddef>
#include <span>
#include <string>
#include <string_view>
#include <utility>

#include "tandemtune/core/run_status.hpp"
#include "tandemtune/core/scenario.hpp"
#include "tandemtune/core/status.hpp"

namespace tandemtune {

template <class P>
struct ModelT;
using Model = ModelT<double>;
template <class P>
struct DisturbanceInputsT;
using DisturbanceInputs = DisturbanceInputsT<double>;
class StateLayout;
class BatchKernel;
struct SimulationParams;
struct RunResult;
class StopToken;

/// A batch kernel's integration of one composition (batch_kernel.hpp).
using BatchLoopFn = void (*)(BatchKernel& kernel, std::size_t lanes,
                             const SimulationParams& resolved, std::span<RunResult> results,
                             std::span<bool> rerun, const StopToken& stop);

struct Composition {
  static constexpr std::size_t kNotBuiltin = ~std::size_t{0};
  std::string_view coupling, sensor, law;  ///< the parts' scenario names
  /// Its index among the library's compositions (coupling × law of part_lists.hpp, which every
  /// instruction set's batch kernel dispatches), or kNotBuiltin.
  std::size_t builtin = kNotBuiltin;
  const StateLayout* layout = nullptr;
  bool has_beam = false;         ///< the coupling carries a beam of its own (docs/model.md §9)
  bool coupling_states = false;  ///< the coupling has states, and divergence rules for them
  void (*derivatives)(const Model&, const double* x, double* dx,
                      const DisturbanceInputs*) = nullptr;
  /// ∂f/∂x, column-major, and f(x), by forward-mode AD of the same template (ceres::Jet).
  void (*jacobian)(const Model&, const double* x, double* dx, double* jacobian) = nullptr;
  /// ∂f/∂x, ∂f/∂u, ∂y/∂x and ∂y/∂u of the linear analysis's inputs u and outputs y at x, u = 0
  /// (linear_ports.hpp; compose.hpp's LoopLinearization has the layout).
  void (*linearization)(const Model&, const double* x, double* a, double* b, double* c,
                        double* d) = nullptr;
  void (*initialize)(const Model&, double* x) = nullptr;
  void (*signals)(const Model&, const double* x, double* out) = nullptr;
  double (*tilt)(const Model&, const double* x) = nullptr;
  Departure (*divergence)(const Model&, const double* x) = nullptr;
  /// The baseline (SSE2) batch kernel's integration of this loop, for a composition registered
  /// outside the library (RegisterFollowerLaw); the library's own are dispatched by each
  /// instruction set's kernel itself.
  BatchLoopFn batch_baseline = nullptr;
};

/// The composition of a coupling and a follower law (with the sensor the coupling gives that law),
/// or nullptr where they do not compose (a law that needs the beam, on the paper coupling).
const Composition* FindComposition(Coupling coupling, FollowerLawKind law);

/// The scenario's names of the couplings and of the follower laws (the library's, then any
/// registered), in the order of their values.
std::span<const std::string_view> CouplingNames();
std::span<const std::string_view> FollowerLawNames();

/// Whether a coupling carries a beam of its own, and whether its modes are stiff (asked of the
/// part, parts.hpp's CouplingPart).
bool HasBeam(Coupling coupling);
bool IsStiff(Coupling coupling);

/// Ok where the coupling and the law compose; otherwise invalid with the scenario's one-line
/// message ("follower.law: far_end needs simulation.coupling = physical (…)").
Status CompositionProblem(Coupling coupling, FollowerLawKind law);

/// One setting a registered part declares (its kSettings, compose.hpp): the last part of its
/// scenario key, its unit, its meaning, its valid range [lower, upper] (open where the flags say)
/// and its default.
struct PartSetting {
  std::string_view name, unit, description;
  double lower = 0.0, upper = 0.0;
  bool lower_open = false, upper_open = false;
  double default_value = 0.0;
};

/// Keeps `text` for the program's life (a registered setting's key) and returns a view of it.
std::string_view KeepText(std::string text);

/// Adds a follower law: its name, why it needs a beam ("" if it does not) and its composition with
/// every coupling (nullptr where it does not compose); returns its value. Throws
/// std::logic_error for a name already taken or beyond the registry's capacity (16 laws). Called
/// by RegisterFollowerLaw (compose.hpp).
FollowerLawKind AddFollowerLaw(std::string_view name, std::string_view why_beam,
                               std::span<const Composition* const> by_coupling);

/// Gives the law's own settings a range of PartSettings slots with their defaults; returns the
/// first. Throws std::logic_error beyond LawSettingsT's 8 or PartSettings::kCapacity in all.
std::size_t AddLawSettings(FollowerLawKind law, std::span<const PartSetting> settings);

/// The slots of a law's own settings in PartSettings: {first, count} ({0, 0} for the library's).
std::pair<std::size_t, std::size_t> LawSettingSlots(FollowerLawKind law);

}  // namespace tandemtune
