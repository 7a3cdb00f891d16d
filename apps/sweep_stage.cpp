#include "sweep_stage.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <charconv>
#include <chrono>
#include <cmath>
#include <cstring>
#include <limits>

#include "cli_common.hpp"
#include "distributed.hpp"

namespace tandemtune::cli {
namespace {

// Splits a record into its space-separated fields.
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
  return ec == std::errc() && ptr == text.data() + text.size();
}

bool RunStatusFrom(std::string_view text, RunStatus* status) {
  for (RunStatus s : {RunStatus::kOk, RunStatus::kDiverged, RunStatus::kFailed}) {
    if (text == ToString(s)) {
      *status = s;
      return true;
    }
  }
  return false;
}

}  // namespace

std::string Cell(double v) {
  return std::isfinite(v) ? fmt::format("{:.17g}", v) : "";
}

std::string EncodePoint(char tag, std::size_t index, const PointResult& p) {
  const Metrics& m = p.metrics;
  return fmt::format("{} {} {} {:.17g} {:.17g} {:.17g} {:.17g} {:.17g} {:.17g} {} {}", tag, index,
                     ToString(p.status), m.peak_abs, m.max, m.min, m.rms, m.iae, m.final_value,
                     p.stats.steps, p.stats.rhs_evals);
}

bool DecodePoint(char tag, std::string_view record, MetricKind metric, std::size_t* index,
                 PointResult* p) {
  const std::vector<std::string_view> f = Fields(record);
  if (f.size() != 11 || f[0].size() != 1 || f[0][0] != tag) return false;
  Metrics& m = p->metrics;
  if (!Number(f[1], index) || !RunStatusFrom(f[2], &p->status) || !Number(f[3], &m.peak_abs) ||
      !Number(f[4], &m.max) || !Number(f[5], &m.min) || !Number(f[6], &m.rms) ||
      !Number(f[7], &m.iae) || !Number(f[8], &m.final_value) || !Number(f[9], &p->stats.steps) ||
      !Number(f[10], &p->stats.rhs_evals)) {
    return false;
  }
  p->objective =
      p->status == RunStatus::kOk ? m.Get(metric) : std::numeric_limits<double>::quiet_NaN();
  return true;
}

std::string EncodeRow(std::size_t row, const TableRow& r) {
  return fmt::format("R {} {} {:.17g} {:.17g} {:.17g} {:.17g} {} {}", row, ToString(r.status),
                     r.pz_grid, r.err_grid, r.pz_opt, r.err_opt, r.evals, r.nlopt_code);
}

bool DecodeRow(std::string_view record, std::size_t* row, TableRow* r) {
  const std::vector<std::string_view> f = Fields(record);
  if (f.size() != 9 || f[0] != "R") return false;
  bool known = false;
  for (RowStatus s :
       {RowStatus::kOk, RowStatus::kAtBound, RowStatus::kDiverged, RowStatus::kFailed}) {
    if (f[2] == ToString(s)) {
      r->status = s;
      known = true;
    }
  }
  if (!known || !Number(f[1], row) || !Number(f[3], &r->pz_grid) || !Number(f[4], &r->err_grid) ||
      !Number(f[5], &r->pz_opt) || !Number(f[6], &r->err_opt) || !Number(f[7], &r->evals) ||
      !Number(f[8], &r->nlopt_code)) {
    return false;
  }
  r->nlopt_name = NloptResultName(r->nlopt_code);
  return true;
}

namespace {

// Runs the items not yet `known` through `run(skip, on_item)` (the engine), on one rank or shared
// across MPI ranks (issue 8). On several ranks the items go in batches of 32 per rank: within a
// batch item i is rank (i mod size)'s; after it every rank receives every record (MPI_Allgatherv)
// and rank 0 appends them to the checkpoint, so a failed or killed rank loses at most one batch.
// The stop flag is agreed between batches, so all ranks stop together. Returns false when stopped.
template <class Run, class Decode>
bool RunItems(std::size_t n, std::vector<std::uint8_t>& known, Checkpoint& checkpoint,
              Interruption& interruption, Progress& progress, const Run& run,
              const Decode& decode) {
  const World& world = GetWorld();
  if (world.size == 1) {
    return run(std::span<const std::uint8_t>(known), [&](const std::string& record) {
      checkpoint.Append(record);
      interruption.CountPoint();
      progress.Advance();
    });
  }
  const std::size_t batch = 32 * static_cast<std::size_t>(world.size);
  std::vector<std::uint8_t> skip(n);
  for (std::size_t lo = 0; lo < n; lo += batch) {
    if (AnyRank(interruption.requested())) return false;
    const std::size_t hi = std::min(n, lo + batch);
    for (std::size_t i = 0; i < n; ++i) {
      skip[i] = (known[i] != 0 || i < lo || i >= hi ||
                 static_cast<int>(i % static_cast<std::size_t>(world.size)) != world.rank)
                    ? 1
                    : 0;
    }
    std::string mine;
    run(std::span<const std::uint8_t>(skip), [&](const std::string& record) {
      mine += record;
      mine += '\n';
      interruption.CountPoint();
    });
    for (const std::string& part : AllGather(mine)) {
      for (std::size_t start = 0, end; (end = part.find('\n', start)) != std::string::npos;
           start = end + 1) {
        const std::string record = part.substr(start, end - start);
        const std::size_t index = decode(record);
        if (index < n && known[index] == 0) {
          known[index] = 1;
          checkpoint.Append(record);
          progress.Advance();
        }
      }
    }
  }
  return true;  // every batch done (a stop during the last one came too late to matter)
}

// Resumes the points of `tag` from the checkpoint, then runs the rest through `run`.
template <class Run>
StageResult RunStage(char tag, std::size_t n, MetricKind metric, Checkpoint& checkpoint,
                     Interruption& interruption, const std::string& label, int threads,
                     const Run& run) {
  StageResult stage;
  stage.points.resize(n);
  std::vector<std::uint8_t> known(n, 0);
  for (const std::string& record : checkpoint.records()) {
    std::size_t index = 0;
    PointResult p;
    if (DecodePoint(tag, record, metric, &index, &p) && index < n && known[index] == 0) {
      stage.points[index] = p;
      known[index] = 1;
      ++stage.resumed;
    }
  }
  Progress progress(label, n, stage.resumed);
  const bool complete = RunItems(
      n, known, checkpoint, interruption, progress,
      [&](std::span<const std::uint8_t> skip, const auto& report) {
        SweepOptions options;
        options.threads = threads;
        options.skip = skip;
        options.cancel = interruption.flag();
        options.on_point = [&](std::size_t index, const PointResult& p) {
          report(EncodePoint(tag, index, p));
        };
        const SweepSummary s = run(std::span<PointResult>(stage.points), options);
        stage.summary.computed += s.computed;
        stage.summary.rhs_evals += s.rhs_evals;
        return !s.cancelled;
      },
      [&](const std::string& record) {
        std::size_t index = n;
        PointResult p;
        if (DecodePoint(tag, record, metric, &index, &p) && index < n) stage.points[index] = p;
        return index;
      });
  progress.Finish();
  stage.interrupted = !complete;
  // On several ranks this rank computed only its share; count what the stage added in all.
  stage.summary.computed =
      static_cast<std::size_t>(std::count(known.begin(), known.end(), 1)) - stage.resumed;
  return stage;
}

}  // namespace

StageResult RunSweepStage(const Scenario& base, const SweepGrid& grid, int threads,
                          Checkpoint& checkpoint, Interruption& interruption,
                          const std::string& label) {
  return RunStage('P', grid.size(), base.tuning.metric, checkpoint, interruption, label, threads,
                  [&](std::span<PointResult> results, const SweepOptions& options) {
                    return RunSweep(base, grid, results, options);
                  });
}

StageResult RunListStage(std::span<const Scenario> scenarios, int threads, Checkpoint& checkpoint,
                         Interruption& interruption, const std::string& label) {
  const MetricKind metric = scenarios.empty() ? MetricKind::kPeakAbs : scenarios[0].tuning.metric;
  return RunStage('Q', scenarios.size(), metric, checkpoint, interruption, label, threads,
                  [&](std::span<PointResult> results, const SweepOptions& options) {
                    return RunScenarios(scenarios, results, options);
                  });
}

RefineStageResult RunRefineStage(const Scenario& base, const SweepGrid& grid,
                                 std::span<const PointResult> sweep, int threads,
                                 const RefineOptions& refine, Checkpoint& checkpoint,
                                 Interruption& interruption) {
  RefineStageResult stage;
  const std::vector<double>& masses = grid.axes()[0].values;
  stage.rows.resize(masses.size());
  std::vector<std::uint8_t> skip(masses.size(), 0);
  for (const std::string& record : checkpoint.records()) {
    std::size_t row = 0;
    TableRow r;
    if (DecodeRow(record, &row, &r) && row < stage.rows.size() && skip[row] == 0) {
      r.mass = masses[row];
      stage.rows[row] = r;
      skip[row] = 1;
      ++stage.resumed;
    }
  }
  Progress progress("refine", masses.size(), stage.resumed);
  const auto start = std::chrono::steady_clock::now();
  const bool complete = RunItems(
      masses.size(), skip, checkpoint, interruption, progress,
      [&](std::span<const std::uint8_t> not_mine, const auto& report) {
        TableOptions options;
        options.threads = threads;
        options.refine = refine;
        options.skip = not_mine;
        options.cancel = interruption.flag();
        options.on_row = [&](std::size_t row, const TableRow& r) {
          ++stage.refined;
          report(EncodeRow(row, r));
        };
        return RefineTable(base, grid, sweep, stage.rows, options);
      },
      [&](const std::string& record) {
        std::size_t row = masses.size();
        TableRow r;
        if (DecodeRow(record, &row, &r) && row < masses.size()) {
          r.mass = masses[row];
          stage.rows[row] = r;
        }
        return row;
      });
  stage.interrupted = !complete;
  stage.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  progress.Finish();
  return stage;
}

void CheckRefineFlags(const RefineOptions& refine) {
  std::string problem = refine.Validate();  // "xtol_abs: must be > 0 (got 0)"
  if (problem.empty()) return;
  // The library names the fields; the user gave flags.
  for (const auto& [field, flag] :
       {std::pair{"xtol_abs", "--xtol"}, std::pair{"ftol_abs", "--ftol"},
        std::pair{"max_evals", "--max-evals"}}) {
    if (problem.starts_with(std::string(field) + ":")) problem.replace(0, std::strlen(field), flag);
  }
  throw InputError(problem);
}

}  // namespace tandemtune::cli
