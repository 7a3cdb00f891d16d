// libFuzzer harness of the checkpoint reader: no input may crash it; every record it
// keeps has a checksum that holds; every line, checksummed or not, goes through the record
// decoders, and whatever they accept describes a run that can exist (docs/reliability.md).
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <string>
#include <string_view>
#include <vector>

#include "tandemtune/engine/checkpoint.hpp"
#include "tandemtune/engine/records.hpp"

namespace {

using namespace tandemtune;

void CheckPoint(std::string_view line) {
  std::size_t index = 0;
  PointResult p;
  if (!DecodePoint('P', line, MetricKind::kPeakAbs, 64, &index, &p).ok()) return;
  if (index >= 64) std::abort();
  const Metrics& m = p.metrics;
  if (p.status == RunStatus::kOk) {
    if (!std::isfinite(m.peak_abs) || m.peak_abs < 0 || p.objective != m.peak_abs) std::abort();
  } else if (!std::isnan(m.peak_abs) || !std::isnan(p.objective)) {
    std::abort();
  }
  // What it decodes to encodes back to the same record.
  std::size_t again_index = 0;
  PointResult again;
  if (!DecodePoint('P', EncodePoint('P', index, p), MetricKind::kPeakAbs, 64, &again_index, &again)
           .ok() ||
      again_index != index) {
    std::abort();
  }
}

// A robust objective with a weighted effort (and, with `tilt`, a weighted tilt): the record's
// effort, tilt and objective are read, and whatever is accepted encodes back to a record that
// reads the same.
void CheckRobustPoint(std::string_view line, bool tilt) {
  TuningParams tuning;
  tuning.objective = ObjectiveKind::kCvar;
  tuning.objective_level = 0.9;
  tuning.effort_weight = 1e-4;
  tuning.tilt_weight = tilt ? 0.5 : 0.0;
  std::size_t index = 0;
  PointResult p;
  if (!DecodePoint('P', line, tuning, 64, &index, &p).ok()) return;
  if (index >= 64) std::abort();
  if (p.status == RunStatus::kOk && !(p.metrics.effort >= 0.0 || std::isnan(p.metrics.effort))) {
    std::abort();
  }
  if (tilt && p.status == RunStatus::kOk && !(p.metrics.tilt >= 0.0 && p.metrics.tilt <= 1.6)) {
    std::abort();
  }
  if (p.samples == 0 && p.status == RunStatus::kOk && p.objective != p.metrics.Objective(tuning)) {
    std::abort();
  }
  std::size_t again_index = 0;
  PointResult again;
  if (!DecodePoint('P', EncodePoint('P', index, p, tuning), tuning, 64, &again_index, &again)
           .ok() ||
      again_index != index || again.samples != p.samples ||
      !(again.objective == p.objective ||
        (std::isnan(again.objective) && std::isnan(p.objective)))) {
    std::abort();
  }
}

void CheckRowRecord(std::string_view line) {
  static const std::vector<double> gains = {100, 110, 120, 130};
  static const std::vector<PointResult> column = [] {
    std::vector<PointResult> c(4);
    const double e[] = {0.3, 0.1, 0.2, 0.4};
    for (std::size_t i = 0; i < 4; ++i) {
      c[i].status = RunStatus::kOk;
      c[i].metrics = {e[i], e[i], -e[i] / 2, e[i] / 3, e[i], 0.0};
      c[i].objective = e[i];
    }
    return c;
  }();
  std::size_t row = 0;
  TableRow r;
  if (!DecodeRow(line, 8, &row, &r).ok()) return;
  if (row >= 8) std::abort();
  if (!CheckRow(r, gains, column, 200).ok()) return;
  if (!(r.gain_opt >= 100 && r.gain_opt <= 120) || !(r.err_opt <= r.err_grid)) std::abort();
}

// A row of a two-gain table: whatever its checks accept lies inside both brackets and encodes back
// to a record that reads the same.
void CheckJointRowRecord(std::string_view line) {
  static const std::vector<SweepAxis> axes = {{nullptr, {100, 110, 120}}, {nullptr, {0, 1, 2}}};
  static const std::vector<PointResult> block = [] {
    std::vector<PointResult> b(9);
    for (std::size_t i = 0; i < 9; ++i) {
      b[i].status = RunStatus::kOk;
      b[i].objective = 0.1 + 0.01 * static_cast<double>(i);
    }
    b[4].objective = 0.05;  // (110, 1): inside both ranges
    return b;
  }();
  std::size_t row = 0;
  TableRow r;
  if (!DecodeRow(line, 8, &row, &r, 2).ok()) return;
  if (row >= 8 || r.more_grid.size() != 1 || r.more_opt.size() != 1) std::abort();
  std::size_t again_row = 0;
  TableRow again;
  if (!DecodeRow(EncodeRow(row, r), 8, &again_row, &again, 2).ok() || again_row != row ||
      EncodeRow(again_row, again) != EncodeRow(row, r)) {
    std::abort();
  }
  if (!CheckJointRow(r, axes, block, 200).ok()) return;
  if (!(r.gain_opt >= 100 && r.gain_opt <= 120 && r.more_opt[0] >= 0 && r.more_opt[0] <= 2)) {
    std::abort();
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  const std::string key = "fuzz";
  const ParsedCheckpoint parsed = ParseCheckpoint(text, key);
  if (parsed.kind != ParsedCheckpoint::Kind::kOurs && !parsed.records.empty()) std::abort();
  std::string rewritten = CheckpointHeader(key) + "\n";
  for (const std::string& r : parsed.records) {
    rewritten += r + " #" + RecordChecksum(key, r) + "\n";
  }
  // What was kept reads back whole from the file the tool rewrites.
  const ParsedCheckpoint again = ParseCheckpoint(rewritten, key);
  if (again.records != parsed.records || again.dropped != 0) std::abort();
  for (std::size_t start = 0; start < text.size();) {
    std::size_t end = text.find('\n', start);
    if (end == std::string_view::npos) end = text.size();
    std::string_view line = text.substr(start, end - start);
    if (const std::size_t hash = line.rfind(" #"); hash != std::string_view::npos) {
      line = line.substr(0, hash);
    }
    CheckPoint(line);
    CheckRobustPoint(line, false);
    CheckRobustPoint(line, true);
    CheckRowRecord(line);
    CheckJointRowRecord(line);
    start = end + 1;
  }
  return 0;
}
