#include "tandemtune/core/linear_ports.hpp"

#include <array>

namespace tandemtune {
namespace {

constexpr std::array<PortInfo, port::kInputs> kInputs = {{
    {"follower_collective", "rpm", "added to the follower law's collective command"},
    {"follower_pitch", "rad", "added to the follower law's pitch command (the x axis)"},
    {"follower_roll", "rad", "added to the follower law's roll command (the y axis)"},
    {"leader_collective", "rpm", "added to the leader law's collective command"},
    {"reference_z", "m", "added to the leader's target height"},
    {"force_x", "N", "added to the follower's force reading (a sensor bias or noise)"},
    {"force_y", "N", "added to the follower's force reading (a sensor bias or noise)"},
    {"force_z", "N", "added to the follower's force reading (a sensor bias or noise)"},
    {"wind_x", "m/s", "the air's velocity, through disturbance.wind.drag and beam_drag"},
    {"wind_y", "m/s", "the air's velocity, through disturbance.wind.drag and beam_drag"},
    {"wind_z", "m/s", "the air's velocity, through disturbance.wind.drag and beam_drag"},
}};

constexpr std::array<PortInfo, port::kOutputs> kOutputs = {{
    {"follower_collective_cmd", "rpm", "the follower law's collective command"},
    {"follower_pitch_cmd", "rad", "the follower law's pitch command"},
    {"follower_roll_cmd", "rad", "the follower law's roll command"},
    {"leader_collective_cmd", "rpm", "the leader law's collective command"},
    {"err_z", "m", "Err_z = z_L - z_F"},
    {"leader_z", "m", "the leader's height"},
    {"follower_z", "m", "the follower's height"},
}};

constexpr std::array<LoopInfo, 4> kLoops = {{
    {"follower_z", "the follower's vertical loop, broken at its law's collective command",
     port::kFollowerCollective, port::kFollowerCollectiveCmd},
    {"follower_x", "the follower's x loop, broken at its law's pitch command", port::kFollowerPitch,
     port::kFollowerPitchCmd},
    {"follower_y", "the follower's y loop, broken at its law's roll command", port::kFollowerRoll,
     port::kFollowerRollCmd},
    {"leader_z", "the leader's vertical loop, broken at its collective command",
     port::kLeaderCollective, port::kLeaderCollectiveCmd},
}};

template <class List>
int Find(const List& list, std::string_view name) {
  for (std::size_t i = 0; i < list.size(); ++i) {
    if (list[i].name == name) return static_cast<int>(i);
  }
  return -1;
}

}  // namespace

std::span<const PortInfo> LinearInputs() {
  return kInputs;
}
std::span<const PortInfo> LinearOutputs() {
  return kOutputs;
}
std::span<const LoopInfo> LinearLoops() {
  return kLoops;
}
int FindInput(std::string_view name) {
  return Find(kInputs, name);
}
int FindOutput(std::string_view name) {
  return Find(kOutputs, name);
}
int FindLoop(std::string_view name) {
  return Find(kLoops, name);
}

}  // namespace tandemtune
