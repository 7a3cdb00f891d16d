// The library's parts, one list per kind (docs/design.md, "Where a newcomer adds …"): the
// compositions, the scenario's choice names and the instruction sets' batch kernels are generated
// from these lists. A part's place in its list is its value in the scenario (the enums Coupling
// and FollowerLawKind of scenario.hpp name the library's own; composition.cpp checks they agree).
// The disturbances' list is in disturbance_parts.hpp, beside the held inputs it lays out.
#pragma once

#include "tandemtune/beam.hpp"
#include "tandemtune/closed_loop.hpp"
#include "tandemtune/coupling.hpp"
#include "tandemtune/follower_law.hpp"
#include "tandemtune/leader_law.hpp"
#include "tandemtune/parts.hpp"

namespace tandemtune::dynamics {

using Couplings = PartList<PaperCoupling, PhysicalCoupling>;
using FollowerLaws = PartList<AdmittanceLaw, FarEndLaw, PositionLaw>;

static_assert(CouplingPart<PaperCoupling> && CouplingPart<PhysicalCoupling>);
static_assert(SensorPart<ForceImuSensor> && SensorPart<GripSensor> && SensorPart<FarEndGripSensor>);
static_assert(FollowerLawPart<AdmittanceLaw> && FollowerLawPart<FarEndLaw> &&
              FollowerLawPart<PositionLaw>);
static_assert(LeaderLawPart<LeaderLaw>);

// The library's compositions by name, for the tests and the benchmarks that instantiate one.
using PaperForceLoop = LoopOf<PaperCoupling, AdmittanceLaw>;
using PaperPositionLoop = LoopOf<PaperCoupling, PositionLaw>;
using PhysicalForceLoop = LoopOf<PhysicalCoupling, AdmittanceLaw>;
using PhysicalFarEndLoop = LoopOf<PhysicalCoupling, FarEndLaw>;
using PhysicalPositionLoop = LoopOf<PhysicalCoupling, PositionLaw>;

}  // namespace tandemtune::dynamics
