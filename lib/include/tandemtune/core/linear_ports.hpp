// The named inputs and outputs of the linearised closed loop (docs/analysis.md): where a signal is
// injected into the loop and where one is read, so that the loop can be broken at a command and
// its frequency responses taken. Each input is added at one point of the right-hand side
// (closed_loop.hpp's PortDerivatives); at u = 0 the right-hand side is Derivatives' own.
#pragma once

#include <cstddef>
#include <span>
#include <string_view>

namespace tandemtune {

namespace port {

/// The inputs, in the order of u.
enum Input : std::size_t {
  kFollowerCollective,  ///< added to the follower law's collective command Δω_F [rpm]
  kFollowerPitch,       ///< added to its pitch command θ^d (the x axis) [rad]
  kFollowerRoll,        ///< added to its roll command φ^d (the y axis) [rad]
  kLeaderCollective,    ///< added to the leader law's collective command [rpm]
  kReferenceZ,          ///< added to the leader's target height r_target,z [m]
  kForceX,              ///< added to the follower's force reading, as a sensor bias [N]
  kForceY,
  kForceZ,
  kWindX,  ///< the air's velocity through the drags c (docs/model.md §11) [m/s]
  kWindY,
  kWindZ,
  kInputs
};

/// The outputs, in the order of y.
enum Output : std::size_t {
  kFollowerCollectiveCmd,  ///< the follower law's collective command, before its input [rpm]
  kFollowerPitchCmd,       ///< its pitch command [rad]
  kFollowerRollCmd,        ///< its roll command [rad]
  kLeaderCollectiveCmd,    ///< the leader law's collective command [rpm]
  kErrZ,                   ///< Err_z = z_L − z_F [m]
  kLeaderZ,                ///< z_L [m]
  kFollowerZ,              ///< z_F [m]
  kOutputs
};

}  // namespace port

/// A named input or output: its name, its unit and what it is.
struct PortInfo {
  std::string_view name, unit, description;
};

/// The inputs and outputs, in the order of port::Input and port::Output.
std::span<const PortInfo> LinearInputs();
std::span<const PortInfo> LinearOutputs();

/// A loop that can be broken: its name, the input added at the break and the output read there
/// (the same command before and after the break).
struct LoopInfo {
  std::string_view name, description;
  port::Input input;
  port::Output output;
};
std::span<const LoopInfo> LinearLoops();

/// The index of a named input, output or loop; -1 if none has the name.
int FindInput(std::string_view name);
int FindOutput(std::string_view name);
int FindLoop(std::string_view name);

}  // namespace tandemtune
