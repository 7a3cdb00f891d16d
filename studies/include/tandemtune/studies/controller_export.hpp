// The follower's whole law as flight code (docs/controller.md): one self-contained C++11 header
// holding the admittance law discretised at a sample rate, with the schedule of every tuned gain,
// a reset, a step from the sensor readings to the inner loop's commands, and a status. Laws with a
// generated form: `force` (the article's), `force_washout`, `far_end` and `far_end_integral`; the
// position benchmark is refused by name; the pre-flight routine, where the scenario has one, is a
// state machine before the climb. sil.hpp flies the result.
#pragma once

#include <string>

#include "tandemtune/core/scenario.hpp"
#include "tandemtune/fit/schedule_model.hpp"

namespace tandemtune {

struct ControllerExportOptions {
  double rate_hz = 250.0;         ///< the controller's sample rate [Hz]
  bool single_precision = false;  ///< float arithmetic throughout instead of double
  /// The controller's class name, its namespace's and include guard's (a C identifier, not a
  /// keyword); its schedules are `<name>_schedule…` beside it.
  std::string name = "follower_controller";
};

/// What an export refused: the field of the request it names ("rate_hz", "name", "law",
/// "model"), which each front end spells its own way, and the one-line message.
struct ControllerExportProblem {
  std::string field;
  std::string message;
  explicit operator bool() const { return !message.empty(); }
};

/// The slowest rate that keeps every filter of the law below the Nyquist frequency: its fastest
/// rate λ [1/s] (the derivative filter N, the washout ω_w) must satisfy λ < π f_s [Hz].
double MinimumControllerRate(const Scenario& scenario);
/// The rate below which the law's fastest filter has fewer than two samples per time constant
/// (λ / f_s > 0.5: `export` warns) [Hz].
double RecommendedControllerRate(const Scenario& scenario);

/// The header's text for `scenario`'s follower law with the gains of `set` scheduled (set.gains:
/// follower.p_z and/or follower.d_z over payload.mass; every other gain is the scenario's), or a
/// problem: a law without a generated form, a schedule tuned for another
/// law or coupling (as its provenance names them), a gain the generated law does not schedule, a
/// rate at or below MinimumControllerRate, a bad name.
ControllerExportProblem ExportController(const Scenario& scenario, const ScheduleSet& set,
                                         const ControllerExportOptions& options, std::string* text);

}  // namespace tandemtune
