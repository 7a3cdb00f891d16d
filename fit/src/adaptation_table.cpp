#include "tandemtune/adaptation_table.hpp"

#include <fmt/format.h>

#include <charconv>
#include <cmath>

#include "tandemtune/text.hpp"

namespace tandemtune {
namespace {

std::vector<std::string_view> Cells(std::string_view line) {
  std::vector<std::string_view> cells;
  std::size_t start = 0;
  while (true) {
    const std::size_t comma = line.find(',', start);
    std::string_view cell = line.substr(start, comma - start);
    while (!cell.empty() && cell.front() == ' ') cell.remove_prefix(1);
    while (!cell.empty() && cell.back() == ' ') cell.remove_suffix(1);
    cells.push_back(cell);
    if (comma == std::string_view::npos) break;
    start = comma + 1;
  }
  return cells;
}

std::string Number(std::string_view cell, double* value) {
  const auto [ptr, ec] = std::from_chars(cell.data(), cell.data() + cell.size(), *value);
  if (cell.empty()) return "empty";
  if (ec != std::errc() || ptr != cell.data() + cell.size()) {
    return fmt::format("expected a number, got '{}'", Echo(cell));
  }
  if (!std::isfinite(*value)) return fmt::format("must be a finite number (got {})", Echo(cell));
  return {};
}

}  // namespace

std::string ParseAdaptationTable(std::string_view csv, AdaptationTable* out) {
  AdaptationTable table;
  std::vector<std::string_view> lines;
  for (std::size_t start = 0; start < csv.size();) {
    std::size_t end = csv.find('\n', start);
    if (end == std::string_view::npos) end = csv.size();
    std::string_view line = csv.substr(start, end - start);
    if (!line.empty() && line.back() == '\r') line.remove_suffix(1);
    lines.push_back(line);
    start = end + 1;
  }
  if (lines.empty() || lines[0].empty()) return "line 1: expected a header row";
  const std::vector<std::string_view> header = Cells(lines[0]);
  auto column = [&](std::string_view name) -> long {
    for (std::size_t i = 0; i < header.size(); ++i) {
      if (header[i] == name) return static_cast<long>(i);
    }
    return -1;
  };
  const long mass_col = column("mass_kg");
  const long gain_col = column("pz_opt_rpm_per_N");
  const long status_col = column("status");
  if (mass_col < 0) return "line 1: missing column 'mass_kg'";
  if (gain_col < 0) return "line 1: missing column 'pz_opt_rpm_per_N'";
  for (std::size_t i = 1; i < lines.size(); ++i) {
    if (lines[i].empty()) continue;
    const std::vector<std::string_view> cells = Cells(lines[i]);
    const std::size_t line = i + 1;
    if (cells.size() != header.size()) {
      return fmt::format("line {}: has {} cells, the header {}", line, cells.size(), header.size());
    }
    double mass = 0.0, gain = 0.0;
    if (std::string p = Number(cells[static_cast<std::size_t>(mass_col)], &mass); !p.empty()) {
      return fmt::format("line {}: mass_kg: {}", line, p);
    }
    if (status_col >= 0) {
      const std::string_view status = cells[static_cast<std::size_t>(status_col)];
      if (status != "ok" && status != "at_bound") {
        table.warnings.push_back(
            fmt::format("line {}: mass {} kg has status '{}'; skipped", line, mass, Echo(status)));
        continue;
      }
    }
    if (!(mass >= 0)) return fmt::format("line {}: mass_kg: must be >= 0 (got {})", line, mass);
    if (std::string p = Number(cells[static_cast<std::size_t>(gain_col)], &gain); !p.empty()) {
      return fmt::format("line {}: pz_opt_rpm_per_N: {}", line, p);
    }
    if (!(gain > 0)) {
      return fmt::format("line {}: pz_opt_rpm_per_N: must be > 0 (got {})", line, gain);
    }
    if (!table.masses.empty() && !(mass > table.masses.back())) {
      return fmt::format("line {}: mass_kg: masses must be strictly ascending ({} after {})", line,
                         mass, table.masses.back());
    }
    table.masses.push_back(mass);
    table.gains.push_back(gain);
    table.at_bound.push_back(status_col >= 0 &&
                             cells[static_cast<std::size_t>(status_col)] == "at_bound");
  }
  if (table.masses.size() < 3) {
    return fmt::format("needs at least 3 usable rows (has {})", table.masses.size());
  }
  *out = std::move(table);
  return {};
}

std::string HandleAtBoundRows(AdaptationTable* table, bool keep) {
  std::vector<double> bound;
  AdaptationTable kept;
  for (std::size_t i = 0; i < table->masses.size(); ++i) {
    if (table->at_bound[i]) bound.push_back(table->masses[i]);
    if (table->at_bound[i] && !keep) continue;
    kept.masses.push_back(table->masses[i]);
    kept.gains.push_back(table->gains[i]);
    kept.at_bound.push_back(table->at_bound[i]);
  }
  if (bound.empty()) return {};
  std::string masses;
  for (std::size_t i = 0; i < bound.size() && i < 8; ++i) {
    masses += fmt::format("{}{}", i == 0 ? "" : ", ", bound[i]);
  }
  if (bound.size() > 8) masses += ", ...";
  kept.warnings = std::move(table->warnings);
  if (!keep) *table = std::move(kept);
  return fmt::format(
      "{} {} at_bound ({} kg): the optimum lies at or beyond an end of the gain range, so the gain "
      "there is only a bound; {}",
      bound.size(), bound.size() == 1 ? "row is" : "rows are", masses,
      keep ? "kept (--keep-at-bound)" : "excluded (--keep-at-bound keeps them)");
}

}  // namespace tandemtune
