// Where a long job keeps the results it has finished, so that a rerun resumes (docs/optimize.md):
// an interface, a file implementation (the checkpoint beside the output, shared across ranks) and a
// memory implementation (no resume; for library callers and tests).
#pragma once

#include <cstddef>
#include <string>
#include <string_view>
#include <vector>

#include "tandemtune/core/status.hpp"
#include "tandemtune/engine/checkpoint.hpp"
#include "tandemtune/engine/distributor.hpp"

namespace tandemtune {

class ResultStore {
 public:
  virtual ~ResultStore() = default;
  /// The records a previous run left, in the order they were written (on every rank).
  virtual const std::vector<std::string>& records() const = 0;
  /// Keeps one more record; ok, or failed with why it could not (the disk).
  virtual Status Append(std::string_view record) = 0;
  /// The job is done: forget what was kept.
  virtual void Remove() = 0;
  /// How messages name the store ("t.csv.checkpoint").
  virtual std::string name() const = 0;
  /// One-line warnings about records dropped when the store was opened.
  virtual const std::vector<std::string>& warnings() const = 0;
};

/// Keeps nothing across runs.
class MemoryStore final : public ResultStore {
 public:
  const std::vector<std::string>& records() const override { return records_; }
  Status Append(std::string_view record) override;
  void Remove() override { records_.clear(); }
  std::string name() const override { return "memory"; }
  const std::vector<std::string>& warnings() const override { return warnings_; }

 private:
  std::vector<std::string> records_, warnings_;
};

/// The checkpoint file (checkpoint.hpp), shared across the ranks of `distributor`: rank 0 reads and
/// writes it and sends the others its records, or its refusal.
class FileStore final : public ResultStore {
 public:
  /// Opens `path` for run `key` (CheckpointFile::Open); `max_records` bounds the read (512 bytes a
  /// record). Ok, or one line naming the file and the problem (CheckpointFile::Open's), the same
  /// on every rank.
  Status Open(const std::string& path, const std::string& key, bool fresh, std::size_t max_records,
              Distributor& distributor = OneProcess());
  const std::vector<std::string>& records() const override { return records_; }
  Status Append(std::string_view record) override;
  void Remove() override;
  std::string name() const override { return path_; }
  const std::vector<std::string>& warnings() const override { return warnings_; }

 private:
  std::string path_;
  CheckpointFile file_;
  bool root_ = true;
  std::vector<std::string> records_, warnings_;
};

}  // namespace tandemtune
