// libFuzzer harness of the calibration target reader (a sweep, an adaptation table or a flight
// log, picked by the first byte): no input may crash it, and whatever it accepts is a target a
// calibration can use: its columns of one length, every value finite and within the measured
// bound (so that no residual's square overflows the cost), a flight log's times ascending.
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <string>
#include <string_view>

#include "tandemtune/studies/calibrate.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size == 0) return 0;
  using tandemtune::TargetKind;
  const TargetKind kind = data[0] % 3 == 0   ? TargetKind::kSweep
                          : data[0] % 3 == 1 ? TargetKind::kTable
                                             : TargetKind::kTimeSeries;
  const std::string_view text(reinterpret_cast<const char*>(data + 1), size - 1);
  const tandemtune::Scenario scenario;
  tandemtune::CalibrationTarget t;
  const std::string problem =
      tandemtune::ParseCalibrationTarget(kind, "fuzz.csv", text, 1.0, scenario, &t).message();
  if (problem.find('\n') != std::string::npos) std::abort();  // a message is one line
  if (!problem.empty()) return 0;
  if (t.Residuals() == 0) std::abort();
  const auto bounded = [](double v, double limit) {
    return std::isfinite(v) && std::abs(v) <= limit;
  };
  if (kind == TargetKind::kTimeSeries) {
    if (t.series.size() != t.signals.size() || t.signal_scale.size() != t.signals.size())
      std::abort();
    for (std::size_t i = 0; i < t.t.size(); ++i) {
      if (!std::isfinite(t.t[i]) || (i > 0 && !(t.t[i] > t.t[i - 1]))) std::abort();
    }
    for (const auto& s : t.series) {
      if (s.size() != t.t.size()) std::abort();
      for (double v : s) {
        if (!bounded(v, tandemtune::kMaxMeasuredMagnitude)) std::abort();
      }
    }
  } else {
    if (t.mass.size() != t.value.size() || t.gain_param == nullptr) std::abort();
    if (kind == TargetKind::kSweep && t.gain.size() != t.value.size()) std::abort();
    for (double v : t.value) {
      // A table's optimum gain is checked against the gain's schema range instead.
      if (kind == TargetKind::kSweep && !bounded(v, tandemtune::kMaxMeasuredMagnitude))
        std::abort();
      if (!std::isfinite(v)) std::abort();
    }
    for (double m : t.mass) {
      if (!std::isfinite(m) || m < 0) std::abort();
    }
  }
  return 0;
}
