// MPI for the long jobs: initialised only when the process was started by an MPI
// launcher (mpirun, mpiexec, srun), so a plain `tandemtune` call never pays MPI's start-up. Without
// MPI (built with -DTANDEMTUNE_MPI=OFF, or not launched) the world is one rank and every call here
// is trivial.
#pragma once

#include <string>
#include <vector>

namespace tandemtune::cli {

struct World {
  int rank = 0;
  int size = 1;
  bool active = false;  ///< MPI was initialised
  bool root() const { return rank == 0; }
};

/// The process's world (valid after InitWorld).
const World& GetWorld();

/// Initialises MPI when an MPI launcher started the process; call once from main.
void InitWorld(int* argc, char*** argv);
/// Finalises MPI if it was initialised.
void FinalizeWorld();

/// Every rank's string, in rank order, on every rank.
std::vector<std::string> AllGather(const std::string& mine);
/// `text` of rank 0, on every rank.
std::string Broadcast(const std::string& text);
/// True on every rank when `flag` is true on any rank.
bool AnyRank(bool flag);
/// The sum of `value` over all ranks, on every rank.
long long SumRanks(long long value);

}  // namespace tandemtune::cli
