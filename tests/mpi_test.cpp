// `mpirun -np 2 tandemtune sweep|table|validate` writes the same bytes as one process, and a rank
// that is killed leaves a checkpoint from which the rerun finishes. CI runs as root, so
// Open MPI is told that is allowed.
#include "cli_fixture.hpp"

namespace {

using namespace tandemtune::testing_cli;
namespace fs = std::filesystem;

class Mpi : public Cli {
 protected:
  // `n` ranks of the released tool, or with `env` (a fault hook) of the test build.
  Result Ranks(int n, const std::string& args, const std::string& env = "") {
    const std::string exported = env.empty() ? "" : " -x " + env.substr(0, env.find('='));
    return Run(env.empty() ? TANDEMTUNE_CLI : TANDEMTUNE_CLI_HOOKS, args,
               "OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1 " + env + " '" +
                   TANDEMTUNE_MPIEXEC "' --oversubscribe -np " + std::to_string(n) + exported);
  }
};

TEST_F(Mpi, TwoRanksWriteTheSameBytesAsOneProcess) {
  const std::string sweep = "sweep --masses 0:0.5:5 --pz 60:10:200 --sweep follower.d_z=1,2";
  const std::string table = "table --masses 0:1:5 --pz 60:20:200";
  ASSERT_EQ(Tool(sweep + " --threads 2 --out s1.csv").code, 0);
  ASSERT_EQ(Tool(table + " --threads 2 --out t1.csv").code, 0);
  const Result s = Ranks(2, sweep + " --threads 1 --out s2.csv");
  ASSERT_EQ(s.code, 0) << s.out << s.err;
  const Result t = Ranks(2, table + " --threads 1 --out t2.csv");
  ASSERT_EQ(t.code, 0) << t.out << t.err;
  EXPECT_EQ(Slurp(dir_ / "s1.csv"), Slurp(dir_ / "s2.csv"));
  EXPECT_EQ(Slurp(dir_ / "t1.csv"), Slurp(dir_ / "t2.csv"));
  // One line of output, from rank 0 only.
  EXPECT_EQ(std::count(t.out.begin(), t.out.end(), '\n'), 1) << t.out;
  ASSERT_EQ(Tool("fit --table t1.csv --rules 2 --out m.json").code, 0);
  const std::string validate = "validate --model m.json --masses 0.5:0.5:5 --pz 60:20:200";
  ASSERT_EQ(Tool(validate + " --out v1.csv").code, 0);
  const Result v = Ranks(2, validate + " --threads 1 --out v2.csv");
  ASSERT_EQ(v.code, 0) << v.err;
  EXPECT_EQ(Slurp(dir_ / "v1.csv"), Slurp(dir_ / "v2.csv"));
  EXPECT_FALSE(fs::exists(dir_ / "v2.csv.checkpoint"));
}

TEST_F(Mpi, AKilledRankLeavesACheckpointAndTheRerunFinishes) {
  const std::string sweep = "sweep --masses 0:0.5:5 --pz 60:10:200";
  ASSERT_EQ(Tool(sweep + " --out ref.csv").code, 0);
  const Result killed =
      Ranks(2, sweep + " --threads 1 --out out.csv", "TANDEMTUNE_FAULT_KILL_RANK=1:40");
  EXPECT_NE(killed.code, 0);
  EXPECT_NE((killed.out + killed.err).find("rank 1"), std::string::npos)
      << killed.out << killed.err;
  EXPECT_FALSE(fs::exists(dir_ / "out.csv"));
  ASSERT_TRUE(fs::exists(dir_ / "out.csv.checkpoint"));
  EXPECT_GT(Split(Slurp(dir_ / "out.csv.checkpoint"), '\n').size(), 1u);
  // The rest, with another rank count.
  const Result rerun = Ranks(1, sweep + " --threads 2 --out out.csv");
  ASSERT_EQ(rerun.code, 0) << rerun.err;
  EXPECT_EQ(rerun.out.find("(0 resumed)"), std::string::npos) << rerun.out;
  EXPECT_EQ(Slurp(dir_ / "out.csv"), Slurp(dir_ / "ref.csv"));
}

}  // namespace
