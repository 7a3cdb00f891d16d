// A request to stop long work (a signal, a caller's cancel button): polled by the integrators
// between output samples and by the engines between points. The library holds no global flag; the
// caller owns the atomic and passes a token.
#pragma once

#include <atomic>

namespace tandemtune {

class StopToken {
 public:
  /// A token that never asks to stop.
  StopToken() = default;
  explicit StopToken(const std::atomic<bool>* flag) : flag_(flag) {}
  bool stop_requested() const { return flag_ != nullptr && flag_->load(std::memory_order_relaxed); }

 private:
  const std::atomic<bool>* flag_ = nullptr;
};

}  // namespace tandemtune
