#include "sweep_stage.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstring>

#include "cli_common.hpp"
#include "distributed.hpp"

namespace tandemtune::cli {

std::string Cell(double v) {
  return std::isfinite(v) ? fmt::format("{}", v) : "";
}

namespace {

// Records of a stage that the checkpoint held but the stage refused; one warning per stage.
struct Refused {
  std::size_t count = 0;
  std::string first;
  void Add(const std::string& why) {
    if (count++ == 0) first = why;
  }
};

// Runs the items not yet `known` through `run(skip, report)` (the engine), on one rank or shared
// across MPI ranks, and marks each finished item in `known`. On several ranks the items
// go in batches of 32 per rank: within a batch item i is rank (i mod size)'s; after it every rank
// receives every record (MPI_Allgatherv) and rank 0 appends them to the checkpoint, so a failed or
// killed rank loses at most one batch. The stop flag is agreed between batches, so all ranks stop
// together. Returns false when stopped.
template <class Run, class Decode>
bool RunItems(std::size_t n, std::vector<std::uint8_t>& known, Checkpoint& checkpoint,
              Interruption& interruption, Progress& progress, const Run& run,
              const Decode& decode) {
  const World& world = GetWorld();
  if (world.size == 1) {
    return run(std::span<const std::uint8_t>(known),
               [&](std::size_t index, const std::string& record) {
                 known[index] = 1;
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
    run(std::span<const std::uint8_t>(skip), [&](std::size_t, const std::string& record) {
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
  Refused refused;
  for (const std::string& record : checkpoint.records()) {
    if (record.empty() || record[0] != tag) continue;  // another stage's
    std::size_t index = 0;
    PointResult p;
    if (std::string why = DecodePoint(tag, record, metric, n, &index, &p); !why.empty()) {
      refused.Add(why);
    } else if (known[index] == 0) {
      stage.points[index] = p;
      known[index] = 1;
      ++stage.resumed;
    }
  }
  checkpoint.WarnRefused(refused.count, refused.first);
  Progress progress(label, n, stage.resumed);
  const bool complete = RunItems(
      n, known, checkpoint, interruption, progress,
      [&](std::span<const std::uint8_t> skip, const auto& report) {
        SweepOptions options;
        options.threads = threads;
        options.skip = skip;
        options.stop = interruption.token();
        options.on_point = [&](std::size_t index, const PointResult& p) {
          report(index, EncodePoint(tag, index, p));
        };
        const SweepSummary s = run(std::span<PointResult>(stage.points), options);
        stage.summary.rhs_evals += s.rhs_evals;
        return !s.cancelled;
      },
      [&](const std::string& record) {
        std::size_t index = n;
        PointResult p;
        if (DecodePoint(tag, record, metric, n, &index, &p).empty()) {
          stage.points[index] = p;
          return index;
        }
        return n;
      });
  progress.Finish();
  stage.interrupted = !complete;
  // What the stage added, on all ranks together (each rank ran only its share).
  stage.summary.computed =
      static_cast<std::size_t>(std::count(known.begin(), known.end(), 1)) - stage.resumed;
  stage.summary.rhs_evals = static_cast<long>(SumRanks(stage.summary.rhs_evals));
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
  const std::vector<double>& gains = grid.axes()[1].values;
  const std::size_t n = masses.size();
  stage.rows.resize(n);
  std::vector<std::uint8_t> known(n, 0);
  Refused refused;
  // A row is checked against the sweep's own column (the grid optimum, the bracket, the status).
  const auto decode = [&](const std::string& record, std::size_t* row, TableRow* r) {
    std::string why = DecodeRow(record, n, row, r);
    if (why.empty()) {
      r->mass = masses[*row];
      why = CheckRow(*r, gains, sweep.subspan(*row * gains.size(), gains.size()), refine.max_evals);
    }
    return why;
  };
  for (const std::string& record : checkpoint.records()) {
    if (record.empty() || record[0] != 'R') continue;
    std::size_t row = 0;
    TableRow r;
    if (std::string why = decode(record, &row, &r); !why.empty()) {
      refused.Add(why);
    } else if (known[row] == 0) {
      stage.rows[row] = r;
      known[row] = 1;
      ++stage.resumed;
    }
  }
  checkpoint.WarnRefused(refused.count, refused.first);
  Progress progress("refine", n, stage.resumed, "masses");
  const auto start = std::chrono::steady_clock::now();
  const bool complete = RunItems(
      n, known, checkpoint, interruption, progress,
      [&](std::span<const std::uint8_t> not_mine, const auto& report) {
        TableOptions options;
        options.threads = threads;
        options.refine = refine;
        options.skip = not_mine;
        options.stop = interruption.token();
        options.on_row = [&](std::size_t row, const TableRow& r) {
          report(row, EncodeRow(row, r));
        };
        return RefineTable(base, grid, sweep, stage.rows, options);
      },
      [&](const std::string& record) {
        std::size_t row = n;
        TableRow r;
        if (decode(record, &row, &r).empty()) {
          stage.rows[row] = r;
          return row;
        }
        return n;
      });
  stage.interrupted = !complete;
  stage.refined =
      static_cast<std::size_t>(std::count(known.begin(), known.end(), 1)) - stage.resumed;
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
