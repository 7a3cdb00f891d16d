#include "tandemtune/engine/records.hpp"

#include <fmt/format.h>

#include <charconv>
#include <cmath>
#include <limits>
#include <vector>

#include "tandemtune/optimize/refine.hpp"

namespace tandemtune {
namespace {

std::vector<std::string_view> Fields(std::string_view record) {
  std::vector<std::string_view> out;
  std::size_t start = 0;
  while (start <= record.size()) {
    const std::size_t space = record.find(' ', start);
    out.push_back(record.substr(start, space - start));
    if (space == std::string_view::npos) break;
    start = space + 1;
  }
  return out;
}

template <class T>
bool Number(std::string_view text, T* value) {
  const auto [ptr, ec] = std::from_chars(text.data(), text.data() + text.size(), *value);
  return !text.empty() && ec == std::errc() && ptr == text.data() + text.size();
}

bool RunStatusFrom(std::string_view text, RunStatus* status) {
  for (RunStatus s :
       {RunStatus::kOk, RunStatus::kDiverged, RunStatus::kFailed, RunStatus::kIntegrationFailed}) {
    if (text == ToString(s)) {
      *status = s;
      return true;
    }
  }
  return false;
}

// What an ok run's metrics always satisfy (simulator.cpp): finite, the peak the larger of |max|
// and |min|, the RMS and the final value within the extremes.
Status CheckMetrics(const Metrics& m) {
  for (double v : {m.peak_abs, m.max, m.min, m.rms, m.iae, m.final_value}) {
    if (!std::isfinite(v)) return Status::Invalid("ok without metrics");
  }
  if (!(m.peak_abs >= 0) || m.peak_abs != std::max(m.max, -m.min)) {
    return Status::Invalid("peak is not max(|max|, |min|)");
  }
  if (!(m.min <= m.max) || !(m.rms >= 0) || !(m.rms <= m.peak_abs) || !(m.iae >= 0) ||
      !(m.final_value >= m.min && m.final_value <= m.max)) {
    return Status::Invalid("metrics that no run gives");
  }
  return {};
}

}  // namespace

std::string EncodePoint(char tag, std::size_t index, const PointResult& p) {
  return EncodePoint(tag, index, p, TuningParams{});
}

std::string EncodePoint(char tag, std::size_t index, const PointResult& p,
                        const TuningParams& tuning) {
  const Metrics& m = p.metrics;
  std::string record =
      fmt::format("{} {} {} {:.17g} {:.17g} {:.17g} {:.17g} {:.17g} {:.17g} {} {} {:.17g} {:.17g}",
                  tag, index, ToString(p.status), m.peak_abs, m.max, m.min, m.rms, m.iae,
                  m.final_value, p.stats.steps, p.stats.rhs_evals, m.growth, m.tail_peak);
  // The effort when the tuning weighs it (docs/robust.md), "nan" for a run without one.
  if (tuning.effort_weight > 0.0) record += fmt::format(" {:.17g}", m.effort);
  // The beam's peak tilt when the tuning weighs it (docs/model.md §5), after the effort.
  if (tuning.tilt_weight > 0.0) record += fmt::format(" {:.17g}", m.tilt);
  if (p.samples > 0) {  // Monte Carlo (docs/robust.md): the samples' summary and the objective
    record += fmt::format(" {} {} {:.17g} {:.17g} {:.17g} {:.17g} {:.17g} {:.17g}", p.samples,
                          p.samples_ok, p.objective, p.error, p.sample_mean, p.sample_median,
                          p.sample_p95, p.sample_worst);
  }
  return record;
}

Status DecodePoint(char tag, std::string_view record, MetricKind metric, std::size_t count,
                   std::size_t* index, PointResult* p) {
  TuningParams tuning;
  tuning.metric = metric;
  return DecodePoint(tag, record, tuning, count, index, p);
}

Status DecodePoint(char tag, std::string_view record, const TuningParams& tuning, std::size_t count,
                   std::size_t* index, PointResult* p) {
  std::vector<std::string_view> f = Fields(record);
  // 13 fields (the metrics, the counters, the envelope's growth and last peak); the effort and the
  // tilt (after them) where the tuning weighs them; the Monte Carlo summary (8 more).
  const std::size_t effort = tuning.effort_weight > 0.0 ? 1 : 0;
  const std::size_t tilt = tuning.tilt_weight > 0.0 ? 1 : 0;
  const std::size_t extra = effort + tilt;
  if ((f.size() != 13 + extra && f.size() != 21 + extra) || f[0].size() != 1 || f[0][0] != tag) {
    return Status::Invalid("not a point record");
  }
  Metrics& m = p->metrics;
  if (!Number(f[11], &m.growth) || !Number(f[12], &m.tail_peak)) {
    return Status::Invalid("a field is not what it should be");
  }
  f.erase(f.begin() + 11, f.begin() + 13);
  if (effort == 1) {
    if (!Number(f[11], &p->metrics.effort))
      return Status::Invalid("a field is not what it should be");
    f.erase(f.begin() + 11);
  }
  if (tilt == 1) {
    if (!Number(f[11], &p->metrics.tilt))
      return Status::Invalid("a field is not what it should be");
    f.erase(f.begin() + 11);
  }
  if (!Number(f[1], index) || !RunStatusFrom(f[2], &p->status) || !Number(f[3], &m.peak_abs) ||
      !Number(f[4], &m.max) || !Number(f[5], &m.min) || !Number(f[6], &m.rms) ||
      !Number(f[7], &m.iae) || !Number(f[8], &m.final_value) || !Number(f[9], &p->stats.steps) ||
      !Number(f[10], &p->stats.rhs_evals)) {
    return Status::Invalid("a field is not what it should be");
  }
  if (*index >= count)
    return Status::Invalid(fmt::format("index {} is beyond the {} points", *index, count));
  if (p->stats.steps < 0 || p->stats.rhs_evals < 0) return Status::Invalid("negative counters");
  // A finished run that tracks the effort has one, finite and not negative; a failed one has none.
  if (effort == 1 && (p->status == RunStatus::kOk ? !(m.effort >= 0.0 && std::isfinite(m.effort))
                                                  : !std::isnan(m.effort))) {
    return Status::Invalid("an effort no run gives");
  }
  // A tilt is an angle from the horizontal: [0, π/2].
  if (tilt == 1 && (p->status == RunStatus::kOk ? !(m.tilt >= 0.0 && m.tilt <= M_PI / 2)
                                                : !std::isnan(m.tilt))) {
    return Status::Invalid("a tilt no run gives");
  }
  if (p->status == RunStatus::kOk) {
    if (Status problem = CheckMetrics(m); !problem.ok()) return problem;
    // The envelope's growth and last peak: not negative, NaN where a run has too few samples.
    if (!(std::isnan(m.growth) || (m.growth >= 0.0 && std::isfinite(m.growth))) ||
        !(std::isnan(m.tail_peak) || (m.tail_peak >= 0.0 && m.tail_peak <= m.peak_abs))) {
      return Status::Invalid("an envelope no run gives");
    }
  } else {
    for (double v :
         {m.peak_abs, m.max, m.min, m.rms, m.iae, m.final_value, m.growth, m.tail_peak}) {
      if (!std::isnan(v))
        return Status::Invalid(fmt::format("{} with metrics", ToString(p->status)));
    }
  }
  constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
  p->objective = p->status == RunStatus::kOk ? m.Objective(tuning) : kNaN;
  p->error = p->status == RunStatus::kOk ? m.Get(tuning.metric) : kNaN;
  if (f.size() == 19) {
    double recorded = 0.0, recorded_error = 0.0;
    if (!Number(f[11], &p->samples) || !Number(f[12], &p->samples_ok) ||
        !Number(f[13], &recorded) || !Number(f[14], &recorded_error) ||
        !Number(f[15], &p->sample_mean) || !Number(f[16], &p->sample_median) ||
        !Number(f[17], &p->sample_p95) || !Number(f[18], &p->sample_worst)) {
      return Status::Invalid("a field is not what it should be");
    }
    if (p->samples < 1 || p->samples_ok < 0 || p->samples_ok > p->samples) {
      return Status::Invalid("sample counts that no run gives");
    }
    // Under the nominal objective the samples only summarise: the objective is the nominal
    // run's, recomputed above, and a record that says otherwise was not written by this tuning.
    const auto same = [](double a, double b) { return a == b || (std::isnan(a) && std::isnan(b)); };
    if (tuning.objective == ObjectiveKind::kNominal) {
      if (!same(recorded, p->objective) || !same(recorded_error, p->error)) {
        return Status::Invalid("an objective that is not the run's");
      }
    } else {
      p->objective = recorded;
      p->error = recorded_error;
    }
    // Without weights the objective is the error (HasWeights).
    if (!HasWeights(tuning) && !same(p->objective, p->error))
      return Status::Invalid("an error that is not the run's");
    for (double v : {p->objective, p->error, p->sample_mean, p->sample_median, p->sample_p95,
                     p->sample_worst}) {
      if (!std::isnan(v) && !(v >= 0.0 && std::isfinite(v)))
        return Status::Invalid("a sample summary no run gives");
    }
  }
  return {};
}

std::string EncodeRow(std::size_t row, const TableRow& r) {
  std::string record = fmt::format("R {} {} {:.17g} {:.17g} {:.17g} {:.17g} {} {} {:.17g} {:.17g}",
                                   row, ToString(r.status), r.gain_grid, r.err_grid, r.gain_opt,
                                   r.err_opt, r.evals, r.nlopt_code, r.error_grid, r.error_opt);
  for (double g : r.more_grid) record += fmt::format(" {:.17g}", g);
  for (double g : r.more_opt) record += fmt::format(" {:.17g}", g);
  // tuning.constraint.*: the active one and every g and value, where the row has them.
  const ConstraintValues& c = r.constraints;
  if (!std::isnan(c.g[0]) || !std::isnan(c.g[1]) || !std::isnan(c.g[2])) {
    record += fmt::format(" C {}", static_cast<int>(r.active));
    for (double v : c.g) record += fmt::format(" {:.17g}", v);
    for (double v : c.value) record += fmt::format(" {:.17g}", v);
  }
  return record;
}

Status DecodeRow(std::string_view record, std::size_t rows, std::size_t* row, TableRow* r,
                 std::size_t gains) {
  const std::vector<std::string_view> f = Fields(record);
  const std::size_t more = gains - 1, plain = 11 + 2 * more;
  constexpr std::size_t kConstraintFields = 2 + 2 * kConstraints;  // "C", active, g…, value…
  if ((f.size() != plain && f.size() != plain + kConstraintFields) || f[0] != "R") {
    return Status::Invalid("not a row record");
  }
  if (f.size() > plain) {
    int active = 0;
    if (f[plain] != "C" || !Number(f[plain + 1], &active) || active < 0 ||
        active > static_cast<int>(kConstraints)) {
      return Status::Invalid("a field is not what it should be");
    }
    r->active = static_cast<Constraint>(active);
    for (std::size_t i = 0; i < kConstraints; ++i) {
      if (!Number(f[plain + 2 + i], &r->constraints.g[i]) ||
          !Number(f[plain + 2 + kConstraints + i], &r->constraints.value[i])) {
        return Status::Invalid("a field is not what it should be");
      }
    }
  }
  r->more_grid.assign(more, 0.0);
  r->more_opt.assign(more, 0.0);
  for (std::size_t a = 0; a < more; ++a) {
    if (!Number(f[11 + a], &r->more_grid[a]) || !Number(f[11 + more + a], &r->more_opt[a])) {
      return Status::Invalid("a field is not what it should be");
    }
  }
  if (!Number(f[9], &r->error_grid) || !Number(f[10], &r->error_opt)) {
    return Status::Invalid("a field is not what it should be");
  }
  bool known = false;
  for (RowStatus s : {RowStatus::kOk, RowStatus::kAtBound, RowStatus::kDiverged, RowStatus::kFailed,
                      RowStatus::kTilted, RowStatus::kStalled, RowStatus::kInfeasible}) {
    if (f[2] == ToString(s)) {
      r->status = s;
      known = true;
    }
  }
  if (!known || !Number(f[1], row) || !Number(f[3], &r->gain_grid) || !Number(f[4], &r->err_grid) ||
      !Number(f[5], &r->gain_opt) || !Number(f[6], &r->err_opt) || !Number(f[7], &r->evals) ||
      !Number(f[8], &r->nlopt_code)) {
    return Status::Invalid("a field is not what it should be");
  }
  if (*row >= rows)
    return Status::Invalid(fmt::format("row {} is beyond the {} masses", *row, rows));
  const char* name = NloptResultName(r->nlopt_code);
  if (name == nullptr || *name == '\0') return Status::Invalid("an unknown NLopt result");
  r->nlopt_name = name;
  return {};
}

namespace {

// The refinement's own limits: a finite metric no worse than the grid's, within max_evals runs.
Status CheckRefined(const TableRow& r, int max_evals) {
  if (!std::isfinite(r.err_opt) || !(r.err_opt >= 0) || !(r.err_opt <= r.err_grid)) {
    return Status::Invalid("a refined metric that is not finite or worse than the grid's");
  }
  if (r.evals < 1 || r.evals > max_evals) {
    return Status::Invalid(
        fmt::format("{} evaluations where 1 to {} are possible", r.evals, max_evals));
  }
  return {};
}

}  // namespace

Status CheckJointRow(const TableRow& r, std::span<const SweepAxis> gain_axes,
                     std::span<const PointResult> block, int max_evals, const RowLimits& limits) {
  const JointGridOptimum grid = FindJointGridOptimum(gain_axes, block, limits);
  if (r.status != grid.status) {
    return Status::Invalid(fmt::format("status {} where the grid gives {}", ToString(r.status),
                                       ToString(grid.status)));
  }
  if (!HasOptimum(grid.status)) return {};
  const std::size_t n = gain_axes.size();
  if (r.more_grid.size() + 1 != n || r.more_opt.size() + 1 != n)
    return Status::Invalid("not a row of these gains");
  for (std::size_t a = 0; a < n; ++a) {
    if ((a == 0 ? r.gain_grid : r.more_grid[a - 1]) != grid.gains[a]) {
      return Status::Invalid("a grid optimum that is not the grid's");
    }
  }
  if (r.err_grid != grid.err_grid || r.error_grid != grid.error_grid) {
    return Status::Invalid("a grid optimum that is not the grid's");
  }
  for (std::size_t a = 0; a < n; ++a) {
    const double at_opt = a == 0 ? r.gain_opt : r.more_opt[a - 1];
    if (!(at_opt >= grid.lower[a] && at_opt <= grid.upper[a])) {
      return Status::Invalid("a refined optimum outside the searched bounds");
    }
  }
  return CheckRefined(r, max_evals);
}

Status CheckRow(const TableRow& r, std::span<const double> gains,
                std::span<const PointResult> column, int max_evals, const RowLimits& limits) {
  const SweepAxis axis{nullptr, std::vector<double>(gains.begin(), gains.end())};
  return CheckJointRow(r, std::span(&axis, 1), column, max_evals, limits);
}

}  // namespace tandemtune
