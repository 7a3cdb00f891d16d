#include "tandemtune/engine/manoeuvre_log.hpp"

#include <fmt/format.h>

#include <array>
#include <cmath>
#include <memory>
#include <vector>

#include "tandemtune/core/text.hpp"
#include "tandemtune/engine/csv_tables.hpp"

namespace tandemtune {

Status ParseManoeuvreLog(const std::string& file, std::string_view text, ManoeuvreLog* out) {
  const std::string name = EchoPath(file);
  const std::vector<std::string_view> lines = CsvLines(text);
  if (lines.empty() || lines[0].empty()) {
    return Status::Invalid(name + ": line 1: expected a header row");
  }
  const std::vector<std::string_view> header = CsvCells(lines[0]);
  // Each wanted column by either of its names: -1 when absent.
  const auto column = [&](std::string_view a, std::string_view b) {
    for (std::size_t i = 0; i < header.size(); ++i) {
      if (header[i] == a || header[i] == b) return static_cast<long>(i);
    }
    return -1L;
  };
  const long t_col = column("t_s", "t_s");
  const std::array<long, 3> pos = {column("x_m", "leader_x_m"), column("y_m", "leader_y_m"),
                                   column("z_m", "leader_z_m")};
  const std::array<long, 3> vel = {column("vx_mps", "leader_vx_mps"),
                                   column("vy_mps", "leader_vy_mps"),
                                   column("vz_mps", "leader_vz_mps")};
  if (t_col < 0 || pos[0] < 0 || pos[1] < 0 || pos[2] < 0) {
    return Status::Invalid(fmt::format(
        "{}: line 1: expected the columns t_s, x_m, y_m, z_m (or leader_x_m, leader_y_m, "
        "leader_z_m), optionally vx_mps, vy_mps, vz_mps",
        name));
  }
  const int velocities = (vel[0] >= 0) + (vel[1] >= 0) + (vel[2] >= 0);
  if (velocities != 0 && velocities != 3) {
    return Status::Invalid(fmt::format(
        "{}: line 1: has {} of the three velocity columns vx_mps, vy_mps, vz_mps: give all or none",
        name, velocities));
  }
  ManoeuvreLog log;
  for (std::size_t row = 1; row < lines.size(); ++row) {
    if (lines[row].empty()) continue;
    const std::size_t line = row + 1;
    const std::vector<std::string_view> cells = CsvCells(lines[row]);
    if (cells.size() != header.size()) {
      return Status::Invalid(fmt::format("{}: line {}: has {} cells, the header {}", name, line,
                                         cells.size(), header.size()));
    }
    const auto number = [&](long c, double bound, const char* unit, double* v) -> Status {
      const std::string_view cell = cells[static_cast<std::size_t>(c)];
      const std::string_view what = header[static_cast<std::size_t>(c)];
      if (Status p = CsvNumber(cell, v); !p.ok()) {
        return Status::Invalid(fmt::format("{}: line {}: {}: {}", name, line, what, p.message()));
      }
      if (!(std::abs(*v) <= bound)) {
        return Status::Invalid(
            fmt::format("{}: line {}: {}: must be at most {:g} {} in magnitude "
                        "(got {})",
                        name, line, what, bound, unit, *v));
      }
      return {};
    };
    double t = 0.0;
    if (Status p = number(t_col, 1e7, "s", &t); !p.ok()) return p;
    if (!log.t.empty() && !(t > log.t.back())) {
      return Status::Invalid(
          fmt::format("{}: line {}: t_s must be strictly ascending ({} after {})", name, line, t,
                      log.t.back()));
    }
    log.t.push_back(t);
    for (std::size_t i = 0; i < 3; ++i) {
      double v = 0.0;
      if (Status p = number(pos[i], kMaxLoggedPosition, "m", &v); !p.ok()) return p;
      log.pos[i].push_back(v);
      if (velocities == 3) {
        if (Status p = number(vel[i], kMaxLoggedSpeed, "m/s", &v); !p.ok()) return p;
        log.vel[i].push_back(v);
      }
    }
  }
  if (log.t.size() < 2) {
    return Status::Invalid(fmt::format("{}: has {} sample{}, a manoeuvre needs at least two", name,
                                       log.t.size(), log.t.size() == 1 ? "" : "s"));
  }
  *out = std::move(log);
  return {};
}

Status ReadManoeuvreLog(Scenario* scenario) {
  ManoeuvreParams& m = scenario->manoeuvre;
  if (m.kind != ManoeuvreKind::kLogged || m.log.empty() || m.log_data) return {};
  std::string text;
  Status problem = ReadFileBounded(m.log, kManoeuvreLogInput.limit, kManoeuvreLogInput.what, &text);
  if (!problem.ok()) {
    return Status::Invalid(
        fmt::format("manoeuvre.log: {}: {}", EchoPath(m.log), problem.message()));
  }
  auto log = std::make_shared<ManoeuvreLog>();
  if (problem = ParseManoeuvreLog(m.log, text, log.get()); !problem.ok()) {
    return Status::Invalid("manoeuvre.log: " + problem.message());
  }
  m.log_data = std::move(log);
  return Validate(*scenario);
}

}  // namespace tandemtune
