// SIGINT and SIGTERM as the commands see them (long_run.hpp's Interruption) and, in the test build
// only, deterministic faults (docs/reliability.md): stop after N points, pause after N points until
// a real signal arrives, kill one MPI rank after N points. The hooks exist only in
// `tandemtune_test_hooks` (this file compiled with TANDEMTUNE_FAULT_HOOKS); in the released
// `tandemtune` they do nothing and no environment variable is read.
#include <unistd.h>

#include <atomic>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <cstring>

#include "cli_common.hpp"

namespace tandemtune::cli {
namespace {

std::atomic<bool> g_stop{false};
std::atomic<int> g_signal{0};
std::atomic<long long> g_points{0};
struct sigaction g_old_int, g_old_term;

extern "C" void OnSignal(int signal) {
  g_signal.store(signal);
  g_stop.store(true);
}

#ifdef TANDEMTUNE_FAULT_HOOKS
long long g_stop_after = -1;
long long g_pause_after = -1;
int g_kill_rank = -1;
long long g_kill_after = -1;

// Reads TANDEMTUNE_FAULT_STOP_AFTER, TANDEMTUNE_FAULT_PAUSE_AFTER and TANDEMTUNE_FAULT_KILL_RANK.
void ArmFaults() {
  const char* stop = std::getenv("TANDEMTUNE_FAULT_STOP_AFTER");
  g_stop_after = stop != nullptr ? std::atoll(stop) : -1;
  const char* pause = std::getenv("TANDEMTUNE_FAULT_PAUSE_AFTER");
  g_pause_after = pause != nullptr ? std::atoll(pause) : -1;
  g_kill_rank = -1;
  if (const char* kill = std::getenv("TANDEMTUNE_FAULT_KILL_RANK")) {  // "R:N"
    if (const char* colon = std::strchr(kill, ':')) {
      g_kill_rank = std::atoi(kill);
      g_kill_after = std::atoll(colon + 1);
    }
  }
}

// After the `done`-th computed point (of this rank): may set the stop, pause until it is set, or
// kill this rank.
void OnPoint(long long done, int rank) {
  if (g_stop_after >= 0 && done >= g_stop_after) g_stop = true;
  if (g_kill_rank == rank && done >= g_kill_after) std::raise(SIGKILL);
  // Hold the engine's report lock (so no other point is recorded) until a real signal arrives.
  if (g_pause_after >= 0 && done == g_pause_after) {
    std::fprintf(stderr, "tandemtune: paused after %lld points (TANDEMTUNE_FAULT_PAUSE_AFTER)\n",
                 done);
    while (!g_stop.load()) ::usleep(1000);
  }
}
#else
void ArmFaults() {}
void OnPoint(long long, int) {}
#endif

}  // namespace

Interruption::Interruption() {
  g_stop = false;
  g_signal = 0;
  g_points = 0;
  ArmFaults();
  struct sigaction action {};
  action.sa_handler = OnSignal;
  sigemptyset(&action.sa_mask);
  sigaction(SIGINT, &action, &g_old_int);
  sigaction(SIGTERM, &action, &g_old_term);
}

Interruption::~Interruption() {
  sigaction(SIGINT, &g_old_int, nullptr);
  sigaction(SIGTERM, &g_old_term, nullptr);
}

StopToken Interruption::token() const {
  return StopToken(&g_stop);
}

void Interruption::CountPoint() {
  OnPoint(++g_points, World().rank());
}

int Interruption::exit_code() const {
  return g_signal.load() == SIGTERM ? 143 : 130;
}

}  // namespace tandemtune::cli
