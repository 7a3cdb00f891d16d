// Where the work of a long job runs: one process, or several ranks that share it (MPI, in the
// optional target tandemtune::mpi). The stages batch their items by index over the ranks and gather
// every record on every rank (docs/cluster.md), so the results are the same bytes for any rank
// count.
#pragma once

#include <string>
#include <vector>

namespace tandemtune {

class Distributor {
 public:
  virtual ~Distributor() = default;
  virtual int rank() const = 0;
  virtual int size() const = 0;
  bool root() const { return rank() == 0; }
  /// Every rank's string, in rank order, on every rank.
  virtual std::vector<std::string> AllGather(const std::string& mine) = 0;
  /// Rank 0's text on every rank.
  virtual std::string Broadcast(const std::string& text) = 0;
  /// True on every rank when `flag` is true on any rank.
  virtual bool AnyRank(bool flag) = 0;
  /// The sum over the ranks, on every rank.
  virtual long long Sum(long long value) = 0;
};

/// One process: rank 0 of 1.
class SingleProcess final : public Distributor {
 public:
  int rank() const override { return 0; }
  int size() const override { return 1; }
  std::vector<std::string> AllGather(const std::string& mine) override { return {mine}; }
  std::string Broadcast(const std::string& text) override { return text; }
  bool AnyRank(bool flag) override { return flag; }
  long long Sum(long long value) override { return value; }
};

/// A process-wide SingleProcess, the default of every job.
Distributor& OneProcess();

}  // namespace tandemtune
