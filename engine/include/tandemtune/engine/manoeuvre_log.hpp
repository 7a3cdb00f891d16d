// A logged manoeuvre's CSV (docs/model.md §3, "A logged manoeuvre"): the leader's reference or
// measured position per axis at ascending times, and optionally its velocity. The front ends read
// it once the scenario names it (LoadScenario, the Python module); the core interpolates it.
#pragma once

#include <string>
#include <string_view>

#include "tandemtune/core/scenario.hpp"
#include "tandemtune/core/status.hpp"
#include "tandemtune/engine/file_io.hpp"

namespace tandemtune {

inline constexpr InputKind kManoeuvreLogInput{kTableBytes, "a manoeuvre log"};
/// The largest position a manoeuvre log may hold, as manoeuvre.target's bound [m].
inline constexpr double kMaxLoggedPosition = 400.0;
/// The largest speed [m/s]: faster is no flight of these vehicles.
inline constexpr double kMaxLoggedSpeed = 100.0;

/// Parses the CSV `text` of the file `file`: the column t_s, the position x_m, y_m, z_m (or
/// simulate's leader_x_m, leader_y_m, leader_z_m) and optionally all three velocities vx_mps,
/// vy_mps, vz_mps (or leader_vx_mps, …), other columns ignored. Times strictly ascending, at least
/// two rows, every value a number within its bound. Ok, or invalid with one line naming the file,
/// the line and what is wrong.
Status ParseManoeuvreLog(const std::string& file, std::string_view text, ManoeuvreLog* out);

/// Reads and parses the log *scenario's manoeuvre.log names, when its kind is logged and it is not
/// read yet, and validates the scenario with it (it must cover the run). Ok (nothing to read, or
/// read), or invalid naming the file.
Status ReadManoeuvreLog(Scenario* scenario);

}  // namespace tandemtune
