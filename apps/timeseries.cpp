#include "timeseries.hpp"

#include <fmt/format.h>

#include <cmath>
#include <iterator>

#include "tandemtune/dynamics.hpp"

namespace tandemtune::cli {

CsvTimeSeries::CsvTimeSeries(const Model& model, std::size_t expected_rows) : model_(model) {
  text_.reserve((expected_rows + 1) * 900);
  text_ += "t_s";
  for (const char* who : {"leader", "follower"})
    for (const char* axis : {"x", "y", "z"}) text_ += fmt::format(",{}_{}_m", who, axis);
  for (const char* who : {"leader", "follower"})
    for (const char* axis : {"x", "y", "z"}) text_ += fmt::format(",{}_v{}_mps", who, axis);
  for (const char* who : {"leader", "follower"})
    for (const char* angle : {"roll", "pitch", "yaw"})
      text_ += fmt::format(",{}_{}_rad", who, angle);
  for (const char* axis : {"x", "y", "z"}) text_ += fmt::format(",contact_force_{}_N", axis);
  text_ += ",err_z_m";
  for (const char* who : {"leader", "follower"})
    for (int i = 1; i <= 4; ++i) text_ += fmt::format(",{}_rotor{}_rpm", who, i);
  text_ += '\n';
}

void CsvTimeSeries::OnSample(std::size_t /*k*/, double t, std::span<const double> x) {
  namespace ps = paper_state;
  auto put = [this](double v) { fmt::format_to(std::back_inserter(text_), ",{:.17g}", v); };
  fmt::format_to(std::back_inserter(text_), "{:.17g}", t);
  for (std::size_t block : {ps::kPos, ps::kVel, ps::kEuler})
    for (std::size_t vehicle : {ps::kLeader, ps::kFollower})
      for (std::size_t i = 0; i < 3; ++i) put(x[vehicle + block + i]);
  double force[3];
  dynamics::ContactForce(model_, x.data(), force);
  for (double f : force) put(f);
  put(x[ps::kLeader + ps::kPos + 2] - x[ps::kFollower + ps::kPos + 2]);
  for (std::size_t vehicle : {ps::kLeader, ps::kFollower})
    for (std::size_t i = 0; i < 4; ++i) put(x[vehicle + ps::kRotor + i]);
  text_ += '\n';
  ++rows_;
}

std::string SimulateToCsv(const Scenario& scenario, RunResult* result) {
  const Model model = BuildModel(scenario);
  const SimulationParams& numerics = scenario.simulation;
  CsvTimeSeries csv(
      model, static_cast<std::size_t>(std::llround(numerics.horizon / numerics.output_step)) + 1);
  Workspace workspace;
  *result = Simulate(model, numerics, workspace, &csv);
  return csv.text();
}

}  // namespace tandemtune::cli
