#include "tandemtune/analyze.hpp"

#include <fmt/format.h>

#include <cmath>
#include <map>
#include <mutex>
#include <numbers>
#include <tuple>

#include "tandemtune/model.hpp"
#include "tandemtune/spectrum.hpp"
#include "tandemtune/tables.hpp"

namespace tandemtune {

namespace {

int NeutralModes(const Spectrum& spectrum, double tolerance) {
  int neutral = 0;
  for (const std::complex<double>& l : spectrum.values()) neutral += std::abs(l) < tolerance;
  return neutral;
}

// The neutral modes of the scenario's composition at the embedded defaults: the structure's own
// (positions nothing holds, the quaternion's norm, the far end's held states). Computed once per
// composition and tolerance.
int StructuralNeutralModes(const Scenario& scenario, double tolerance) {
  Scenario defaults;
  defaults.simulation.coupling = scenario.simulation.coupling;
  defaults.follower.law = scenario.follower.law;
  defaults.follower.far_end_axes = scenario.follower.far_end_axes;
  defaults.grip.kind = scenario.grip.kind;
  using Key = std::tuple<Coupling, FollowerLawKind, AxisSet, GripKind, double>;
  static std::mutex lock;
  static std::map<Key, int> known;
  const Key key{defaults.simulation.coupling, defaults.follower.law, defaults.follower.far_end_axes,
                defaults.grip.kind, tolerance};
  {
    const std::lock_guard<std::mutex> hold(lock);
    if (const auto it = known.find(key); it != known.end()) return it->second;
  }
  const int neutral = NeutralModes(HoverSpectrum(BuildModel(defaults)), tolerance);
  const std::lock_guard<std::mutex> hold(lock);
  known.emplace(key, neutral);
  return neutral;
}

}  // namespace

ModeSummary LinearModes(const Scenario& scenario, double tolerance, bool keep_eigenvalues) {
  const Model model = BuildModel(scenario);
  const Spectrum spectrum = HoverSpectrum(model);
  ModeSummary s;
  s.states = static_cast<int>(spectrum.size);
  s.rightmost_real = -HUGE_VAL;
  for (const std::complex<double>& l : spectrum.values()) {
    const double magnitude = std::abs(l);
    if (!std::isfinite(magnitude)) continue;
    s.fastest = std::max(s.fastest, magnitude);
    if (keep_eigenvalues) {
      s.real.push_back(l.real());
      s.imag.push_back(l.imag());
    }
    if (magnitude < tolerance) {
      ++s.neutral;
      continue;
    }
    // The right-most mode; of a conjugate pair, the one with Im λ >= 0.
    if (l.real() > s.rightmost_real || (l.real() == s.rightmost_real && l.imag() > 0)) {
      s.rightmost_real = l.real();
      s.rightmost_hz = std::abs(l.imag()) / (2.0 * std::numbers::pi);
      s.rightmost_damping = -l.real() / magnitude;
    }
  }
  if (!spectrum.trusted) {
    s.untrusted = "a non-finite Jacobian entry or no convergence of the eigenvalues";
    return s;
  }
  const int structural = StructuralNeutralModes(scenario, tolerance);
  if (s.neutral > structural) {
    s.untrusted =
        fmt::format("{} neutral modes where the composition has {}", s.neutral, structural);
    return s;
  }
  s.trusted = true;
  s.stable = !HasGrowingMode(spectrum, tolerance);
  return s;
}

std::vector<ModeSummary> AnalyzeGrid(const Scenario& base, const SweepGrid& grid, double tolerance,
                                     int threads, const std::function<void(std::size_t)>& on_point,
                                     StopToken stop) {
  std::vector<ModeSummary> out(grid.size());
  std::mutex lock;
  const auto size = static_cast<long>(grid.size());
#pragma omp parallel for schedule(dynamic) num_threads(threads)
  for (long i = 0; i < size; ++i) {
    const auto index = static_cast<std::size_t>(i);
    if (stop.stop_requested()) continue;
    out[index] = LinearModes(grid.ScenarioAt(base, index), tolerance);
    if (on_point) {
      const std::lock_guard<std::mutex> hold(lock);
      on_point(index);
    }
  }
  if (stop.stop_requested()) return {};
  return out;
}

GridStability Summarize(const std::vector<ModeSummary>& modes) {
  GridStability s;
  for (const ModeSummary& m : modes) {
    s.stable += m.stable ? 1 : 0;
    s.untrusted += m.trusted ? 0 : 1;
    if (m.trusted) s.worst_real = std::max(s.worst_real, m.rightmost_real);
  }
  return s;
}

std::string AnalyzeCsv(const SweepGrid& grid, const std::vector<ModeSummary>& modes) {
  const auto& axes = grid.axes();
  std::string csv;
  for (const SweepAxis& axis : axes) csv += ColumnOf(*axis.param).Plain() + ",";
  csv +=
      "stable,rightmost_real_per_s,rightmost_hz,rightmost_damping,fastest_per_s,neutral_modes,"
      "states\n";
  std::vector<std::size_t> at(axes.size());
  for (std::size_t i = 0; i < grid.size(); ++i) {
    grid.Coordinates(i, at.data());
    for (std::size_t a = 0; a < axes.size(); ++a) {
      csv += FormatValue(*axes[a].param, axes[a].values[at[a]]) + ",";
    }
    const ModeSummary& m = modes[i];
    if (!m.trusted) {
      csv += fmt::format("untrusted,,,,{},{},{}\n", Cell(m.fastest), m.neutral, m.states);
      continue;
    }
    csv += fmt::format("{},{},{},{},{},{},{}\n", m.stable ? "yes" : "no", Cell(m.rightmost_real),
                       Cell(m.rightmost_hz), Cell(m.rightmost_damping), Cell(m.fastest), m.neutral,
                       m.states);
  }
  return csv;
}

}  // namespace tandemtune
