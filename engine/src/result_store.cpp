#include "tandemtune/engine/result_store.hpp"

#include <fmt/format.h>

#include "tandemtune/core/text.hpp"

namespace tandemtune {

Distributor& OneProcess() {
  static SingleProcess one;
  return one;
}

std::string MemoryStore::Append(std::string_view record) {
  records_.emplace_back(record);
  return {};
}

std::string FileStore::Open(const std::string& path, const std::string& key, bool fresh,
                            std::size_t max_records, Distributor& distributor) {
  path_ = path;
  root_ = distributor.root();
  records_.clear();
  warnings_.clear();
  // A record line is at most ~300 bytes (11 numbers as %.17g and a checksum).
  const std::size_t max_bytes = 4096 + 512 * max_records;
  std::string problem;
  if (root_) {
    problem = file_.Open(path, key, fresh, max_bytes);
    if (problem.empty() && file_.dropped() > 0) {
      warnings_.push_back(fmt::format(
          "{}: {} records failed their checksum (the first on line {}); their work is done again",
          EchoPath(path), file_.dropped(), file_.first_dropped_line()));
    }
  }
  problem = distributor.Broadcast(problem);
  if (!problem.empty()) return problem;
  std::string joined;
  for (const std::string& r : file_.records()) joined += r + "\n";
  joined = distributor.Broadcast(joined);
  for (std::size_t start = 0, end; (end = joined.find('\n', start)) != std::string::npos;
       start = end + 1) {
    records_.push_back(joined.substr(start, end - start));
  }
  return {};
}

std::string FileStore::Append(std::string_view record) {
  return root_ ? file_.Append(record) : std::string();
}

void FileStore::Remove() {
  if (root_) file_.Remove();
}

}  // namespace tandemtune
