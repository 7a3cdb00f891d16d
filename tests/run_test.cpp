// `tandemtune run` end to end on a reduced grid, and the installed package used from a separate
// project.
#include <cmath>
#include <cstdio>
#include <regex>
#include <set>

#include "cli_fixture.hpp"

namespace {

using namespace tandemtune::testing_cli;
namespace fs = std::filesystem;

constexpr const char* kGrid = "--masses 0:1:5 --pz 60:20:200";
constexpr const char* kReduced =
    "--masses 0:1:5 --pz 60:20:200 --validate-masses 0.5:1.5:5 --rules 2 --threads 2";

// Decodes an image with matplotlib (a real decoder) and returns "rows cols", or "" on failure.
std::string DecodedSize(const fs::path& png) {
  const std::string cmd = "/usr/bin/python3 -c \"import matplotlib.image as m; a = m.imread('" +
                          png.string() + "'); print(a.shape[0], a.shape[1])\" 2>/dev/null";
  std::FILE* pipe = ::popen(cmd.c_str(), "r");
  char line[64] = {0};
  const bool read = std::fgets(line, sizeof line, pipe) != nullptr;
  ::pclose(pipe);
  std::string s = read ? line : "";
  while (!s.empty() && s.back() == '\n') s.pop_back();
  return s;
}

// One run (each CTest test is its own process), then every check of docs/cli.md's `run` on its
// files.
TEST_F(Cli, RunOnAReducedGridWritesAConsistentReportWithEveryFigure) {
  const Result r = Tool(std::string("run --out r ") + kReduced);
  ASSERT_EQ(r.code, 0) << r.out << r.err;
  const std::string out_ = r.out;
  {
    SCOPED_TRACE("WritesEveryFileWithItsStableName");
    for (const char* name :
         {"report.md", "sweep.csv", "table.csv", "model.json", "pz_schedule.hpp", "schedule.fis",
          "schedule.fll", "validate.csv", "scenario.yaml", "schedule_curve.csv", "membership.csv",
          "article_table1.csv", "article_table2.csv", "article_table3.csv",
          "timeseries_5kg_fixed.csv", "timeseries_5kg_schedule.csv", "timeseries_4kg_schedule.csv",
          "run.summary.json"}) {
      EXPECT_TRUE(fs::exists(dir_ / "r" / name)) << name;
    }
    EXPECT_FALSE(fs::exists(dir_ / "r" / "table.csv.checkpoint"));
    EXPECT_FALSE(fs::exists(dir_ / "r" / "validate.csv.checkpoint"));
    for (const char* stage : {"[1/6]", "[2/6]", "[3/6]", "[4/6]", "[5/6]", "[6/6]", "report.md"}) {
      EXPECT_NE(out_.find(stage), std::string::npos) << stage;
    }
  }
  {
    SCOPED_TRACE("EveryFigureDecodesWithTheExpectedSize");
    const std::vector<std::string> names = {"err_vs_pz",    "pz_opt_vs_mass", "membership",
                                            "trajectories", "waveforms",      "heatmap"};
    for (const std::string& n : names) {
      EXPECT_EQ(DecodedSize(dir_ / "r" / "figures" / (n + ".png")), "500 800") << n;
      const std::string svg = Slurp(dir_ / "r" / "figures" / (n + ".svg"));
      EXPECT_NE(svg.find("<svg"), std::string::npos) << n;
      EXPECT_NE(svg.find("viewBox=\"0 0 576 360\""), std::string::npos) << n;
    }
  }
  {
    SCOPED_TRACE("EveryLinkInTheReportResolves");
    const std::string report = Slurp(dir_ / "r" / "report.md");
    const std::regex link(R"(\]\(([^)]+)\))");
    std::set<std::string> targets;
    for (auto it = std::sregex_iterator(report.begin(), report.end(), link);
         it != std::sregex_iterator(); ++it) {
      targets.insert((*it)[1]);
    }
    EXPECT_GE(targets.size(), 20u);
    for (const std::string& t : targets) EXPECT_TRUE(fs::exists(dir_ / "r" / t)) << t;
  }
  {
    SCOPED_TRACE("TheReportsTablesMatchTheCsvFiles");
    const std::string report = Slurp(dir_ / "r" / "report.md");
    // Table 2 rows: | mP | grid | refined | err [cm] | status | …
    const std::vector<std::string> table = Split(Slurp(dir_ / "r" / "table.csv"), '\n');
    ASSERT_EQ(table.size(), 7u);
    for (std::size_t i = 1; i < table.size(); ++i) {
      const std::vector<std::string> c = Split(table[i], ',');
      char row[200];
      std::snprintf(row, sizeof row, "| %g | %.2f | %.2f | %.2f | %s |", std::stod(c[0]),
                    std::stod(c[1]), std::stod(c[3]), 100 * std::stod(c[4]), c[6].c_str());
      EXPECT_NE(report.find(row), std::string::npos) << row;
    }
    // Table 1 rows at 5 kg from sweep.csv: | P_Z | this run [cm] | article |
    for (const std::string& line : Split(Slurp(dir_ / "r" / "sweep.csv"), '\n')) {
      const std::vector<std::string> c = Split(line, ',');
      if (c[0] != "5") continue;
      char row[100];
      std::snprintf(row, sizeof row, "\n| %g | %.2f |", std::stod(c[1]), 100 * std::stod(c[2]));
      EXPECT_NE(report.find(row), std::string::npos) << row;
    }
    // The fit figures are the model's.
    const std::string model = Slurp(dir_ / "r" / "model.json");
    const std::size_t at = model.find("\"rmse\": ");
    char rmse[64];
    std::snprintf(rmse, sizeof rmse, "Training RMSE %.4f rpm/N", std::stod(model.substr(at + 8)));
    EXPECT_NE(report.find(rmse), std::string::npos) << rmse;
  }
  {
    SCOPED_TRACE("ItsTableIsTheSameBytesAsTheTableCommands");
    ASSERT_EQ(Tool(std::string("table --threads 1 --out t.csv ") + kGrid).code, 0);
    EXPECT_EQ(Slurp(dir_ / "t.csv"), Slurp(dir_ / "r" / "table.csv"));
    ASSERT_EQ(
        Tool("fit --table r/table.csv --scenario r/scenario.yaml --rules 2 --out m.json").code, 0);
    // The recorded file names differ ("table.csv" inside the run); everything else is equal.
    std::string a = Slurp(dir_ / "m.json"), b = Slurp(dir_ / "r" / "model.json");
    a.replace(a.find("\"r/table.csv\""), 13, "\"table.csv\"");
    a.replace(a.find("\"r/scenario.yaml\""), 17, "\"scenario.yaml\"");
    EXPECT_EQ(a, b);
  }
}

TEST_F(Cli, RunRefusesBadInputBeforeWritingAnything) {
  Result r = Tool("run --out r --masses 0:1:3");
  EXPECT_EQ(r.code, 2);
  EXPECT_EQ(r.err,
            "tandemtune: error: --rules: 6 rules need at least 12 points (2 per rule), the table "
            "has 4 (from --masses)\n");
  r = Tool("run --out r --fixed-pz -5");
  EXPECT_EQ(r.code, 2);
  EXPECT_EQ(r.err, "tandemtune: error: --fixed-pz: must be in (0, 1e9] (got -5)\n");
  EXPECT_FALSE(fs::exists(dir_ / "r"));
}

// (That the same inputs give the same result files whatever the thread count is checked in process:
// Run.GivesTheSameResultFilesWithOneAndTwoThreads in run_folder_test.cpp.)

// cmake --install into a prefix; a separate project finds the package, links the libraries and
// compiles the generated header alone; the installed CLI finds its plotting script.
TEST_F(Cli, TheInstalledPackageWorksFromASeparateProject) {
  const fs::path prefix = dir_ / "prefix";
  auto sh = [&](const std::string& cmd) {
    const int status =
        std::system(("(" + cmd + ") > '" + (dir_ / "log.txt").string() + "' 2>&1").c_str());
    return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  };
  ASSERT_EQ(sh("cmake --install '" TANDEMTUNE_BINARY_DIR "' --prefix '" + prefix.string() + "'"), 0)
      << Slurp(dir_ / "log.txt");
  const fs::path installed = prefix / "bin" / "tandemtune";
  ASSERT_TRUE(fs::exists(installed));
  ASSERT_TRUE(fs::exists(prefix / "share" / "tandemtune" / "plot.py"));
  ASSERT_EQ(sh("cd '" + dir_.string() + "' && env -u TANDEMTUNE_PLOT_SCRIPT '" +
               installed.string() + "' run --out r " + kReduced),
            0)
      << Slurp(dir_ / "log.txt");
  EXPECT_TRUE(fs::exists(dir_ / "r" / "figures" / "heatmap.png"));
  const fs::path build = dir_ / "consumer-build";
  ASSERT_EQ(sh("cmake -S '" TANDEMTUNE_SOURCE_DIR "/tests/consumer' -B '" + build.string() +
               "' -DCMAKE_PREFIX_PATH='" + prefix.string() + "' -DCMAKE_CXX_FLAGS='" +
               TANDEMTUNE_CONSUMER_FLAGS + "' -DSCHEDULE_DIR='" + (dir_ / "r").string() +
               "' && cmake --build '" + build.string() + "' -j2"),
            0)
      << Slurp(dir_ / "log.txt");
  ASSERT_EQ(sh("'" + (build / "consumer").string() + "'"), 0) << Slurp(dir_ / "log.txt");
  EXPECT_NE(Slurp(dir_ / "log.txt").find("status ok"), std::string::npos);
  ASSERT_EQ(sh("'" + (build / "header_user").string() + "'"), 0);
  EXPECT_GT(std::stod(Slurp(dir_ / "log.txt")), 50.0);

  // examples/resumable_table, built against the same package: stopped after 40 points it keeps
  // them and writes no table; run again it resumes and writes the CLI's table, byte for byte.
  const fs::path example = dir_ / "example-build";
  ASSERT_EQ(
      sh("cmake -S '" TANDEMTUNE_SOURCE_DIR "/examples/resumable_table' -B '" + example.string() +
         "' -DCMAKE_PREFIX_PATH='" + prefix.string() + "' -DCMAKE_CXX_FLAGS='" +
         TANDEMTUNE_CONSUMER_FLAGS + "' && cmake --build '" + example.string() + "' -j2"),
      0)
      << Slurp(dir_ / "log.txt");
  const std::string program =
      "'" + (example / "resumable_table").string() + "' '" + (dir_ / "t.csv").string() + "'";
  ASSERT_EQ(sh(program + " 40"), 130) << Slurp(dir_ / "log.txt");
  EXPECT_NE(Slurp(dir_ / "log.txt").find("interrupted: "), std::string::npos);
  EXPECT_FALSE(fs::exists(dir_ / "t.csv"));
  EXPECT_TRUE(fs::exists(dir_ / "t.csv.checkpoint"));
  ASSERT_EQ(sh(program), 0) << Slurp(dir_ / "log.txt");
  const std::string resumed = Slurp(dir_ / "log.txt");
  const std::size_t at = resumed.find("points resumed");
  ASSERT_NE(at, std::string::npos) << resumed;
  EXPECT_GE(std::stoi(resumed.substr(resumed.find(", ") + 2)), 40) << resumed;
  EXPECT_FALSE(fs::exists(dir_ / "t.csv.checkpoint"));
  ASSERT_EQ(sh("cd '" + dir_.string() + "' && '" + installed.string() +
               "' table --masses 0:0.5:5 --pz 40:10:210 --out cli.csv"),
            0)
      << Slurp(dir_ / "log.txt");
  EXPECT_EQ(Slurp(dir_ / "t.csv"), Slurp(dir_ / "cli.csv"));
}

}  // namespace
