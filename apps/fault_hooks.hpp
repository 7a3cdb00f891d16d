// Deterministic faults for the tests (docs/reliability.md): stop after N points, pause after N
// points until a real signal arrives, kill one MPI rank after N points. They exist only in the test
// build `tandemtune_test_hooks` (fault_hooks.cpp compiled with TANDEMTUNE_FAULT_HOOKS); in the
// released `tandemtune` every function here does nothing and no environment variable is read.
#pragma once

#include <atomic>

namespace tandemtune::cli::fault {

/// Reads TANDEMTUNE_FAULT_STOP_AFTER, TANDEMTUNE_FAULT_PAUSE_AFTER and TANDEMTUNE_FAULT_KILL_RANK.
void Arm();
/// After the `done`-th computed point (of this rank): may set `stop`, pause until `stop` is set,
/// or kill this rank.
void OnPoint(long long done, int rank, std::atomic<bool>& stop);

}  // namespace tandemtune::cli::fault
