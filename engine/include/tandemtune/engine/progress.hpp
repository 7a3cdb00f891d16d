// How a long job reports how far it is: a sink the caller implements (the CLI draws a bar on a
// terminal; the Python module calls back). Called from one thread at a time.
#pragma once

#include <cstddef>
#include <string_view>

namespace tandemtune {

class ProgressSink {
 public:
  virtual ~ProgressSink() = default;
  /// A stage starts: `total` items, `done` of them already (resumed).
  virtual void Begin(std::string_view label, std::size_t total, std::size_t done,
                     std::string_view unit) = 0;
  virtual void Advance() = 0;
  virtual void End() = 0;
};

}  // namespace tandemtune
