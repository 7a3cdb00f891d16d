// An adaptation table that survives interruption, through the installed tandemtune package.
//   resumable_table OUT.csv [STOP_AFTER]
// Ctrl-C (or STOP_AFTER computed points) stops it with the finished points kept in
// OUT.csv.checkpoint; the same command again resumes and writes the same bytes as an
// uninterrupted run (and as `tandemtune table --masses 0:0.5:5 --pz 40:10:210`).
#include <atomic>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <tandemtune/engine/file_io.hpp>
#include <tandemtune/engine/jobs.hpp>

namespace {
std::atomic<bool> g_stop{false};
void OnSignal(int) {
  g_stop = true;
}
}  // namespace

int main(int argc, char** argv) {
  using namespace tandemtune;
  if (argc < 2) return std::fprintf(stderr, "usage: %s OUT.csv [STOP_AFTER]\n", argv[0]), 2;
  const std::string out = argv[1];
  const long stop_after = argc > 2 ? std::atol(argv[2]) : -1;
  std::signal(SIGINT, OnSignal);

  GridJob job;  // the embedded default scenario: the article's
  std::vector<double> masses, gains;
  (void)ParseAxisValues(*FindParameter("payload.mass"), "0:0.5:5", &masses);
  (void)ParseAxisValues(*FindParameter("follower.p_z"), "40:10:210", &gains);
  (void)MakeTableGrid(masses, gains, &job.grid);
  const RefineOptions refine;

  FileStore store;  // the checkpoint: refused if it belongs to another job
  const std::string key = TableJobKey(job, refine);
  if (Status p = store.Open(out + ".checkpoint", key, false, TableJobRecords(job)); !p.ok())
    return std::fprintf(stderr, "%s\n", p.message().c_str()), 2;

  JobContext context;
  context.threads = 2;
  context.stop = StopToken(&g_stop);
  long computed = 0;
  context.on_point = [&] { g_stop = g_stop || ++computed == stop_after; };
  const TableJobResult r = RunTableJob(job, refine, store, context);
  if (r.summary.interrupted) {
    std::printf("interrupted: %zu of %zu done, kept in %s\n", r.summary.done, r.summary.total,
                store.name().c_str());
    return 130;
  }
  if (Status p = WriteFileAtomic(out, r.csv); !p.ok())
    return std::fprintf(stderr, "%s\n", p.message().c_str()), 1;
  store.Remove();
  std::printf("%zu rows, %zu points resumed: %s\n", r.rows.size(), r.summary.resumed_points,
              out.c_str());
  return 0;
}
