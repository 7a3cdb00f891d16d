// What a part of the composed closed loop provides (docs/design.md, "Parts"): one C++20 concept per
// kind of part, and the type lists the compositions are generated from. A part is a struct of
// static members templated on the scalar (double, ceres::Jet, a SIMD batch of runs): the state
// block it declares (kStates), its name in the scenario (kName), its derivatives and outputs, and
// what it asks of the parts it composes with. No virtual calls, no allocation, no I/O.
#pragma once

#include <array>
#include <concepts>
#include <cstddef>
#include <string_view>
#include <type_traits>
#include <vector>

#include "tandemtune/core/model.hpp"
#include "tandemtune/core/run_status.hpp"
#include "tandemtune/core/state_layout.hpp"
#include "tandemtune/core/vehicle.hpp"

namespace tandemtune::dynamics {

/// What a coupling exposes the follower's sensors to, in the world frame: the force at the grip as
/// the follower law reads it [N], and the beam's direction d with ḋ [1/s] and d̈ [1/s²] (the
/// physical coupling's grip encoders; the paper coupling has no beam: d = e1, at rest).
template <class T>
struct CouplingReading {
  T force[3];
  T direction[3];
  T direction_rate[3];
  T direction_acc[3];
};

/// What a follower law is given (docs/model.md §4, §9): the contact force at the grip in the world
/// frame [N], its own acceleration as its IMU reports it [m/s²], the beam's direction d at the grip
/// with ḋ [1/s] (the physical coupling's encoders; e1 and 0 in the paper coupling), and the IMU
/// filter applied to a_F + L_b d̈, the far end's acceleration [m/s²].
template <class T>
struct Measurement {
  T force[3];
  T accel[3];
  T direction[3];
  T direction_rate[3];
  T far_accel[3];
};

/// An ordered list of part types; the index of a part in its list is its value in the scenario.
template <class... Parts>
struct PartList {
  static constexpr std::size_t kSize = sizeof...(Parts);
  /// The parts' scenario names, in list order (a choice's names, scenario_schema.cpp).
  static constexpr std::array<std::string_view, kSize> kNames = {Parts::kName...};
};

/// The index of Part in List (List::kSize if absent).
template <class Part, class List>
struct IndexOf;
template <class Part, class... Parts>
struct IndexOf<Part, PartList<Parts...>> {
  static constexpr std::size_t value = [] {
    constexpr bool same[] = {std::is_same_v<Part, Parts>..., false};
    std::size_t i = 0;
    while (i < sizeof...(Parts) && !same[i]) ++i;
    return i;
  }();
};
template <class Part, class List>
inline constexpr std::size_t kIndexOf = IndexOf<Part, List>::value;

/// Calls f(Part{}) for every part of the list, in order.
template <class... Parts, class F>
[[gnu::always_inline]] constexpr void ForEachPart(PartList<Parts...>, F&& f) {
  (f(Parts{}), ...);
}

/// Every part: a name, a state block of a fixed size.
template <class Part>
concept NamedPart = requires {
  { Part::kName } -> std::convertible_to<std::string_view>;
  { Part::kStates } -> std::convertible_to<std::size_t>;
};

/// What a part needs to initialise its own block of the state (docs/model.md §4).
template <class Part>
concept InitializedPart = requires(const Model& m, double* x) {
  Part::Initialize(m, x);
};

/// A coupling (coupling.hpp, beam.hpp): how the vehicles interact. Its Interaction carries the
/// wrench on each vehicle; Sense gives what the follower's sensor is exposed to; it names the
/// sensor that reads it for a law (SensorFor), says whether it carries a beam of its own
/// (kHasBeam: a law that needs one composes only with such a coupling; its vehicles' bodies carry
/// none of the payload, their rotors are bounded, a wind drags the beam) and whether its modes are
/// stiff (kStiff: `auto` integrates it on the stiff path, docs/performance.md), adds its own
/// signals and its own divergence rules.
template <class C>
concept CouplingPart = NamedPart<C> && InitializedPart<C> &&
    requires(const Model& m, const double* x, double* dx, const double* acc,
             std::vector<SignalInfo>& signals, double* out, const EulerTrig<double>& e) {
  { C::kHasBeam } -> std::convertible_to<bool>;
  { C::kStiff } -> std::convertible_to<bool>;
  { C::Interact(m, x, x, x, dx, e, e).Leader() } -> std::convertible_to<const Wrench<double>*>;
  { C::Interact(m, x, x, x, dx, e, e).Follower() } -> std::convertible_to<const Wrench<double>*>;
  {
    C::Sense(m, C::Interact(m, x, x, x, dx, e, e), dx, acc)
    } -> std::same_as<CouplingReading<double>>;
  C::AddPayloadDrag(m, 0.0, acc, x, dx);
  C::AddSignals(signals);
  C::WriteSignals(m, x, C::Interact(m, x, x, x, dx, e, e), out);
  { C::Tilt(m, x, x, x) } -> std::same_as<double>;
  { C::Divergence(m, x, x, x) } -> std::same_as<Departure>;
};

/// A sensor (sensor.hpp): its filters' states; the measurement a law reads from the coupling's
/// reading; its filters' derivatives once the follower's acceleration is known. kHasFarEnd: it
/// filters the beam's far end, for a law that reads it.
template <class S>
concept SensorPart = requires(const Model& m, const CouplingReading<double>& r, const double* x,
                              double* dx, const double* acc) {
  { S::kStates } -> std::convertible_to<std::size_t>;
  { S::kHasFarEnd } -> std::convertible_to<bool>;
  { S::Measure(m, r, x) } -> std::same_as<Measurement<double>>;
  S::Derivatives(m, acc, r, x, dx);
};

/// A follower law (follower_law.hpp): from the measurement, the follower's state and its own to
/// the follower's attitude command and its own derivatives. kReadsFarEnd: it needs a sensor that
/// filters the far end; kNeedsBeam: it composes only with a coupling that has a beam, and then
/// says why in kWhyBeam (the scenario's message). A law may add signals of its own to the time
/// series: AddSignals(std::vector<SignalInfo>&) and WriteSignals(model, its states, out) returning
/// how many it wrote (they come after the rotor speeds, before the coupling's).
template <class L>
concept FollowerLawPart = NamedPart<L> && InitializedPart<L> &&
    requires(const Model& m, const Measurement<double>& y, const double* x, double* dx) {
  { L::kReadsFarEnd } -> std::convertible_to<bool>;
  { L::kNeedsBeam } -> std::convertible_to<bool>;
  { L::Command(m, y, x, x, dx, x) } -> std::same_as<AttitudeCommand<double>>;
};

/// The leader's law with its reference (leader_law.hpp): the reference's derivatives and the
/// leader's attitude command.
template <class L>
concept LeaderLawPart = requires(const Model& m, const double* x, double* dx) {
  { L::kStates } -> std::convertible_to<std::size_t>;
  { L::Derivatives(m, x, x, dx) } -> std::same_as<AttitudeCommand<double>>;
};

/// A disturbance (disturbance_parts.hpp, docs/model.md §11): the held inputs it declares (kInputs
/// values per output interval, their offset in the run's DisturbanceInputs given by its place in
/// the list), its constants in the sample's DisturbanceModel, and the seams it acts at (the
/// leader's view of its position, the wrenches on the vehicles and the beam, the force reading,
/// the accelerometer's input); a seam it does not act at is DisturbanceSeams' no-op.
template <class D>
concept DisturbancePart = requires {
  { D::kName } -> std::convertible_to<std::string_view>;
  { D::kInputs } -> std::convertible_to<std::size_t>;
};

/// The pre-flight routine (docs/model.md §10): what runs before the manoeuvre, with its own state
/// block, and what it hands the follower law. The routine itself is still to come; today's
/// compositions carry NoPreflight, which has no states and changes nothing.
template <class R>
concept PreflightPart = NamedPart<R> && InitializedPart<R>;

/// No pre-flight routine: the manoeuvre starts at t = 0 from the hover state of docs/model.md §4.
struct NoPreflight {
  static constexpr std::string_view kName = "none";
  static constexpr std::size_t kStates = 0;
  static void Initialize(const Model&, double*) {}
};
static_assert(PreflightPart<NoPreflight>);

}  // namespace tandemtune::dynamics
