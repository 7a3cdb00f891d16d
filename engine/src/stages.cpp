#include "stages.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <chrono>
#include <stdexcept>

#include "tandemtune/core/text.hpp"
#include "tandemtune/engine/records.hpp"

namespace tandemtune::stages {
namespace {

// Records the store held but the stage refused; one warning per stage.
struct Refused {
  std::size_t count = 0;
  std::string first;
  void Add(const std::string& why) {
    if (count++ == 0) first = why;
  }
  void Report(const Context& c) const {
    if (count == 0 || c.warnings == nullptr) return;
    c.warnings->push_back(fmt::format(
        "{}: {} records describe no possible run (the first: {}); their work is done again",
        Echo(c.store.name()), count, first));
  }
};

void Keep(Context& c, const std::string& record) {
  if (Status problem = c.store.Append(record); !problem.ok()) {
    throw std::runtime_error(problem.message());  // the disk, not the input
  }
}

void Tick(const Context& c) {
  if (c.progress != nullptr) c.progress->Advance();
}

// Runs the items not yet `known` through `run(skip, report)` (the engine), on one rank or shared
// across the distributor's ranks, and marks each finished item in `known`. On several ranks the
// items go in batches of 32 per rank: within a batch item i is rank (i mod size)'s; after it every
// rank receives every record (AllGather) and rank 0 keeps them in the store, so a failed or killed
// rank loses at most one batch. The stop flag is agreed between batches, so all ranks stop
// together. Returns false when stopped.
template <class Run, class Decode>
bool RunItems(std::size_t n, std::vector<std::uint8_t>& known, Context& c, const Run& run,
              const Decode& decode) {
  Distributor& d = c.distributor;
  if (d.size() == 1) {
    return run(std::span<const std::uint8_t>(known),
               [&](std::size_t index, const std::string& record) {
                 known[index] = 1;
                 Keep(c, record);
                 if (c.on_point != nullptr && *c.on_point) (*c.on_point)();
                 Tick(c);
               });
  }
  const std::size_t batch = 32 * static_cast<std::size_t>(d.size());
  std::vector<std::uint8_t> skip(n);
  for (std::size_t lo = 0; lo < n; lo += batch) {
    if (d.AnyRank(c.stop.stop_requested())) return false;
    const std::size_t hi = std::min(n, lo + batch);
    for (std::size_t i = 0; i < n; ++i) {
      skip[i] = (known[i] != 0 || i < lo || i >= hi ||
                 static_cast<int>(i % static_cast<std::size_t>(d.size())) != d.rank())
                    ? 1
                    : 0;
    }
    std::string mine;
    run(std::span<const std::uint8_t>(skip), [&](std::size_t, const std::string& record) {
      mine += record;
      mine += '\n';
      if (c.on_point != nullptr && *c.on_point) (*c.on_point)();
    });
    for (const std::string& part : d.AllGather(mine)) {
      for (std::size_t start = 0, end; (end = part.find('\n', start)) != std::string::npos;
           start = end + 1) {
        const std::string record = part.substr(start, end - start);
        const std::size_t index = decode(record);
        if (index < n && known[index] == 0) {
          known[index] = 1;
          Keep(c, record);
          Tick(c);
        }
      }
    }
  }
  return true;  // every batch done (a stop during the last one came too late to matter)
}

// Takes what a previous run left of one stage (records starting with `tag`): each is decoded and
// checked by `decode(record, &index, &item)` (ok, or why it describes no possible run), and kept
// once. Returns how many items were resumed.
template <class T, class Decode>
std::size_t Resume(Context& c, char tag, std::vector<T>& items, std::vector<std::uint8_t>& known,
                   const Decode& decode) {
  Refused refused;
  std::size_t resumed = 0;
  for (const std::string& record : c.store.records()) {
    if (record.empty() || record[0] != tag) continue;  // another stage's
    std::size_t index = 0;
    T item;
    if (Status why = decode(record, &index, &item); !why.ok()) {
      refused.Add(why.message());
    } else if (known[index] == 0) {
      items[index] = item;
      known[index] = 1;
      ++resumed;
    }
  }
  refused.Report(c);
  return resumed;
}

// Resumes the points of `tag` from the store, then runs the rest through `run`.
template <class Run>
PointStage RunPoints(char tag, std::size_t n, const TuningParams& metric, const std::string& label,
                     Context& c, const Run& run) {
  PointStage stage;
  stage.points.resize(n);
  std::vector<std::uint8_t> known(n, 0);
  stage.resumed = Resume(c, tag, stage.points, known,
                         [&](const std::string& record, std::size_t* index, PointResult* p) {
                           return DecodePoint(tag, record, metric, n, index, p);
                         });
  if (c.progress != nullptr) c.progress->Begin(label, n, stage.resumed, "points");
  const bool complete = RunItems(
      n, known, c,
      [&](std::span<const std::uint8_t> skip, const auto& report) {
        SweepOptions options;
        options.threads = c.threads;
        options.skip = skip;
        options.stop = c.stop;
        options.on_point = [&](std::size_t index, const PointResult& p) {
          report(index, EncodePoint(tag, index, p, metric));
        };
        const SweepSummary s = run(std::span<PointResult>(stage.points), options);
        stage.rhs_evals += s.rhs_evals;
        return !s.cancelled;
      },
      [&](const std::string& record) {
        std::size_t index = n;
        PointResult p;
        if (DecodePoint(tag, record, metric, n, &index, &p).ok()) {
          stage.points[index] = p;
          return index;
        }
        return n;
      });
  if (c.progress != nullptr) c.progress->End();
  stage.interrupted = !complete;
  // What the stage added, on all ranks together (each rank ran only its share).
  stage.computed =
      static_cast<std::size_t>(std::count(known.begin(), known.end(), 1)) - stage.resumed;
  stage.rhs_evals = static_cast<long>(c.distributor.Sum(stage.rhs_evals));
  return stage;
}

}  // namespace

PointStage Sweep(const Scenario& base, const SweepGrid& grid, const std::string& label,
                 Context& context) {
  return RunPoints('P', grid.size(), base.tuning, label, context,
                   [&](std::span<PointResult> results, const SweepOptions& options) {
                     return RunSweep(base, grid, results, options);
                   });
}

PointStage List(std::span<const Scenario> scenarios, const std::string& label, Context& context,
                std::span<const GainSchedule* const> schedules) {
  const TuningParams metric = scenarios.empty() ? TuningParams{} : scenarios[0].tuning;
  return RunPoints('Q', scenarios.size(), metric, label, context,
                   [&](std::span<PointResult> results, const SweepOptions& options) {
                     return RunScenarios(scenarios, schedules, results, options);
                   });
}

RowStage Refine(const Scenario& base, const SweepGrid& grid, std::span<const PointResult> sweep,
                const RefineOptions& refine, Context& c) {
  RowStage stage;
  const std::vector<double>& by = grid.axes()[0].values;
  const std::vector<double>& gains = grid.axes()[1].values;
  const std::span<const SweepAxis> gain_axes = std::span(grid.axes()).subspan(1);
  const std::size_t n = by.size(), block = grid.size() / n;
  stage.rows.resize(n);
  std::vector<std::uint8_t> known(n, 0);
  // A row is checked against the sweep's own column (the grid optimum, the bracket, the status).
  const auto decode = [&](const std::string& record, std::size_t* row, TableRow* r) {
    Status why = DecodeRow(record, n, row, r, gain_axes.size());
    if (why.ok()) {
      r->by = by[*row];
      const auto points = sweep.subspan(*row * block, block);
      const RowLimits limits = LimitsOfRow(base, grid, r->by);
      why = gain_axes.size() == 1 ? CheckRow(*r, gains, points, refine.max_evals, limits)
                                  : CheckJointRow(*r, gain_axes, points, refine.max_evals, limits);
    }
    return why;
  };
  stage.resumed = Resume(c, 'R', stage.rows, known, decode);
  if (c.progress != nullptr) c.progress->Begin("refine", n, stage.resumed, "rows");
  const auto start = std::chrono::steady_clock::now();
  const bool complete = RunItems(
      n, known, c,
      [&](std::span<const std::uint8_t> not_mine, const auto& report) {
        TableOptions options;
        options.threads = c.threads;
        options.refine = refine;
        options.skip = not_mine;
        options.stop = c.stop;
        options.on_row = [&](std::size_t row, const TableRow& r) {
          report(row, EncodeRow(row, r));
        };
        return RefineTable(base, grid, sweep, stage.rows, options);
      },
      [&](const std::string& record) {
        std::size_t row = n;
        TableRow r;
        if (decode(record, &row, &r).ok()) {
          stage.rows[row] = r;
          return row;
        }
        return n;
      });
  stage.interrupted = !complete;
  stage.refined =
      static_cast<std::size_t>(std::count(known.begin(), known.end(), 1)) - stage.resumed;
  stage.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  if (c.progress != nullptr) c.progress->End();
  return stage;
}

}  // namespace tandemtune::stages
