#include "tandemtune/engine/analyze.hpp"

#include <fmt/format.h>

#include <chrono>
#include <cmath>
#include <limits>
#include <mutex>

#include "tandemtune/core/model.hpp"
#include "tandemtune/core/spectrum.hpp"
#include "tandemtune/core/text.hpp"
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

CsvTable AnalyzeTable(const SweepGrid& grid, const std::vector<ModeSummary>& modes) {
  using Kind = CsvColumn::Kind;
  const auto& axes = grid.axes();
  CsvTable t;
  for (const SweepAxis& axis : axes) t.AddValues(ColumnOf(*axis.param).Plain(), *axis.param);
  t.Add("stable", Kind::kText);
  for (const char* c :
       {"rightmost_real_per_s", "rightmost_hz", "rightmost_damping", "fastest_per_s"}) {
    t.Add(c, Kind::kCell);
  }
  t.Add("neutral_modes", Kind::kInteger);
  t.Add("states", Kind::kInteger);
  constexpr double kNone = std::numeric_limits<double>::quiet_NaN();
  std::vector<std::size_t> at(axes.size());
  for (std::size_t i = 0; i < grid.size(); ++i) {
    grid.Coordinates(i, at.data());
    std::vector<CsvColumn>& c = t.columns;
    for (std::size_t a = 0; a < axes.size(); ++a) {
      CsvTable::AppendValue(c[a], *axes[a].param, axes[a].values[at[a]]);
    }
    const ModeSummary& m = modes[i];
    std::size_t j = axes.size();
    // An untrusted linearisation leaves the right-most mode's columns empty.
    c[j++].texts.emplace_back(!m.trusted ? "untrusted" : m.stable ? "yes" : "no");
    for (double v : {m.rightmost_real, m.rightmost_hz, m.rightmost_damping}) {
      c[j++].numbers.push_back(m.trusted ? v : kNone);
    }
    c[j++].numbers.push_back(m.fastest);
    c[j++].numbers.push_back(m.neutral);
    c[j++].numbers.push_back(m.states);
  }
  return t;
}

std::string AnalyzeCsv(const SweepGrid& grid, const std::vector<ModeSummary>& modes) {
  return AnalyzeTable(grid, modes).Text();
}

Status AnalyzeOptions::Validate() const {
  if (!(tolerance > 0.0) || !std::isfinite(tolerance)) {
    return Status::InvalidField("tolerance",
                                fmt::format("must be a positive number (got {})", tolerance));
  }
  return {};
}

AnalyzeJobResult RunAnalyzeJob(const GridJob& job, const AnalyzeOptions& options,
                               const JobContext& context) {
  AnalyzeJobResult r;
  ProgressSink* progress = context.progress;
  if (progress != nullptr) progress->Begin("analyze", job.grid.size(), 0, "points");
  const auto start = std::chrono::steady_clock::now();
  r.modes = AnalyzeGrid(
      job.base, job.grid, options.tolerance, context.threads,
      [&](std::size_t) {
        if (progress != nullptr) progress->Advance();
      },
      context.stop);
  if (progress != nullptr) progress->End();
  r.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  if (r.modes.empty()) return r;
  r.csv = AnalyzeCsv(job.grid, r.modes);
  r.stability = Summarize(r.modes);
  r.states = r.modes[0].states;
  return r;
}

std::string AnalyzeDoneLine(const GridJob& job, const AnalyzeJobResult& r, int threads,
                            const std::string& out) {
  return fmt::format(
      "analyze: {} points of {} states in {:.3f} s with {} threads: {} stable{}, right-most "
      "real part {:.4g} 1/s at worst; wrote {}\n",
      job.grid.size(), r.states, r.wall_s, threads, r.stability.stable,
      r.stability.untrusted > 0
          ? fmt::format(", {} untrusted (a degenerate linearisation: see the csv)",
                        r.stability.untrusted)
          : "",
      r.stability.worst_real, EchoPath(out));
}

}  // namespace tandemtune
