#include "tandemtune/timeseries.hpp"

#include <fmt/format.h>

#include <cmath>
#include <iterator>
#include <stdexcept>

#include "tandemtune/dynamics.hpp"

namespace tandemtune {

namespace {
constexpr std::size_t kFlushBytes = 256u << 10;
}  // namespace

CsvTimeSeries::CsvTimeSeries(const Model& model, AtomicFileWriter& out)
    : model_(model), out_(out), values_(model.layout->signals().size()) {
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
  for (const SignalInfo& signal : model_.layout->signals()) {
    buffer_ += ',';
    buffer_ += signal.name;
  }
  buffer_ += '\n';
}

void CsvTimeSeries::OnSample(std::size_t /*k*/, double t, std::span<const double> x) {
  // The layout names the signals; the composed system computes them (model.hpp).
  EvaluateSignals(model_, x, values_);
  fmt::format_to(std::back_inserter(buffer_), "{}", t);
  for (double v : values_) fmt::format_to(std::back_inserter(buffer_), ",{}", v);
  buffer_ += '\n';
  ++rows_;
  if (buffer_.size() >= kFlushBytes) Flush();
}

std::string CsvTimeSeries::Flush() {
  if (error_.empty() && !buffer_.empty()) error_ = out_.Write(buffer_);
  buffer_.clear();
  return error_;
}

RunResult SimulateToCsv(const Scenario& scenario, const std::string& path, StopToken stop,
                        std::string* error) {
  RunResult result;
  AtomicFileWriter out;
  if (std::string problem = out.Open(path); !problem.empty()) {
    *error = problem;
    return result;
  }
  const Model model = BuildModel(scenario);
  CsvTimeSeries csv(model, out);
  Workspace workspace;
  result = Simulate(model, scenario.simulation, workspace, &csv, stop);
  if (result.status == RunStatus::kStopped) return result;  // the temporary goes with `out`
  std::string problem = csv.Flush();
  if (problem.empty()) problem = out.Commit();
  *error = problem;
  return result;
}

}  // namespace tandemtune
