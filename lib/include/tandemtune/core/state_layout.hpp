// The state layout of a composed closed loop: where each part's block sits in the state vector, and
// the named signals the system offers (positions, Err_z, sensor readings …). Metrics, divergence
// checks, the time-series CSV, the benchmarks and the bindings ask it instead of indexing offsets
// of their own. One constant layout per composition (closed_loop.hpp builds them).
#pragma once

#include <cstddef>
#include <span>
#include <string>
#include <string_view>
#include <vector>

namespace tandemtune {

/// One part's block of the state vector.
struct StateBlock {
  std::string name;  ///< "leader", "follower", "reference", "sensor", "follower_law", …
  std::size_t offset = 0;
  std::size_t size = 0;
};

/// One signal of the system: a state component, or something computed from the state.
struct SignalInfo {
  std::string name;  ///< CSV column and binding name, unit last: "leader_z_m", "err_z_m"
  std::string unit;  ///< "m", "m/s", "rad", "N", "rpm"
};

class StateLayout {
 public:
  StateLayout(std::size_t size, std::vector<StateBlock> blocks, std::vector<SignalInfo> signals);

  std::size_t size() const { return size_; }
  const std::vector<StateBlock>& blocks() const { return blocks_; }
  /// The block of this name; its size is 0 when the system has none.
  const StateBlock& Block(std::string_view name) const;

  /// The start of the leader's and the follower's vehicle blocks (vehicle.hpp's vehicle_state).
  std::size_t leader() const { return leader_; }
  std::size_t follower() const { return follower_; }
  /// The height z of each vehicle: Err_z = z_L − z_F (docs/model.md §5).
  std::size_t leader_height() const;
  std::size_t follower_height() const;

  /// The signals EvaluateSignals computes, in its order.
  const std::vector<SignalInfo>& signals() const { return signals_; }
  /// The index of a signal by name, or signals().size().
  std::size_t FindSignal(std::string_view name) const;

 private:
  std::size_t size_;
  std::vector<StateBlock> blocks_;
  std::vector<SignalInfo> signals_;
  std::size_t leader_ = 0, follower_ = 0;
};

}  // namespace tandemtune
