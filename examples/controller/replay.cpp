// The generated follower law in a program of its own: no tandemtune library, only the header that
// `tandemtune export --controller follower_controller.hpp` wrote (docs/controller.md). It replays a
// CSV of sensor readings, one sample a line at the header's rate, through step() and writes the
// inner loop's commands and the status:
//
//   tandemtune export --model model.json --controller follower_controller.hpp --rate 250
//   c++ -std=c++11 -O2 -I. examples/controller/replay.cpp -o replay
//   ./replay < readings.csv > commands.csv
//
// readings.csv: a header line, then force_x_N,force_y_N,force_z_N, accel_x_m_s2,accel_y_m_s2,
// accel_z_m_s2, vel_x_m_s,vel_y_m_s,vel_z_m_s, pos_x_m,pos_y_m,pos_z_m, payload_kg.
// commands.csv: roll_rad,pitch_rad,yaw_rad,rotor_rpm,status.
#include <cstdio>

#include "follower_controller.hpp"

int main() {
  using tandemtune::generated::follower_controller;
  follower_controller law;
  tandemtune::generated::follower_controller_inputs in;
  typedef decltype(in.payload_kg) Real;  // float or double, as exported
  char line[4096];
  if (std::fgets(line, sizeof line, stdin) == nullptr) return 1;  // the header line
  std::printf("roll_rad,pitch_rad,yaw_rad,rotor_rpm,status\n");
  double v[13];
  while (std::fgets(line, sizeof line, stdin) != nullptr) {
    if (std::sscanf(line, "%lf,%lf,%lf,%lf,%lf,%lf,%lf,%lf,%lf,%lf,%lf,%lf,%lf", &v[0], &v[1],
                    &v[2], &v[3], &v[4], &v[5], &v[6], &v[7], &v[8], &v[9], &v[10], &v[11],
                    &v[12]) != 13) {
      std::fprintf(stderr, "replay: a line without 13 numbers: %s", line);
      return 2;
    }
    for (int i = 0; i < 3; ++i) {
      in.force_N[i] = static_cast<Real>(v[i]);
      in.accel_m_s2[i] = static_cast<Real>(v[3 + i]);
      in.vel_m_s[i] = static_cast<Real>(v[6 + i]);
      in.pos_m[i] = static_cast<Real>(v[9 + i]);
    }
    in.payload_kg = static_cast<Real>(v[12]);
    const tandemtune::generated::follower_controller_outputs out = law.step(in);
    std::printf("%.17g,%.17g,%.17g,%.17g,%u\n", static_cast<double>(out.roll_rad),
                static_cast<double>(out.pitch_rad), static_cast<double>(out.yaw_rad),
                static_cast<double>(out.rotor_rpm), static_cast<unsigned>(law.status()));
  }
  return 0;
}
