// The generated follower law in a program of its own: no tandemtune library, only the header that
// `tandemtune export --controller follower_controller.hpp` wrote (docs/controller.md). It replays a
// CSV of sensor readings, one sample a line at the header's rate, through step() and writes the
// inner loop's commands and the status:
//
//   tandemtune export --model model.json --controller follower_controller.hpp --rate 250
//   c++ -std=c++11 -O2 -I. examples/controller/replay.cpp -o replay
//   ./replay < readings.csv > commands.csv
//
// readings.csv: a header line, then per sample force_x_N,force_y_N,force_z_N, accel_x_m_s2,
// accel_y_m_s2,accel_z_m_s2, vel_x_m_s,vel_y_m_s,vel_z_m_s, pos_x_m,pos_y_m,pos_z_m, payload_kg;
// for a far-end law then dir_x,dir_y,dir_z, dir_rate_x_1_s,dir_rate_y_1_s,dir_rate_z_1_s,
// far_accel_x_m_s2,far_accel_y_m_s2,far_accel_z_m_s2; with the pre-flight routine then
// rotor_rpm_mean,phase (0 ground, 1 hover, 2 climb). The header's inputs say which it has.
// commands.csv: roll_rad,pitch_rad,yaw_rad,rotor_rpm[,hover_rpm],status.
#include <cstdio>
#include <cstdlib>

#include "follower_controller.hpp"

// Not an unnamed namespace: its unused fallbacks would warn.
namespace replay {

using tandemtune::generated::follower_controller_inputs;
using tandemtune::generated::follower_controller_outputs;
typedef decltype(follower_controller_inputs().payload_kg) Real;  // float or double, as exported

// The optional inputs, where the header has them: how many columns they take, and their fill.
template <class I>
auto FarEnd(I* in, const double* v) -> decltype(in->dir[0], 0) {
  if (in != nullptr) {
    for (int i = 0; i < 3; ++i) {
      in->dir[i] = static_cast<Real>(v[i]);
      in->dir_rate_1_s[i] = static_cast<Real>(v[3 + i]);
      in->far_accel_m_s2[i] = static_cast<Real>(v[6 + i]);
    }
  }
  return 9;
}
inline int FarEnd(...) {
  return 0;
}
template <class I>
auto Routine(I* in, const double* v) -> decltype(in->phase, 0) {
  if (in != nullptr) {
    in->rotor_rpm_mean = static_cast<Real>(v[0]);
    in->phase = static_cast<std::uint32_t>(v[1]);
  }
  return 2;
}
inline int Routine(...) {
  return 0;
}
template <class O>
auto PrintHover(const O& out, int) -> decltype(out.hover_rpm, void()) {
  std::printf(",%.17g", static_cast<double>(out.hover_rpm));
}
template <class O>
void PrintHover(const O&, long) {}
template <class O>
auto HoverColumn(const O* out) -> decltype(out->hover_rpm, "hover_rpm,") {
  return "hover_rpm,";
}
inline const char* HoverColumn(...) {
  return "";
}

}  // namespace replay

int main() {
  using namespace replay;
  tandemtune::generated::follower_controller law;
  follower_controller_inputs in = {};
  const follower_controller_outputs* no_out = nullptr;
  const int far = FarEnd(static_cast<follower_controller_inputs*>(nullptr), nullptr);
  const int routine = Routine(static_cast<follower_controller_inputs*>(nullptr), nullptr);
  const int columns = 13 + far + routine;
  char line[8192];
  if (std::fgets(line, sizeof line, stdin) == nullptr) return 1;  // the header line
  std::printf("roll_rad,pitch_rad,yaw_rad,rotor_rpm,%sstatus\n", HoverColumn(no_out));
  double v[24];
  while (std::fgets(line, sizeof line, stdin) != nullptr) {
    const char* at = line;
    int n = 0;
    for (; n < columns; ++n) {
      char* end = nullptr;
      v[n] = std::strtod(at, &end);
      if (end == at) break;
      at = end;
      if (*at == ',') ++at;
    }
    if (n != columns) {
      std::fprintf(stderr, "replay: a line without %d numbers: %s", columns, line);
      return 2;
    }
    for (int i = 0; i < 3; ++i) {
      in.force_N[i] = static_cast<Real>(v[i]);
      in.accel_m_s2[i] = static_cast<Real>(v[3 + i]);
      in.vel_m_s[i] = static_cast<Real>(v[6 + i]);
      in.pos_m[i] = static_cast<Real>(v[9 + i]);
    }
    in.payload_kg = static_cast<Real>(v[12]);
    FarEnd(&in, v + 13);
    Routine(&in, v + 13 + far);
    const follower_controller_outputs out = law.step(in);
    std::printf("%.17g,%.17g,%.17g,%.17g", static_cast<double>(out.roll_rad),
                static_cast<double>(out.pitch_rad), static_cast<double>(out.yaw_rad),
                static_cast<double>(out.rotor_rpm));
    PrintHover(out, 0);
    std::printf(",%u\n", static_cast<unsigned>(law.status()));
  }
  return 0;
}
