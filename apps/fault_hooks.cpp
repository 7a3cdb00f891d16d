#include "fault_hooks.hpp"

#ifdef TANDEMTUNE_FAULT_HOOKS
#include <unistd.h>

#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#endif

namespace tandemtune::cli::fault {

#ifdef TANDEMTUNE_FAULT_HOOKS
namespace {
long long g_stop_after = -1;
long long g_pause_after = -1;
int g_kill_rank = -1;
long long g_kill_after = -1;
}  // namespace

void Arm() {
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

void OnPoint(long long done, int rank, std::atomic<bool>& stop) {
  if (g_stop_after >= 0 && done >= g_stop_after) stop = true;
  if (g_kill_rank == rank && done >= g_kill_after) std::raise(SIGKILL);
  // Hold the engine's report lock (so no other point is recorded) until a real signal arrives.
  if (g_pause_after >= 0 && done == g_pause_after) {
    std::fprintf(stderr, "tandemtune: paused after %lld points (TANDEMTUNE_FAULT_PAUSE_AFTER)\n",
                 done);
    while (!stop.load()) ::usleep(1000);
  }
}
#else
void Arm() {}
void OnPoint(long long, int, std::atomic<bool>&) {}
#endif

}  // namespace tandemtune::cli::fault
