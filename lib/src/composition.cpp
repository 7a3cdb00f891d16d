// The registry of compositions: the library's, generated from its part lists (part_lists.hpp), and
// the follower laws registered after them (compose.hpp's RegisterFollowerLaw).
#include "tandemtune/core/composition.hpp"

#include <fmt/format.h>

#include <array>
#include <deque>
#include <stdexcept>
#include <string>

#include "tandemtune/core/compose.hpp"
#include "tandemtune/core/model.hpp"
#include "tandemtune/core/part_lists.hpp"
#include "tandemtune/core/scenario_schema.hpp"

namespace tandemtune {
namespace {

using dynamics::Couplings;
using dynamics::FollowerLaws;

// The scenario's enums name the library's parts by their place in the lists.
static_assert(dynamics::kIndexOf<dynamics::PaperCoupling, Couplings> ==
                  static_cast<std::size_t>(Coupling::kPaper) &&
              dynamics::kIndexOf<dynamics::PhysicalCoupling, Couplings> ==
                  static_cast<std::size_t>(Coupling::kPhysical));
static_assert(dynamics::kIndexOf<dynamics::AdmittanceLaw, FollowerLaws> ==
                  static_cast<std::size_t>(FollowerLawKind::kForce) &&
              dynamics::kIndexOf<dynamics::FarEndLaw, FollowerLaws> ==
                  static_cast<std::size_t>(FollowerLawKind::kFarEnd) &&
              dynamics::kIndexOf<dynamics::PositionLaw, FollowerLaws> ==
                  static_cast<std::size_t>(FollowerLawKind::kPosition));

constexpr std::size_t kMaxLaws = 16;
constexpr std::size_t kCouplings = Couplings::kSize;

struct CouplingTraits {
  bool has_beam, stiff;
};
constexpr std::array<CouplingTraits, kCouplings> kCouplingTraits = [] {
  std::array<CouplingTraits, kCouplings> t{};
  std::size_t i = 0;
  dynamics::ForEachPart(Couplings{}, [&](auto c) {
    t[i++] = {decltype(c)::kHasBeam, decltype(c)::kStiff};
  });
  return t;
}();

struct Registry {
  std::array<std::string_view, kMaxLaws> names{};
  std::array<std::string_view, kMaxLaws> why_beam{};
  std::array<std::array<const Composition*, kCouplings>, kMaxLaws> loops{};
  std::array<std::pair<std::size_t, std::size_t>, kMaxLaws> settings{};
  std::size_t size = 0;
  std::array<double, PartSettings::kCapacity> defaults{};
  std::size_t slots = 0;  // PartSettings slots reserved

  // The library's laws, as RegisterFollowerLaw registers one (compose.hpp), but on this registry
  // while it is being built.
  Registry() {
    dynamics::ForEachPart(FollowerLaws{}, [&](auto law) {
      detail::RegisterLaw<decltype(law), std::type_identity_t>(
          [&](std::string_view name, std::string_view why, const auto& by_coupling) {
            return static_cast<FollowerLawKind>(Add(name, why, by_coupling));
          },
          [&](FollowerLawKind l, std::span<const PartSetting> own) { return AddSettings(l, own); });
    });
  }

  std::size_t AddSettings(FollowerLawKind law, std::span<const PartSetting> own) {
    const auto l = static_cast<std::size_t>(law);
    if (own.size() > LawSettingsT<double>::kCapacity) {
      throw std::logic_error(fmt::format("follower law {} has more than {} settings", names[l],
                                         LawSettingsT<double>::kCapacity));
    }
    if (slots + own.size() > PartSettings::kCapacity) {
      throw std::logic_error("the registered parts' settings exceed PartSettings::kCapacity");
    }
    settings[l] = {slots, own.size()};
    for (const PartSetting& setting : own) defaults[slots++] = setting.default_value;
    return settings[l].first;
  }

  std::size_t Add(std::string_view name, std::string_view why,
                  std::span<const Composition* const> by_coupling) {
    for (std::size_t i = 0; i < size; ++i) {
      if (names[i] == name) {
        throw std::logic_error(fmt::format("a follower law named {} is registered already", name));
      }
    }
    if (size == kMaxLaws || by_coupling.size() != kCouplings) {
      throw std::logic_error(fmt::format("cannot register follower law {}", name));
    }
    names[size] = name;
    why_beam[size] = why;
    std::copy(by_coupling.begin(), by_coupling.end(), loops[size].begin());
    return size++;
  }
};

Registry& TheRegistry() {
  static Registry registry;
  return registry;
}

}  // namespace

const Composition* FindComposition(Coupling coupling, FollowerLawKind law) {
  const Registry& r = TheRegistry();
  const auto c = static_cast<std::size_t>(coupling), l = static_cast<std::size_t>(law);
  return c < kCouplings && l < r.size ? r.loops[l][c] : nullptr;
}

std::span<const std::string_view> CouplingNames() {
  return Couplings::kNames;
}

std::span<const std::string_view> FollowerLawNames() {
  const Registry& r = TheRegistry();
  return {r.names.data(), r.size};
}

bool HasBeam(Coupling coupling) {
  const auto c = static_cast<std::size_t>(coupling);
  return c < kCouplings && kCouplingTraits[c].has_beam;
}

bool IsStiff(Coupling coupling) {
  const auto c = static_cast<std::size_t>(coupling);
  return c < kCouplings && kCouplingTraits[c].stiff;
}

Status CompositionProblem(Coupling coupling, FollowerLawKind law) {
  if (FindComposition(coupling, law) != nullptr) return {};
  const Registry& r = TheRegistry();
  const auto l = static_cast<std::size_t>(law);
  if (l >= r.size) return Status::Invalid("follower.law: no such law");
  std::string with;  // the couplings it composes with
  for (std::size_t c = 0; c < kCouplings; ++c) {
    if (r.loops[l][c] == nullptr) continue;
    with += fmt::format("{}{}", with.empty() ? "" : " or ", Couplings::kNames[c]);
  }
  return Status::Invalid(
      fmt::format("follower.law: {} needs simulation.coupling = {} ({})", r.names[l], with,
                  r.why_beam[l].empty() ? "it does not compose with the others" : r.why_beam[l]));
}

FollowerLawKind AddFollowerLaw(std::string_view name, std::string_view why_beam,
                               std::span<const Composition* const> by_coupling) {
  return static_cast<FollowerLawKind>(TheRegistry().Add(name, why_beam, by_coupling));
}

std::pair<std::size_t, std::size_t> LawSettingSlots(FollowerLawKind law) {
  const Registry& r = TheRegistry();
  const auto l = static_cast<std::size_t>(law);
  return l < r.size ? r.settings[l] : std::pair<std::size_t, std::size_t>{0, 0};
}

std::size_t AddLawSettings(FollowerLawKind law, std::span<const PartSetting> settings) {
  return TheRegistry().AddSettings(law, settings);
}

std::string_view KeepText(std::string text) {
  static std::deque<std::string> texts;  // never moves its strings
  return texts.emplace_back(std::move(text));
}

std::array<double, 64> RegisteredSettingDefaults() {
  static_assert(PartSettings::kCapacity == 64);
  return TheRegistry().defaults;
}

}  // namespace tandemtune
