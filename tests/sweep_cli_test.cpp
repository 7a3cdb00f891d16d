// `tandemtune sweep` and `tandemtune table` end to end: files, determinism across thread counts,
// resume after an interruption, and bad input (docs/reliability.md).
#include <cmath>

#include "cli_fixture.hpp"

namespace {

using namespace tandemtune::testing_cli;
namespace fs = std::filesystem;

constexpr const char* kSmallTable = "table --masses 3:1:5 --pz 100:10:150";
constexpr const char* kSmallSweep = "sweep --masses 4,5 --pz 100:20:160 --sweep follower.d_z=1,2";

TEST_F(Cli, SweepWritesOneRowPerPointInGridOrderAndASummary) {
  const Result r = Tool(std::string(kSmallSweep) + " --threads 2 --out s.csv");
  ASSERT_EQ(r.code, 0) << r.err;
  const std::vector<std::string> lines = Split(Slurp(dir_ / "s.csv"), '\n');
  ASSERT_EQ(lines.size(), 1u + 2 * 4 * 2);
  EXPECT_EQ(lines[0],
            "mass_kg,pz_rpm_per_N,err_m,status,peak_abs_m,max_m,min_m,rms_m,iae_m_s,final_m,"
            "follower.d_z_rpm_s_per_N");
  EXPECT_EQ(lines[1].substr(0, 8), "4,100,0.");
  EXPECT_EQ(lines[1].substr(lines[1].size() - 2), ",1");
  EXPECT_EQ(lines[2].substr(0, 6), "4,100,");
  EXPECT_EQ(lines[2].substr(lines[2].size() - 2), ",2");
  EXPECT_EQ(lines[3].substr(0, 6), "4,120,");
  EXPECT_EQ(lines[16].substr(0, 6), "5,160,");
  for (std::size_t i = 1; i < lines.size(); ++i) {
    const std::vector<std::string> cells = Split(lines[i], ',');
    ASSERT_EQ(cells.size(), 11u);
    EXPECT_EQ(cells[3], "ok");
    EXPECT_EQ(cells[2], cells[4]);  // the default tuning metric is the peak
  }
  EXPECT_EQ(Files(), (std::vector<std::string>{"s.csv", "s.csv.summary.json"}));
  const std::string summary = Slurp(dir_ / "s.csv.summary.json");
  EXPECT_NE(summary.find("\"grid_points\": 16"), std::string::npos) << summary;
  EXPECT_NE(summary.find("\"threads\": 2"), std::string::npos);
}

TEST_F(Cli, SweepAndTableGiveTheSameBytesWithOneAndTwoThreads) {
  ASSERT_EQ(Tool(std::string(kSmallSweep) + " --threads 1 --out s1.csv").code, 0);
  ASSERT_EQ(Tool(std::string(kSmallSweep) + " --threads 2 --out s2.csv").code, 0);
  EXPECT_EQ(Slurp(dir_ / "s1.csv"), Slurp(dir_ / "s2.csv"));
  ASSERT_EQ(Tool(std::string(kSmallTable) + " --threads 1 --out t1.csv").code, 0);
  ASSERT_EQ(Tool(std::string(kSmallTable) + " --threads 2 --out t2.csv").code, 0);
  EXPECT_EQ(Slurp(dir_ / "t1.csv"), Slurp(dir_ / "t2.csv"));
}

TEST_F(Cli, TableHasTheAdaptationColumnsAndRefinesInsideTheGrid) {
  ASSERT_EQ(Tool(std::string(kSmallTable) + " --out t.csv").code, 0);
  const std::vector<std::string> lines = Split(Slurp(dir_ / "t.csv"), '\n');
  ASSERT_EQ(lines.size(), 4u);
  EXPECT_EQ(lines[0],
            "mass_kg,pz_grid_rpm_per_N,err_grid_m,pz_opt_rpm_per_N,err_opt_m,evals,status,"
            "nlopt_result");
  for (std::size_t i = 1; i < lines.size(); ++i) {
    const std::vector<std::string> c = Split(lines[i], ',');
    ASSERT_EQ(c.size(), 8u) << lines[i];
    EXPECT_LE(std::stod(c[4]), std::stod(c[2]));
    EXPECT_LE(std::abs(std::stod(c[3]) - std::stod(c[1])), 10.0);
    EXPECT_TRUE(c[6] == "ok" || c[6] == "at_bound") << c[6];
  }
}

// An interruption keeps the checkpoint; the rerun computes only the rest and writes the same bytes
// as an uninterrupted run. The fault hook stops after N points (deterministically, no timing).
struct Interruptions {
  const char* command;
  int first_stop;   // points after which the first run stops
  int second_stop;  // ... and the second one (0: the second run finishes)
};
void PrintTo(const Interruptions& i, std::ostream* os) {
  *os << "'" << i.command << "' stop " << i.first_stop << "," << i.second_stop;
}

class Resume : public Cli, public ::testing::WithParamInterface<Interruptions> {};

TEST_P(Resume, AfterAnInterruptionGivesIdenticalBytes) {
  const std::string command = GetParam().command;
  const auto stop = [](int n) { return "TANDEMTUNE_FAULT_STOP_AFTER=" + std::to_string(n); };
  ASSERT_EQ(Tool(command + " --threads 2 --out ref.csv").code, 0);
  Spit(dir_ / "out.csv", "previous result\n");
  const Result first =
      HookedTool(command + " --threads 2 --out out.csv", stop(GetParam().first_stop));
  EXPECT_EQ(first.code, 130) << first.err;
  EXPECT_NE(first.err.find("run the same command again to resume"), std::string::npos);
  EXPECT_EQ(Slurp(dir_ / "out.csv"), "previous result\n");  // not clobbered
  ASSERT_TRUE(fs::exists(dir_ / "out.csv.checkpoint"));
  if (GetParam().second_stop > 0) {  // interrupted twice, with another thread count in between
    const Result second =
        HookedTool(command + " --threads 1 --out out.csv", stop(GetParam().second_stop));
    EXPECT_EQ(second.code, 130) << second.err;
  }
  const Result last = Tool(command + " --threads 2 --out out.csv");
  ASSERT_EQ(last.code, 0) << last.err;
  EXPECT_NE(last.out.find("resumed"), std::string::npos);
  EXPECT_EQ(Slurp(dir_ / "out.csv"), Slurp(dir_ / "ref.csv"));
  EXPECT_FALSE(fs::exists(dir_ / "out.csv.checkpoint"));
}

INSTANTIATE_TEST_SUITE_P(SweepAndTable, Resume,
                         ::testing::Values(Interruptions{kSmallSweep, 5, 5},
                                           Interruptions{kSmallTable, 7, 7},
                                           // 18 grid points, then a stop among the refinements
                                           Interruptions{kSmallTable, 19, 0}));

TEST_F(Cli, ACheckpointOfAnotherRunIsRefusedUnlessFresh) {
  EXPECT_EQ(
      HookedTool(std::string(kSmallTable) + " --out t.csv", "TANDEMTUNE_FAULT_STOP_AFTER=3").code,
      130);
  const Result other = Tool("table --masses 3:1:5 --pz 100:10:160 --out t.csv");
  EXPECT_EQ(other.code, 2);
  EXPECT_EQ(
      other.err,
      "tandemtune: error: t.csv.checkpoint: a checkpoint of another run (other scenario, grid, "
      "options or version); rerun with --fresh to discard it\n");
  EXPECT_FALSE(fs::exists(dir_ / "t.csv"));
  const Result fresh = Tool("table --masses 3:1:5 --pz 100:10:160 --out t.csv --fresh");
  EXPECT_EQ(fresh.code, 0) << fresh.err;
  EXPECT_NE(fresh.out.find("(0 points resumed)"), std::string::npos) << fresh.out;
}

struct BadGrid {
  const char* args;
  const char* error_line;
};
void PrintTo(const BadGrid& b, std::ostream* os) {
  *os << "'" << b.args << "'";
}

class GridCliRejects : public Cli, public ::testing::WithParamInterface<BadGrid> {};

TEST_P(GridCliRejects, WithExitCode2OneLineAndNoOutputFile) {
  const Result r = Tool(std::string(GetParam().args) + " --out out.csv");
  EXPECT_EQ(r.code, 2);
  EXPECT_EQ(r.err, std::string(GetParam().error_line) + "\n");
  EXPECT_EQ(Files(), std::vector<std::string>{});
}

INSTANTIATE_TEST_SUITE_P(
    BadInputs, GridCliRejects,
    ::testing::Values(
        BadGrid{"sweep --pz ''", "tandemtune: error: --pz: empty list of values"},
        BadGrid{"table --pz 40:0:210", "tandemtune: error: --pz: range step must be > 0 (got 0)"},
        BadGrid{"sweep --pz 40:-5:210", "tandemtune: error: --pz: range step must be > 0 (got -5)"},
        BadGrid{"table --masses 5:0.25:0",
                "tandemtune: error: --masses: range end 0 is below its start 5"},
        BadGrid{"sweep --masses -1:1:2",
                "tandemtune: error: --masses: must be in [0, 200] (got -1)"},
        BadGrid{"table --pz 0,40", "tandemtune: error: --pz: must be in (0, 1e9] (got 0)"},
        // Masses beyond any beam two quadrotors carry are not results (they ran "ok" with empty
        // metrics, and table took an optimum from them).
        BadGrid{"sweep --masses 1e154,1e300",
                "tandemtune: error: --masses: must be in [0, 200] (got 1e+154)"},
        BadGrid{"table --pz 50,40",
                "tandemtune: error: --pz: gains must be strictly ascending (40 "
                "follows 50)"},
        BadGrid{"sweep --sweep foo.bar=1,2",
                "tandemtune: error: --sweep foo.bar: unknown parameter"},
        BadGrid{"sweep --sweep follower.d_z",
                "tandemtune: error: --sweep: expected key=values, got "
                "'follower.d_z'"},
        BadGrid{"sweep --sweep follower.d_z=-1,1",
                "tandemtune: error: --sweep follower.d_z: must be in [0, 1e6] (got -1)"},
        BadGrid{"sweep --sweep follower.p_z=1,2",
                "tandemtune: error: --sweep follower.p_z: use --pz or --gain"},
        BadGrid{"table --set foo=1", "tandemtune: error: --set foo: unknown parameter"},
        BadGrid{"sweep --threads 0",
                "tandemtune: error: --threads: must be a whole number from 1 to 1024 (got '0')"},
        BadGrid{"table --threads two",
                "tandemtune: error: --threads: must be a whole number from 1 to 1024 (got 'two')"},
        BadGrid{"table --xtol 0", "tandemtune: error: --xtol: must be > 0 (got 0)"},
        BadGrid{"table --max-evals 0", "tandemtune: error: --max-evals: must be >= 1 (got 0)"},
        BadGrid{"sweep --sweep simulation.horizon=15,0.002",
                "tandemtune: error: grid: grid point 1: simulation.output_step: must be smaller "
                "than simulation.horizon = 0.002 (got 0.004)"}));

}  // namespace

namespace {

using namespace tandemtune::testing_cli;

// `bench` on a small grid: the figures it promises are in its JSON, and the fast path's accuracy
// holds there. Timings are measured, never asserted.
TEST_F(Cli, BenchReportsThroughputAndTheFastPathsAccuracy) {
  const Result r = Tool(
      "bench --repeats 1 --masses 2,5 --pz 100:25:200 --threads 2 --realistic "
      "--realistic-samples 2 --json b.json");
  ASSERT_EQ(r.code, 0) << r.err;
  const std::string json = Slurp(dir_ / "b.json");
  for (const char* key :
       {"\"runs_per_s\"", "\"threads\": 2", "\"grid_runs\": 10", "\"wall_s\"",
        "\"speedup_vs_1_thread\"", "\"max_err_vs_cvode_m\"", "\"rhs_ns_per_eval\"",
        "\"time_to_accuracy\"", "\"integrator\": \"rk4_dense\""}) {
    EXPECT_NE(json.find(key), std::string::npos) << key;
  }
  const std::size_t at = json.find("\"max_err_vs_cvode_m\": ");
  EXPECT_LT(std::stod(json.substr(at + 22)), 1e-5);
  EXPECT_NE(r.out.find("time to accuracy"), std::string::npos);
  // The realistic tables on the same grid, 2 samples and the nominal run at each point.
  for (const char* key :
       {"\"realistic_samples\": 2", "\"realistic_runs\": 30", "\"realistic_physical_runs\": 30",
        "\"realistic_tables_identical\": true", "\"realistic_physical_tables_identical\": true",
        "\"realistic_table_s\"", "\"realistic_physical_table_scalar_s\""}) {
    EXPECT_NE(json.find(key), std::string::npos) << key;
  }
  EXPECT_NE(r.out.find("realistic tables (2 samples at the 95th percentile, 2 threads):"),
            std::string::npos)
      << r.out;
  EXPECT_EQ(Tool("bench --realistic-samples 0").err,
            "tandemtune: error: --realistic-samples: must be at least 1 (got 0)\n");
  EXPECT_EQ(Tool("bench --coupling physical --realistic").err,
            "tandemtune: error: --realistic: only with --coupling paper (it measures both "
            "couplings' realistic tables)\n");
}

}  // namespace
