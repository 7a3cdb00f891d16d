#include "distributed.hpp"

#include <cstdlib>

#ifdef TANDEMTUNE_HAVE_MPI
#include <mpi.h>
#endif

namespace tandemtune::cli {
namespace {

World g_world;

// The environment variables MPI launchers set: Open MPI's mpirun, PMI (MPICH, srun --mpi=pmi2) and
// PMIx (srun --mpi=pmix, Open MPI 5).
bool StartedByLauncher() {
  for (const char* name : {"OMPI_COMM_WORLD_SIZE", "PMI_SIZE", "PMI_RANK", "PMIX_RANK"}) {
    if (std::getenv(name) != nullptr) return true;
  }
  return false;
}

}  // namespace

const World& GetWorld() {
  return g_world;
}

void InitWorld(int* argc, char*** argv) {
#ifdef TANDEMTUNE_HAVE_MPI
  if (!StartedByLauncher()) return;
  int provided = 0;
  MPI_Init_thread(argc, argv, MPI_THREAD_FUNNELED, &provided);  // OpenMP threads do no MPI
  MPI_Comm_rank(MPI_COMM_WORLD, &g_world.rank);
  MPI_Comm_size(MPI_COMM_WORLD, &g_world.size);
  g_world.active = true;
#else
  (void)argc;
  (void)argv;
  (void)StartedByLauncher;
#endif
}

void FinalizeWorld() {
#ifdef TANDEMTUNE_HAVE_MPI
  if (g_world.active) MPI_Finalize();
  g_world.active = false;
#endif
}

std::vector<std::string> AllGather(const std::string& mine) {
#ifdef TANDEMTUNE_HAVE_MPI
  if (g_world.active && g_world.size > 1) {
    const int length = static_cast<int>(mine.size());
    std::vector<int> lengths(static_cast<std::size_t>(g_world.size)), offsets(lengths.size());
    MPI_Allgather(&length, 1, MPI_INT, lengths.data(), 1, MPI_INT, MPI_COMM_WORLD);
    int total = 0;
    for (std::size_t r = 0; r < lengths.size(); ++r) {
      offsets[r] = total;
      total += lengths[r];
    }
    std::string all(static_cast<std::size_t>(total), '\0');
    MPI_Allgatherv(mine.data(), length, MPI_CHAR, all.data(), lengths.data(), offsets.data(),
                   MPI_CHAR, MPI_COMM_WORLD);
    std::vector<std::string> out;
    for (std::size_t r = 0; r < lengths.size(); ++r) {
      out.push_back(
          all.substr(static_cast<std::size_t>(offsets[r]), static_cast<std::size_t>(lengths[r])));
    }
    return out;
  }
#endif
  return {mine};
}

std::string Broadcast(const std::string& text) {
#ifdef TANDEMTUNE_HAVE_MPI
  if (g_world.active && g_world.size > 1) {
    int length = static_cast<int>(text.size());
    MPI_Bcast(&length, 1, MPI_INT, 0, MPI_COMM_WORLD);
    std::string out = text;
    out.resize(static_cast<std::size_t>(length));
    MPI_Bcast(out.data(), length, MPI_CHAR, 0, MPI_COMM_WORLD);
    return out;
  }
#endif
  return text;
}

bool AnyRank(bool flag) {
#ifdef TANDEMTUNE_HAVE_MPI
  if (g_world.active && g_world.size > 1) {
    int mine = flag ? 1 : 0, any = 0;
    MPI_Allreduce(&mine, &any, 1, MPI_INT, MPI_LOR, MPI_COMM_WORLD);
    return any != 0;
  }
#endif
  return flag;
}

}  // namespace tandemtune::cli

namespace tandemtune::cli {

long long SumRanks(long long value) {
#ifdef TANDEMTUNE_HAVE_MPI
  if (g_world.active && g_world.size > 1) {
    long long sum = 0;
    MPI_Allreduce(&value, &sum, 1, MPI_LONG_LONG, MPI_SUM, MPI_COMM_WORLD);
    return sum;
  }
#endif
  return value;
}

}  // namespace tandemtune::cli
