// The MPI implementation of the pipeline's Distributor (optional target tandemtune::mpi, built when
// MPI is found). MPI is initialised only when an MPI launcher (mpirun, mpiexec, srun) started the
// process, so a plain call never pays MPI's start-up.
#pragma once

#include "tandemtune/engine/distributor.hpp"

namespace tandemtune {

class MpiDistributor final : public Distributor {
 public:
  /// Initialises MPI (MPI_THREAD_FUNNELED: the OpenMP threads do no MPI) when a launcher started
  /// the process; otherwise the world is rank 0 of 1.
  MpiDistributor(int* argc, char*** argv);
  ~MpiDistributor() override;  ///< finalises MPI if it was initialised
  MpiDistributor(const MpiDistributor&) = delete;
  MpiDistributor& operator=(const MpiDistributor&) = delete;

  bool active() const { return active_; }
  int rank() const override { return rank_; }
  int size() const override { return size_; }
  std::vector<std::string> AllGather(const std::string& mine) override;
  std::string Broadcast(const std::string& text) override;
  bool AnyRank(bool flag) override;
  long long Sum(long long value) override;

 private:
  bool active_ = false;
  int rank_ = 0, size_ = 1;
};

/// True when the environment shows an MPI launcher started the process (Open MPI's mpirun, PMI,
/// PMIx).
bool StartedByMpiLauncher();

}  // namespace tandemtune
