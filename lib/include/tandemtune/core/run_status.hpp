// How a closed-loop run ended (docs/model.md §5, §12): the status vocabulary every table, record
// and report uses, and a departure, the status and static reason of a state that left what a run
// may do.
#pragma once

namespace tandemtune {

/// kOk: the run reached its horizon inside every limit. kDiverged: the closed loop itself left the
/// valid region (docs/model.md §5). kTilted: the physical beam's tilt from the horizontal exceeded
/// acceptance.max_tilt. kStalled: the leader did not cover acceptance.min_progress of its
/// reference's displacement by the horizon. kIntegrationFailed: a fixed-step integrator went
/// unstable where a smaller step does not, down to the smallest step it retries (a numerical
/// failure, not a physical one; the reason names the remedy). kFailed: CVODE gave up. kStopped:
/// the caller's StopToken asked to stop; such a run is never a result.
enum class RunStatus { kOk, kDiverged, kFailed, kStopped, kIntegrationFailed, kTilted, kStalled };
/// "ok", "diverged", "failed", "stopped", "integration_failed", "tilted", "stalled"
const char* ToString(RunStatus status);

/// Why a state is outside what a run may do: a status that is not ok and its static reason; empty
/// (reason null) when the state is inside.
struct Departure {
  RunStatus status = RunStatus::kOk;
  const char* reason = nullptr;
  explicit operator bool() const { return reason != nullptr; }
};

/// Whether a status ends a run before its horizon because of a state it reached (diverged or
/// tilted), which a fixed-step integrator's own instability can also cause (Simulate retries it).
inline bool IsDeparture(RunStatus status) {
  return status == RunStatus::kDiverged || status == RunStatus::kTilted;
}

}  // namespace tandemtune
