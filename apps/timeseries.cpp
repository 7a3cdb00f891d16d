#include "timeseries.hpp"

#include <fmt/format.h>

#include <cmath>
#include <iterator>
#include <stdexcept>

#include "distributed.hpp"
#include "tandemtune/dynamics.hpp"

namespace tandemtune::cli {

namespace {
constexpr std::size_t kFlushBytes = 256u << 10;
}  // namespace

CsvTimeSeries::CsvTimeSeries(const Model& model, AtomicFileWriter& out) : model_(model), out_(out) {
  buffer_.reserve(kFlushBytes + 4096);
  Header();
}

void CsvTimeSeries::Restart() {
  buffer_.clear();
  rows_ = 0;
  if (error_.empty()) error_ = out_.Rewind();
  Header();
}

void CsvTimeSeries::Header() {
  buffer_ += "t_s";
  for (const char* who : {"leader", "follower"})
    for (const char* axis : {"x", "y", "z"}) buffer_ += fmt::format(",{}_{}_m", who, axis);
  for (const char* who : {"leader", "follower"})
    for (const char* axis : {"x", "y", "z"}) buffer_ += fmt::format(",{}_v{}_mps", who, axis);
  for (const char* who : {"leader", "follower"})
    for (const char* angle : {"roll", "pitch", "yaw"})
      buffer_ += fmt::format(",{}_{}_rad", who, angle);
  for (const char* axis : {"x", "y", "z"}) buffer_ += fmt::format(",contact_force_{}_N", axis);
  buffer_ += ",err_z_m";
  for (const char* who : {"leader", "follower"})
    for (int i = 1; i <= 4; ++i) buffer_ += fmt::format(",{}_rotor{}_rpm", who, i);
  buffer_ += '\n';
}

void CsvTimeSeries::OnSample(std::size_t /*k*/, double t, std::span<const double> x) {
  namespace ps = paper_state;
  auto put = [this](double v) { fmt::format_to(std::back_inserter(buffer_), ",{}", v); };
  fmt::format_to(std::back_inserter(buffer_), "{}", t);
  for (std::size_t block : {ps::kPos, ps::kVel, ps::kEuler})
    for (std::size_t vehicle : {ps::kLeader, ps::kFollower})
      for (std::size_t i = 0; i < 3; ++i) put(x[vehicle + block + i]);
  double force[3];
  dynamics::ContactForce(model_, x.data(), force);
  for (double f : force) put(f);
  put(x[ps::kLeader + ps::kPos + 2] - x[ps::kFollower + ps::kPos + 2]);
  for (std::size_t vehicle : {ps::kLeader, ps::kFollower})
    for (std::size_t i = 0; i < 4; ++i) put(x[vehicle + ps::kRotor + i]);
  buffer_ += '\n';
  ++rows_;
  if (buffer_.size() >= kFlushBytes) Flush();
}

std::string CsvTimeSeries::Flush() {
  if (error_.empty() && !buffer_.empty()) error_ = out_.Write(buffer_);
  buffer_.clear();
  return error_;
}

RunResult SimulateToCsv(const Scenario& scenario, const std::string& path, StopToken stop) {
  RunResult result;
  if (!GetWorld().root()) return result;
  AtomicFileWriter out;
  if (std::string problem = out.Open(path); !problem.empty()) throw std::runtime_error(problem);
  const Model model = BuildModel(scenario);
  CsvTimeSeries csv(model, out);
  Workspace workspace;
  result = Simulate(model, scenario.simulation, workspace, &csv, stop);
  if (result.status == RunStatus::kStopped) return result;  // the temporary goes with `out`
  std::string problem = csv.Flush();
  if (problem.empty()) problem = out.Commit();
  if (!problem.empty()) throw std::runtime_error(problem);
  return result;
}

}  // namespace tandemtune::cli
