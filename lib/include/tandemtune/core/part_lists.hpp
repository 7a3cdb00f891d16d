// The library's parts, one list per kind (docs/design.md, "Where a newcomer adds …"): the
// compositions, the scenario's choice names and the instruction sets' batch kernels are generated
// from these lists. A part's place in its list is its value in the scenario (the enums Coupling
// and FollowerLawKind of scenario.hpp name the library's own; composition.cpp checks they agree).
// The disturbances' list is in disturbance_parts.hpp, beside the held inputs it lays out.
#pragma once

#include <cstddef>
#include <type_traits>

#include "tandemtune/core/beam.hpp"
#include "tandemtune/core/closed_loop.hpp"
#include "tandemtune/core/coupling.hpp"
#include "tandemtune/core/follower_law.hpp"
#include "tandemtune/core/leader_law.hpp"
#include "tandemtune/core/parts.hpp"

namespace tandemtune::dynamics {

using Couplings = PartList<PaperCoupling, PhysicalCoupling>;
using FollowerLaws =
    PartList<AdmittanceLaw, FarEndLaw, PositionLaw, FarEndIntegralLaw, ForceWashoutLaw>;

static_assert(CouplingPart<PaperCoupling> && CouplingPart<PhysicalCoupling>);
static_assert(SensorPart<ForceImuSensor> && SensorPart<GripSensor> && SensorPart<FarEndGripSensor>);
static_assert(FollowerLawPart<AdmittanceLaw> && FollowerLawPart<FarEndLaw> &&
              FollowerLawPart<PositionLaw> && FollowerLawPart<FarEndIntegralLaw>);
static_assert(LeaderLawPart<LeaderLaw>);

/// WithLibraryLoop: calls f(Loop{}) for the library's composition of index `index`
/// (Composition::builtin: coupling index × laws + law index) and returns true, or returns false. A
/// chain of compares the compiler turns into a switch: the hot paths (EvaluateDerivatives, each
/// batch kernel) call the loop's right-hand side directly, inlined, and only a composition
/// registered outside the library goes through its function pointers.
template <class F, class... Cs, class... Ls>
bool WithLoopOf(std::size_t index, F&& f, PartList<Cs...>, PartList<Ls...> laws) {
  bool found = false;
  std::size_t c = 0;
  const auto per_coupling = [&](auto coupling) {
    using C = std::remove_cvref_t<decltype(coupling)>;
    std::size_t l = 0;
    ForEachPart(laws, [&](auto law) {
      using L = std::remove_cvref_t<decltype(law)>;
      if constexpr (kComposes<C, L>) {
        if (!found && index == c * sizeof...(Ls) + l) {
          f(LoopOf<C, L>{});
          found = true;
        }
      }
      ++l;
    });
    ++c;
  };
  (per_coupling(Cs{}), ...);
  return found;
}
template <class F>
bool WithLibraryLoop(std::size_t index, F&& f) {
  return WithLoopOf(index, f, Couplings{}, FollowerLaws{});
}

// The library's compositions by name, for the tests and the benchmarks that instantiate one.
using PaperForceLoop = LoopOf<PaperCoupling, AdmittanceLaw>;
using PaperPositionLoop = LoopOf<PaperCoupling, PositionLaw>;
using PhysicalForceLoop = LoopOf<PhysicalCoupling, AdmittanceLaw>;
using PhysicalFarEndLoop = LoopOf<PhysicalCoupling, FarEndLaw>;
using PhysicalPositionLoop = LoopOf<PhysicalCoupling, PositionLaw>;

}  // namespace tandemtune::dynamics
