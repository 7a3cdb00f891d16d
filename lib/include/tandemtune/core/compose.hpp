// Generates a Composition (composition.hpp) from a ClosedLoop type: its layout and the functions
// the library calls through it, the Jacobian by ceres::Jet on the same template. The library's
// compositions are generated from its part lists (part_lists.hpp, composition.cpp); a follower law
// of one's own is registered with one line,
//
//   const FollowerLawKind kMyLaw = tandemtune::RegisterFollowerLaw<MyLaw>();
//
// which composes it with every coupling it composes with and gives its name to the scenario's
// `follower.law`. Including this header costs the Jet instantiation of each composed loop.
#pragma once

#include <ceres/jet.h>

#include <array>
#include <iterator>
#include <string>
#include <utility>

#include "tandemtune/core/closed_loop.hpp"
#include "tandemtune/core/composition.hpp"
#include "tandemtune/core/part_lists.hpp"
#include "tandemtune/core/scenario_schema.hpp"

namespace tandemtune::dynamics {

/// f and ∂f/∂x of Loop at x by forward-mode AD: one derivative direction per state.
template <class Loop>
void LoopJacobian(const Model& model, const double* x, double* dx, double* jacobian) {
  constexpr int n = static_cast<int>(Loop::kSize);
  using Jet = ceres::Jet<double, n>;
  std::array<Jet, Loop::kSize> xj, dxj;
  for (int j = 0; j < n; ++j) xj[j] = Jet(x[j], j);
  Loop::Derivatives(model, xj.data(), dxj.data());
  for (int i = 0; i < n; ++i) {
    dx[i] = dxj[i].a;
    for (int j = 0; j < n; ++j) jacobian[j * n + i] = dxj[i].v[j];
  }
}

/// The loop linearised with its named inputs and outputs (linear_ports.hpp) at x, u = 0, by
/// forward-mode AD: one derivative direction per state and per input. Column-major: a (n × n),
/// b (n × port::kInputs), c (port::kOutputs × n), d (port::kOutputs × port::kInputs).
template <class Loop>
void LoopLinearization(const Model& model, const double* x, double* a, double* b, double* c,
                       double* d) {
  constexpr int n = static_cast<int>(Loop::kSize);
  constexpr int inputs = static_cast<int>(port::kInputs),
                outputs = static_cast<int>(port::kOutputs);
  using Jet = ceres::Jet<double, n + inputs>;
  std::array<Jet, Loop::kSize> xj, dxj;
  std::array<Jet, port::kInputs> uj;
  std::array<Jet, port::kOutputs> yj;
  for (int j = 0; j < n; ++j) xj[j] = Jet(x[j], j);
  for (int k = 0; k < inputs; ++k) uj[k] = Jet(0.0, n + k);
  Loop::PortDerivatives(model, xj.data(), uj.data(), dxj.data(), yj.data());
  for (int i = 0; i < n; ++i) {
    for (int j = 0; j < n; ++j) a[j * n + i] = dxj[i].v[j];
    for (int k = 0; k < inputs; ++k) b[k * n + i] = dxj[i].v[n + k];
  }
  for (int i = 0; i < outputs; ++i) {
    for (int j = 0; j < n; ++j) c[j * outputs + i] = yj[i].v[j];
    for (int k = 0; k < inputs; ++k) d[k * outputs + i] = yj[i].v[n + k];
  }
}

/// Loop's index among the library's compositions (coupling index × laws + law index), or
/// Composition::kNotBuiltin.
template <class Loop>
constexpr std::size_t BuiltinIndex() {
  constexpr std::size_t c = kIndexOf<typename Loop::Coupling, Couplings>;
  constexpr std::size_t l = kIndexOf<typename Loop::Law, FollowerLaws>;
  if (c == Couplings::kSize || l == FollowerLaws::kSize ||
      !std::is_same_v<Loop, LoopOf<typename Loop::Coupling, typename Loop::Law>>) {
    return Composition::kNotBuiltin;
  }
  return c * FollowerLaws::kSize + l;
}

/// The composition of Loop, built once; `batch` the baseline kernel's entry where the caller has
/// one (nullptr: the library's kernels dispatch their own loops).
template <class Loop>
const Composition& Compose(BatchLoopFn batch = nullptr) {
  static const StateLayout kLayout = Loop::MakeLayout();
  static const Composition kComposition = [batch] {
    Composition c;
    c.coupling = Loop::Coupling::kName;
    c.sensor = Loop::Sensor::kName;
    c.law = Loop::Law::kName;
    c.builtin = BuiltinIndex<Loop>();
    c.layout = &kLayout;
    c.has_beam = Loop::Coupling::kHasBeam;
    c.coupling_states = Loop::Coupling::kStates > 0;
    c.derivatives = [](const Model& m, const double* x, double* dx, const DisturbanceInputs* in) {
      Loop::Derivatives(m, x, dx, in);
    };
    c.jacobian = &LoopJacobian<Loop>;
    c.linearization = &LoopLinearization<Loop>;
    c.initialize = [](const Model& m, double* x) { Loop::Initialize(m, x); };
    c.signals = [](const Model& m, const double* x, double* out) { Loop::Signals(m, x, out); };
    c.tilt = [](const Model& m, const double* x) { return Loop::Tilt(m, x); };
    c.divergence = [](const Model& m, const double* x) { return Loop::Divergence(m, x); };
    c.batch_baseline = batch;
    return c;
  }();
  return kComposition;
}

/// Law's composition with every coupling of the list (nullptr where it does not compose); Batch
/// a template giving a loop's baseline batch entry (Batch<Loop>::kEntry), or none.
template <class Law, template <class> class Batch = std::type_identity_t, class... Cs>
std::array<const Composition*, sizeof...(Cs)> ComposeWithEach(PartList<Cs...>) {
  const auto one = [](auto c) -> const Composition* {
    using C = decltype(c);
    if constexpr (kComposes<C, Law>) {
      using Loop = LoopOf<C, Law>;
      if constexpr (requires { Batch<Loop>::kEntry; }) {
        return &Compose<Loop>(Batch<Loop>::kEntry);
      } else {
        return &Compose<Loop>();
      }
    } else {
      return nullptr;
    }
  };
  return {one(Cs{})...};
}

}  // namespace tandemtune::dynamics

namespace tandemtune {

namespace detail {

/// Where a registered part's settings start in PartSettings (set once, at its registration).
template <class Part>
struct SettingSlots {
  inline static std::size_t base = 0;
};

/// The scenario's accessors of setting J of Part: plain functions, as the schema's rows hold.
template <class Part, std::size_t J>
double GetSetting(const Scenario& s) {
  return s.parts.values[SettingSlots<Part>::base + J];
}
template <class Part, std::size_t J>
void SetSetting(Scenario& s, double v) {
  s.parts.values[SettingSlots<Part>::base + J] = v;
}

/// Adds Part's settings as schema rows "<prefix>.<Part::kName>.<setting>" (scenario_schema.hpp).
template <class Part, std::size_t... J>
void AddSettingRows(std::string_view prefix, std::index_sequence<J...>) {
  const auto row = [&](std::size_t j, double (*get)(const Scenario&),
                       void (*set)(Scenario&, double)) {
    const PartSetting& s = Part::kSettings[j];
    ParameterInfo info;
    info.key =
        KeepText(std::string(prefix) + "." + std::string(Part::kName) + "." + std::string(s.name));
    info.unit = s.unit;
    info.description = s.description;
    info.type = ParamType::kReal;
    info.lower = s.lower, info.upper = s.upper;
    info.lower_open = s.lower_open, info.upper_open = s.upper_open;
    info.get = get;
    info.set = set;
    AddScenarioParameter(info);
  };
  (row(J, &GetSetting<Part, J>, &SetSetting<Part, J>), ...);
}

}  // namespace detail

namespace detail {

/// Registers Law through `add(name, why_beam, compositions)`, which gives its value, and, where it
/// has constants of its own, `add_settings(value, settings)`, which gives its first slot; the
/// library's registry (composition.cpp) and RegisterFollowerLaw both register this way.
template <class Law, template <class> class Batch, class Add, class AddSettings>
FollowerLawKind RegisterLaw(Add&& add, AddSettings&& add_settings) {
  std::string_view why_beam;
  if constexpr (Law::kNeedsBeam) why_beam = Law::kWhyBeam;
  const FollowerLawKind law =
      add(Law::kName, why_beam, dynamics::ComposeWithEach<Law, Batch>(dynamics::Couplings{}));
  if constexpr (requires { std::size(Law::kSettings); }) {
    SettingSlots<Law>::base = add_settings(law, std::span<const PartSetting>(Law::kSettings));
    AddSettingRows<Law>("follower", std::make_index_sequence<std::size(Law::kSettings)>{});
  }
  return law;
}

}  // namespace detail

/// Registers Law (a FollowerLawPart) under Law::kName with every coupling of the library it
/// composes with; returns its value for Scenario::follower.law. Batch: as ComposeWithEach. A law
/// with constants of its own declares them as `static constexpr PartSetting kSettings[]`: each
/// becomes the scenario key "follower.<law>.<setting>" with its range and default, and reaches the
/// law as model.law_settings.values[j] (j its place in kSettings).
template <dynamics::FollowerLawPart Law, template <class> class Batch = std::type_identity_t>
FollowerLawKind RegisterFollowerLaw() {
  return detail::RegisterLaw<Law, Batch>(
      [](std::string_view name, std::string_view why, const auto& by_coupling) {
        return AddFollowerLaw(name, why, by_coupling);
      },
      &AddLawSettings);
}

}  // namespace tandemtune
