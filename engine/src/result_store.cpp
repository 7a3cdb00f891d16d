#include "tandemtune/engine/result_store.hpp"

#include <fmt/format.h>

#include "tandemtune/core/text.hpp"

namespace tandemtune {
namespace {

// Rank 0's status on every rank: its code (one digit) and its message, broadcast as one text.
Status Broadcast(Distributor& distributor, const Status& status) {
  const std::string text = distributor.Broadcast(
      status.ok() ? std::string()
                  : fmt::format("{}{}", static_cast<int>(status.code()), status.message()));
  if (text.empty()) return {};
  const std::string message = text.substr(1);
  switch (static_cast<Status::Code>(text[0] - '0')) {
    case Status::Code::kInvalid:
      return Status::Invalid(message);
    case Status::Code::kInterrupted:
      return Status::Interrupted(message);
    default:
      return Status::Failed(message);
  }
}

}  // namespace

Distributor& OneProcess() {
  static SingleProcess one;
  return one;
}

Status MemoryStore::Append(std::string_view record) {
  records_.emplace_back(record);
  return {};
}

Status FileStore::Open(const std::string& path, const std::string& key, bool fresh,
                       std::size_t max_records, Distributor& distributor) {
  path_ = path;
  root_ = distributor.root();
  records_.clear();
  warnings_.clear();
  // A record line is at most ~300 bytes (11 numbers as %.17g and a checksum).
  const std::size_t max_bytes = 4096 + 512 * max_records;
  Status problem;
  if (root_) {
    problem = file_.Open(path, key, fresh, max_bytes);
    if (problem.ok() && file_.dropped() > 0) {
      warnings_.push_back(fmt::format(
          "{}: {} records failed their checksum (the first on line {}); their work is done again",
          EchoPath(path), file_.dropped(), file_.first_dropped_line()));
    }
  }
  problem = Broadcast(distributor, problem);
  if (!problem.ok()) return problem;
  std::string joined;
  for (const std::string& r : file_.records()) joined += r + "\n";
  joined = distributor.Broadcast(joined);
  for (std::size_t start = 0, end; (end = joined.find('\n', start)) != std::string::npos;
       start = end + 1) {
    records_.push_back(joined.substr(start, end - start));
  }
  return {};
}

Status FileStore::Append(std::string_view record) {
  return root_ ? file_.Append(record) : Status();
}

void FileStore::Remove() {
  if (root_) file_.Remove();
}

}  // namespace tandemtune
