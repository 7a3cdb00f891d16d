#include "tandemtune/core/state_layout.hpp"

#include "tandemtune/core/vehicle.hpp"

namespace tandemtune {

StateLayout::StateLayout(std::size_t size, std::vector<StateBlock> blocks,
                         std::vector<SignalInfo> signals)
    : size_(size), blocks_(std::move(blocks)), signals_(std::move(signals)) {
  leader_ = Block("leader").offset;
  follower_ = Block("follower").offset;
}

const StateBlock& StateLayout::Block(std::string_view name) const {
  static const StateBlock kNone{};
  for (const StateBlock& b : blocks_) {
    if (b.name == name) return b;
  }
  return kNone;
}

std::size_t StateLayout::leader_height() const {
  return leader_ + vehicle_state::kPos + 2;
}

std::size_t StateLayout::follower_height() const {
  return follower_ + vehicle_state::kPos + 2;
}

std::size_t StateLayout::FindSignal(std::string_view name) const {
  for (std::size_t i = 0; i < signals_.size(); ++i) {
    if (signals_[i].name == name) return i;
  }
  return signals_.size();
}

}  // namespace tandemtune
