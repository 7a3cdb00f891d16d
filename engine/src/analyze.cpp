#include "tandemtune/engine/analyze.hpp"

#include <fmt/format.h>

#include <cmath>
#include <mutex>

#include "tandemtune/core/model.hpp"
#include "tandemtune/core/spectrum.hpp"
#include "tandemtune/engine/csv_tables.hpp"

namespace tandemtune {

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
