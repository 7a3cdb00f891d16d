// The pipeline library's defences (docs/reliability.md): messages made one printable
// line, outputs written only to regular files through unguessable temporaries, reads bounded before
// they start, paths compared as files, and checkpoint records checked before they are believed.
#include <fcntl.h>
#include <gtest/gtest.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>
#include <sstream>
#include <thread>

#include "tandemtune/core/scenario_schema.hpp"
#include "tandemtune/core/scenario_yaml.hpp"
#include "tandemtune/core/text.hpp"
#include "tandemtune/engine/analyze.hpp"
#include "tandemtune/engine/checkpoint.hpp"
#include "tandemtune/engine/file_io.hpp"
#include "tandemtune/engine/grid_request.hpp"
#include "tandemtune/engine/jobs.hpp"
#include "tandemtune/engine/records.hpp"
#include "tandemtune/engine/scenario_inputs.hpp"
#include "tandemtune/studies/benchmark.hpp"
#include "tandemtune/studies/figures.hpp"
#include "tandemtune/studies/run_request.hpp"

namespace {

using namespace tandemtune;
namespace fs = std::filesystem;

class Folder : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() /
           ("tandemtune_pipeline_" + std::to_string(::getpid()) + "_" +
            ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  std::string At(const std::string& name) const { return (dir_ / name).string(); }
  static std::string Slurp(const std::string& path) {
    std::ifstream in(path, std::ios::binary);
    std::ostringstream s;
    s << in.rdbuf();
    return s.str();
  }
  static void Spit(const std::string& path, const std::string& text) {
    std::ofstream(path, std::ios::binary) << text;
  }
  std::vector<std::string> Names() const {
    std::vector<std::string> names;
    for (const auto& e : fs::directory_iterator(dir_)) names.push_back(e.path().filename());
    std::sort(names.begin(), names.end());
    return names;
  }
  fs::path dir_;
};

TEST(Echo, EscapesControlCharactersAndCutsLongText) {
  EXPECT_EQ(Echo("plain"), "plain");
  EXPECT_EQ(Echo("a\nb\tc\x1b[31md"), "a\\nb\\tc\\x1b[31md");
  EXPECT_EQ(Echo(std::string("nul\0byte", 8)), "nul\\0byte");
  EXPECT_EQ(Echo("back\\slash"), "back\\\\slash");
  EXPECT_EQ(Echo("\xff\xfe"), "\\xff\\xfe");        // not UTF-8
  EXPECT_EQ(Echo("m\xc3\xa9tre"), "m\xc3\xa9tre");  // UTF-8 is kept
  const std::string long_text(10000, 'x');
  const std::string cut = Echo(long_text);
  EXPECT_LE(cut.size(), kMaxEcho + 3);
  EXPECT_TRUE(cut.ends_with("...")) << cut;
  EXPECT_EQ(OneLine("line one\nline two"), "line one\\nline two");
  EXPECT_EQ(ValidUtf8("a\xff"
                      "b"),
            "a\xEF\xBF\xBD"
            "b");
}

TEST_F(Folder, AnOutputThatIsNotARegularFileIsRefusedAndLeftAsItWas) {
  ASSERT_EQ(::mkfifo(At("fifo").c_str(), 0644), 0);
  fs::create_directory(At("folder"));
  fs::create_symlink(At("fifo"), At("link_to_fifo"));
  fs::create_symlink(At("nothing"), At("dangling"));
  for (const char* name : {"fifo", "folder", "link_to_fifo", "dangling"}) {
    IoPlan plan;
    plan.AddOutput("--out", At(name));
    EXPECT_NE(plan.Check().message(), "") << name;
    EXPECT_NE(WriteFileAtomic(At(name), "x").message(), "") << name;
  }
  EXPECT_EQ(NodeKind(At("fifo")), "a FIFO");
  EXPECT_EQ(NodeKind(At("link_to_fifo")), "a FIFO");
  EXPECT_EQ(NodeKind(At("folder")), "a folder");
  EXPECT_TRUE(fs::is_symlink(At("dangling")));
  IoPlan plan;
  plan.AddOutput("--out", At("fifo"));
  EXPECT_EQ(plan.Check().message(),
            "--out: " + At("fifo") +
                " is a FIFO, not a regular file; outputs are written only to regular "
                "files");
}

TEST_F(Folder, ASymlinkToARegularFileIsFollowedAndKept) {
  Spit(At("target.csv"), "old\n");
  fs::create_symlink("target.csv", At("link.csv"));
  ASSERT_EQ(WriteFileAtomic(At("link.csv"), "new\n").message(), "");
  EXPECT_TRUE(fs::is_symlink(At("link.csv")));
  EXPECT_EQ(Slurp(At("target.csv")), "new\n");
}

TEST_F(Folder, TheTemporaryIsCreatedExclusivelyBesideTheTargetAndRemovedOnFailure) {
  {
    AtomicFileWriter writer;
    ASSERT_EQ(writer.Open(At("out.csv")).message(), "");
    const fs::path temporary = writer.temporary();
    EXPECT_EQ(temporary.parent_path(), dir_);
    EXPECT_TRUE(temporary.filename().string().starts_with(".out.csv.tandemtune-" +
                                                          std::to_string(::getpid()) + "-"));
    EXPECT_TRUE(fs::is_regular_file(fs::symlink_status(temporary)));
    ASSERT_EQ(writer.Write("partial").message(), "");
  }  // destroyed without Commit: the temporary goes, the target never appeared
  EXPECT_EQ(Names(), std::vector<std::string>{});
  // The target turned into a FIFO while it was being written: never renamed over.
  AtomicFileWriter writer;
  ASSERT_EQ(writer.Open(At("late.csv")).message(), "");
  ASSERT_EQ(::mkfifo(At("late.csv").c_str(), 0644), 0);
  EXPECT_NE(writer.Commit().message(), "");
  EXPECT_EQ(NodeKind(At("late.csv")), "a FIFO");
  EXPECT_EQ(Names(), std::vector<std::string>{"late.csv"});
}

TEST_F(Folder, StaleTemporariesOfDeadProcessesGoAndNothingElseDoes) {
  // A process that has ended: its pid is free (and not ours).
  const pid_t child = ::fork();
  if (child == 0) ::_exit(0);
  ::waitpid(child, nullptr, 0);
  const std::string dead = ".out.csv.tandemtune-" + std::to_string(child) + "-AbC123";
  const std::string alive = ".out.csv.tandemtune-" + std::to_string(::getppid()) + "-AbC123";
  const std::string other = ".other.csv.tandemtune-" + std::to_string(child) + "-AbC123";
  const std::string link = ".out.csv.tandemtune-" + std::to_string(child) + "-LiNk12";
  Spit(At(dead), "stale");
  Spit(At(alive), "in use");
  Spit(At(other), "another output's");
  Spit(At("victim"), "keep");
  fs::create_symlink(At("victim"), At(link));
  ASSERT_EQ(WriteFileAtomic(At("out.csv"), "result\n").message(), "");
  EXPECT_FALSE(fs::exists(At(dead)));
  EXPECT_TRUE(fs::exists(At(alive)));
  EXPECT_TRUE(fs::exists(At(other)));
  EXPECT_TRUE(fs::is_symlink(At(link)));
  EXPECT_EQ(Slurp(At("victim")), "keep");
  EXPECT_EQ(Slurp(At("out.csv")), "result\n");
}

TEST_F(Folder, ReadsAreBoundedBeforeTheyStart) {
  std::string text;
  // A regular file over the limit is refused from its size: a sparse 1 GiB file reads nothing.
  {
    const int fd = ::open(At("huge.yaml").c_str(), O_CREAT | O_WRONLY, 0644);
    ASSERT_EQ(::ftruncate(fd, off_t{1} << 30), 0);
    ::close(fd);
  }
  EXPECT_EQ(ReadFileBounded(At("huge.yaml"), 1 << 20, "a scenario", &text).message(),
            "is larger than 1 MiB, the limit for a scenario");
  // A device is read up to the limit and one byte more.
  const auto start = std::chrono::steady_clock::now();
  EXPECT_EQ(ReadFileBounded("/dev/zero", 1 << 20, "a scenario", &text).message(),
            "is larger than 1 MiB, the limit for a scenario");
  EXPECT_LT(std::chrono::steady_clock::now() - start, std::chrono::seconds(5));
  EXPECT_EQ(ReadFileBounded(dir_.string(), 1 << 20, "a scenario", &text).message(),
            "is a folder, not a file");
  EXPECT_EQ(ReadFileBounded(At("missing"), 1 << 20, "a scenario", &text).message(),
            "cannot read: No such file or directory");
  Spit(At("small"), "payload:\n  mass: 1\n");
  ASSERT_EQ(ReadFileBounded(At("small"), 1 << 20, "a scenario", &text).message(), "");
  EXPECT_EQ(text, "payload:\n  mass: 1\n");
  // A pipe within the limit is read whole.
  ASSERT_EQ(::mkfifo(At("pipe").c_str(), 0644), 0);
  std::thread writer([&] { Spit(At("pipe"), std::string(3000, 'y')); });
  ASSERT_EQ(ReadFileBounded(At("pipe"), 1 << 20, "a scenario", &text).message(), "");
  writer.join();
  EXPECT_EQ(text.size(), 3000u);
}

TEST_F(Folder, PathsAreComparedAsFilesNotAsStrings) {
  Spit(At("in.yaml"), "x");
  fs::create_hard_link(At("in.yaml"), At("hard.csv"));
  fs::create_symlink("in.yaml", At("soft.csv"));
  for (const std::string& out : {At("hard.csv"), At("soft.csv"), (dir_ / "." / "in.yaml").string(),
                                 (dir_ / "sub" / ".." / "in.yaml").string()}) {
    fs::create_directories(dir_ / "sub");
    IoPlan plan;
    plan.AddInput("--scenario", At("in.yaml"));
    plan.AddOutput("--out", out);
    EXPECT_EQ(plan.Check().message(),
              "--out: " + out + " is also the input --scenario; choose another output");
  }
  IoPlan two;
  two.AddOutput("--header", At("s.hpp"));
  two.AddOutput("--fis", (dir_ / "." / "s.hpp").string());
  EXPECT_EQ(two.Check().message(),
            "--fis: " + (dir_ / "." / "s.hpp").string() + " is also the output --header");
  IoPlan derived;
  derived.AddInput("--scenario", At("t.csv.summary.json"));
  derived.AddOutput("--out", At("t.csv"));
  derived.AddOutput("--out", At("t.csv.summary.json"), "the timing summary of --out");
  EXPECT_EQ(derived.Check().message(),
            "--out: " + At("t.csv.summary.json") +
                " (the timing summary of --out) is also the input --scenario; "
                "choose another output");
}

TEST_F(Folder, ACheckpointKeepsOnlyRecordsWhoseChecksumsHold) {
  const std::string key = "k1";
  std::string text = CheckpointHeader(key) + "\n";
  for (const char* r : {"P 0 a", "P 1 b", "P 2 c"}) {
    text += std::string(r) + " #" + RecordChecksum(key, r) + "\n";
  }
  ParsedCheckpoint p = ParseCheckpoint(text, key);
  EXPECT_EQ(p.kind, ParsedCheckpoint::Kind::kOurs);
  EXPECT_EQ(p.records, (std::vector<std::string>{"P 0 a", "P 1 b", "P 2 c"}));
  // One byte changed in a record, a torn last line, a record with another key's checksum.
  std::string edited = text;
  edited[edited.find("P 1 b") + 4] = 'B';
  edited += "P 3 d #" + RecordChecksum("k2", "P 3 d") + "\nP 4 e #0123";
  p = ParseCheckpoint(edited, key);
  EXPECT_EQ(p.records, (std::vector<std::string>{"P 0 a", "P 2 c"}));
  EXPECT_EQ(p.dropped, 2u);
  EXPECT_EQ(p.first_dropped_line, 3u);
  EXPECT_EQ(ParseCheckpoint(text, "k2").kind, ParsedCheckpoint::Kind::kOtherRun);
  EXPECT_EQ(ParseCheckpoint("my notes\n", key).kind, ParsedCheckpoint::Kind::kNotACheckpoint);
}

TEST_F(Folder, FreshNeverDeletesAFileThatIsNotACheckpoint) {
  Spit(At("t.csv.checkpoint"), "my own notes\n");
  CheckpointFile file;
  const std::string problem =
      file.Open(At("t.csv.checkpoint"), "k", /*fresh=*/true, 1 << 20).message();
  EXPECT_EQ(problem, At("t.csv.checkpoint") +
                         ": exists and is not a tandemtune checkpoint; move it away or choose "
                         "another output");
  EXPECT_EQ(problem.find("--fresh"), std::string::npos);
  EXPECT_EQ(Slurp(At("t.csv.checkpoint")), "my own notes\n");
}

PointResult OkPoint() {
  PointResult p;
  p.status = RunStatus::kOk;
  p.metrics = {0.2, 0.1, -0.2, 0.05, 0.7, 0.01};
  p.stats = {500, 2001};
  return p;
}

TEST(Records, APointRecordThatNoRunCanProduceIsRefused) {
  std::size_t index = 0;
  PointResult p;
  ASSERT_EQ(DecodePoint('P', EncodePoint('P', 3, OkPoint()), MetricKind::kPeakAbs, 8, &index, &p)
                .message(),
            "");
  EXPECT_EQ(index, 3u);
  EXPECT_EQ(p.objective, 0.2);
  const double nan = std::numeric_limits<double>::quiet_NaN();
  struct Case {
    std::string record;
    std::string why;
  };
  PointResult bad = OkPoint();
  std::vector<Case> cases;
  bad.metrics.peak_abs = nan;
  cases.push_back({EncodePoint('P', 1, bad), "ok without metrics"});
  bad = OkPoint();
  bad.metrics = {-0.2, 0.1, -0.2, 0.05, 0.7, 0.01};
  cases.push_back({EncodePoint('P', 1, bad), "peak is not max(|max|, |min|)"});
  bad = OkPoint();
  bad.metrics.rms = 5.0;
  cases.push_back({EncodePoint('P', 1, bad), "metrics that no run gives"});
  bad = OkPoint();
  bad.status = RunStatus::kDiverged;
  cases.push_back({EncodePoint('P', 1, bad), "diverged with metrics"});
  cases.push_back({EncodePoint('P', 9, OkPoint()), "index 9 is beyond the 8 points"});
  cases.push_back({"P 1 ok 0.2", "not a point record"});
  cases.push_back({"Q 1 ok 0.2 0.1 -0.2 0.05 0.7 0.01 500 2001", "not a point record"});
  for (const Case& c : cases) {
    EXPECT_EQ(DecodePoint('P', c.record, MetricKind::kPeakAbs, 8, &index, &p).message(), c.why)
        << c.record;
  }
}

TEST(Records, ARefinedRowMustBeTheGridsOwnAndInsideTheSearchedBracket) {
  const std::vector<double> gains = {100, 110, 120, 130};
  std::vector<PointResult> column(4, OkPoint());
  for (int i = 0; i < 4; ++i) {
    const double e = std::vector<double>{0.3, 0.1, 0.2, 0.4}[static_cast<std::size_t>(i)];
    column[static_cast<std::size_t>(i)].metrics = {e, e, -e / 2, e / 3, e, 0.0};
    column[static_cast<std::size_t>(i)].objective = e;
  }
  TableRow r;
  r.status = RowStatus::kOk;
  r.gain_grid = 110;
  r.err_grid = 0.1;
  r.gain_opt = 112;
  r.err_opt = 0.09;
  r.evals = 12;
  EXPECT_EQ(CheckRow(r, gains, column, 200).message(), "");
  TableRow outside = r;
  outside.gain_opt = 125;  // the bracket is [100, 120]
  EXPECT_EQ(CheckRow(outside, gains, column, 200).message(),
            "a refined optimum outside the searched bounds");
  TableRow worse = r;
  worse.err_opt = 0.2;
  EXPECT_EQ(CheckRow(worse, gains, column, 200).message(),
            "a refined metric that is not finite or worse than the grid's");
  TableRow moved = r;
  moved.gain_grid = 120;
  EXPECT_EQ(CheckRow(moved, gains, column, 200).message(), "a grid optimum that is not the grid's");
  TableRow status = r;
  status.status = RowStatus::kAtBound;
  EXPECT_EQ(CheckRow(status, gains, column, 200).message(),
            "status at_bound where the grid gives ok");
  TableRow evals = r;
  evals.evals = 201;
  EXPECT_EQ(CheckRow(evals, gains, column, 200).message(),
            "201 evaluations where 1 to 200 are possible");
}

// The front ends' requests (docs/cli.md): each refusal names its input by its field, which the CLI
// spells as its flag and the Python module as its keyword.
TEST(Requests, AStatusNamesTheFieldItIsAbout) {
  EXPECT_TRUE(Status().WithField("masses").ok());
  const Status s = Status::Invalid(Field("gain") + " follower.d_z: x").WithField("gain");
  EXPECT_EQ(s.code(), Status::Code::kInvalid);
  EXPECT_EQ(s.field(), "gain");
  EXPECT_EQ(s.message(), Field("gain") + " follower.d_z: x");
}

TEST(Requests, ARunRequestNamesTheInputItRefuses) {
  EXPECT_TRUE(RunRequest().Validate().ok());  // the article's grid
  const auto refused = [](const std::function<void(RunRequest&)>& change) {
    RunRequest r;  // a small grid: each refusal checks every point of it
    r.masses = "1:1:4";
    r.pz = "100:50:200";
    change(r);
    return r.Validate();
  };
  Status s = refused([](RunRequest& r) { r.masses = "0:0:5"; });
  EXPECT_EQ(s.field(), "masses");
  EXPECT_EQ(s.message(), Field("masses") + ": range step must be > 0 (got 0)");
  s = refused([](RunRequest& r) { r.gain = {"follower.p_z=1:1:2"}; });
  EXPECT_EQ(s.field(), "gain");
  EXPECT_EQ(s.message(), Field("gain") + " follower.p_z: give it with " + Field("pz"));
  s = refused([](RunRequest& r) { r.grips = {"pin"}; });
  EXPECT_EQ(s.field(), "grips");
  EXPECT_EQ(s.message(), Field("grips") + ": goes with " + Field("laws"));
  s = refused([](RunRequest& r) {
    r.laws = {"far_end"};
    r.gain = {"follower.d_z=0:1:2"};
  });
  EXPECT_EQ(s.message(), Field("gain") + ": not with " + Field("laws"));
  s = refused([](RunRequest& r) { r.laws = {"bogus"}; });
  EXPECT_EQ(s.field(), "laws");
  s = refused([](RunRequest& r) { r.fixed_pz = "-1"; });
  EXPECT_EQ(s.field(), "fixed_pz");
  EXPECT_EQ(s.message(), Field("fixed_pz") + ": must be in (0, 1e9] (got -1)");
  s = refused([](RunRequest& r) { r.rules = 1; });
  EXPECT_EQ(s.field(), "rules");
  EXPECT_EQ(s.message(),
            Field("rules") + ": must be from 2 to 12 (got 1) (from " + Field("masses") + ")");
  s = refused([](RunRequest& r) { r.masses = "0:0.0025:5", r.pz = "1:0.5:1000"; });
  EXPECT_EQ(s.code(), Status::Code::kInvalid);
  EXPECT_EQ(s.message().rfind("grid: needs an estimated", 0), 0u) << s.message();
}

TEST(Requests, APlannedRunResolvesItsDefaultsAndItsRecipesAreSpelledByTheFrontEnd) {
  const RunPlan plan = PlanRun(RunRequest());
  ASSERT_TRUE(plan.status.ok()) << plan.status.message();
  EXPECT_FALSE(plan.study);
  EXPECT_EQ(plan.masses, "0:0.25:5");
  EXPECT_EQ(plan.validate_masses, "0.1:0.1:5");
  EXPECT_EQ(plan.options.run.masses.size(), 21u);
  EXPECT_EQ(plan.options.run.validate_masses.size(), 50u);
  const Spellings flags = {{"scenario", "--scenario"}, {"out", "--out"},
                           {"masses", "--masses"},     {"pz", "--pz"},
                           {"validate_masses", "--v"}, {"fixed_pz", "--fixed-pz"},
                           {"rules", "--rules"}};
  EXPECT_EQ(flags.Spell(plan.options.run.recipe.command),
            "tandemtune run --scenario scenario.yaml --out reproduced --masses 0:0.25:5 --pz "
            "40:5:210 --v 0.1:0.1:5 --fixed-pz 200 --rules 6");
  RunRequest study;
  study.laws = {"far_end"};
  const RunPlan s = PlanRun(study);
  ASSERT_TRUE(s.status.ok()) << s.status.message();
  EXPECT_TRUE(s.study);
  EXPECT_EQ(s.masses, "0.25:0.25:5");  // the beam refuses the lightest payloads
  EXPECT_EQ(s.options.laws, std::vector<FollowerLawKind>{FollowerLawKind::kFarEnd});
  EXPECT_EQ(s.options.grips, (std::vector<GripKind>{GripKind::kPin, GripKind::kRigid}));
}

TEST_F(Folder, ARunsFilesAreCheckedBeforeItsFolderIsMade) {
  RunRequest r;
  IoPlan plan;
  Status s = PlanRunOutputs(r, &plan);
  EXPECT_EQ(s.field(), "out");
  EXPECT_EQ(s.message(), Field("out") + ": empty path");
  Spit(At("file"), "x");
  r.out = At("file");
  s = PlanRunOutputs(r, &plan);
  EXPECT_EQ(s.message(), Field("out") + ": " + At("file") + " exists and is not a folder");
  Spit(At("report.md"), "x");  // the scenario read is a file the run writes
  r.out = dir_.string();
  r.scenario_path = At("report.md");
  IoPlan clash;
  ASSERT_TRUE(PlanRunOutputs(r, &clash).ok());
  EXPECT_NE(clash.Check().message().find("is also the input " + Field("scenario")),
            std::string::npos)
      << clash.Check().message();
  {
    OutputFolder folder;
    ASSERT_TRUE(folder.Create(At("a/b/c")).ok());
    EXPECT_TRUE(fs::is_directory(At("a/b/c")));
  }
  EXPECT_FALSE(fs::exists(At("a")));  // refused work leaves nothing behind
  OutputFolder kept;
  ASSERT_TRUE(kept.Create(At("a/b")).ok());
  kept.Keep();
  EXPECT_EQ(kept.Create(At("file/x")).field(), "out");
}

TEST(Requests, AGridRequestNamesTheInputItRefuses) {
  const Scenario base;
  const auto made = [&](const std::function<void(GridRequest&)>& change, SweepGrid* grid) {
    GridRequest r;
    change(r);
    std::vector<std::string> warnings;
    *grid = SweepGrid();
    return MakeRequestedGrid(base, r, grid, &warnings);
  };
  SweepGrid grid;
  ASSERT_TRUE(made(
                  [](GridRequest& r) {
                    r.masses = "1:1:3";
                    r.pz = "100:50:200";
                  },
                  &grid)
                  .ok());
  EXPECT_EQ(grid.size(), 9u);
  Status s = made(
      [](GridRequest& r) {
        r.by = "follower.d_z=0:1:2";
        r.masses = "1:1:2";
      },
      &grid);
  EXPECT_EQ(s.field(), "by");
  EXPECT_EQ(s.message(),
            Field("by") + " and " + Field("masses") + " both give the scheduling variable");
  s = made([](GridRequest& r) { r.masses = "0:0:5"; }, &grid);
  EXPECT_EQ(s.field(), "masses");
  EXPECT_EQ(s.message(), Field("masses") + ": range step must be > 0 (got 0)");
  s = made([](GridRequest& r) { r.sweeps = {"payload.mass=1:1:2"}; }, &grid);
  EXPECT_EQ(s.field(), "sweep");
  EXPECT_EQ(s.message(),
            Field("sweep") + " payload.mass: use " + Field("masses") + " or " + Field("by"));
  s = made([](GridRequest& r) { r.gain = {"follower.p_z=1:1:2", "follower.d_z=1:1:2"}; }, &grid);
  EXPECT_EQ(s.field(), "gain");  // only a table takes several gains
  s = made(
      [](GridRequest& r) {  // beyond the library's limit
        r.masses = "0:0.0025:5";
        r.pz = "1:0.5:1000";
      },
      &grid);
  EXPECT_EQ(s.message().rfind("grid: needs an estimated", 0), 0u) << s.message();
  EXPECT_EQ(s.field(), "");
}

TEST_F(Folder, AScenarioIsMadeFromItsInputsInTheirOrder) {
  Scenario s;
  ASSERT_TRUE(
      LoadScenario({{}, {"payload.mass=3"}, {{"mass", "payload.mass", "4"}}, "3", {}}, &s).ok());
  EXPECT_EQ(s.payload.mass, 4.0);  // a dedicated input after the sets
  EXPECT_EQ(s.monte_carlo.samples, 3);
  Status p = LoadScenario({At("missing.yaml"), {"noequals"}, {}, {}, {}}, &s);
  EXPECT_EQ(p.field(), "set");  // every text is checked before the file is read
  EXPECT_EQ(p.message(), Field("set") + ": expected key=value, got 'noequals'");
  p = LoadScenario({{}, {}, {{"mass", "payload.mass", "-1"}}, {}, {}}, &s);
  EXPECT_EQ(p.field(), "mass");
  EXPECT_EQ(p.message(), Field("mass") + ": must be in [0, 200] (got -1)");
  p = LoadScenario({{}, {"payload.mass=-1"}, {}, {}, {}}, &s);
  EXPECT_EQ(p.message(), Field("set") + " payload.mass: must be in [0, 200] (got -1)");
  EXPECT_EQ(LoadScenario({{}, {}, {}, "0", {}}, &s).field(), "samples");
  EXPECT_EQ(LoadScenario({std::string(), {}, {}, {}, {}}, &s).message(),
            Field("scenario") + ": empty path");
  Spit(At("s.yaml"), "payload:\n  mass: -4\n");
  p = LoadScenario({At("s.yaml"), {}, {}, {}, {}}, &s);
  EXPECT_EQ(p.field(), "scenario");
  EXPECT_EQ(p.message().rfind(At("s.yaml") + ": ", 0), 0u) << p.message();
}

TEST(Requests, AnalyzeAndBenchNameTheInputTheyRefuse) {
  AnalyzeOptions analyze;
  EXPECT_TRUE(analyze.Validate().ok());
  analyze.tolerance = 0;
  EXPECT_EQ(analyze.Validate().message(),
            Field("tolerance") + ": must be a positive number (got 0)");
  BenchRequest bench;
  bench.masses = "1:1:2";
  EXPECT_TRUE(bench.Validate().ok());
  bench.repeats = 0;
  EXPECT_EQ(bench.Validate().message(), Field("repeats") + ": must be from 1 to 1000 (got 0)");
  bench.repeats = 1;
  bench.coupling = "foo";
  EXPECT_EQ(bench.Validate().field(), "coupling");
  bench.coupling = "physical";
  bench.pz = "1:1:3";
  EXPECT_EQ(bench.Validate().message(),
            Field("pz") + ": takes one gain with " + Field("coupling") + " physical (got 3)");
  bench.pz = "150";
  bench.realistic = true;
  EXPECT_EQ(bench.Validate().field(), "realistic");
  bench.realistic = false;
  const BenchPlan plan = PlanBench(bench);
  ASSERT_TRUE(plan.status.ok());
  EXPECT_TRUE(plan.physical);
  EXPECT_EQ(plan.physical_options.gain, 150.0);
  EXPECT_EQ(plan.physical_options.masses, (std::vector<double>{1.0, 2.0}));
}

TEST(Requests, TheBenchsRealisticPhysicalScenarioIsRealisticYamlOnThePhysicalCoupling) {
  std::ifstream in(std::string(TANDEMTUNE_SOURCE_DIR) + "/data/scenarios/realistic.yaml");
  std::stringstream text;
  text << in.rdbuf();
  Scenario s;
  ASSERT_TRUE(ApplyScenarioYaml(text.str(), &s).ok());
  for (const auto& [key, value] :
       {std::pair{"simulation.coupling", "physical"}, std::pair{"follower.law", "far_end"},
        std::pair{"grip.kind", "pin"}, std::pair{"monte_carlo.samples", "7"}}) {
    ASSERT_TRUE(ApplyOverride(key, value, &s).ok()) << key;
  }
  EXPECT_EQ(ScenarioToYaml(RealisticPhysicalScenario(7)), ScenarioToYaml(s));
  // The paper table's: the default with its noise, its spread and its quantile, and nothing else.
  Scenario paper;
  for (const auto& [key, value] :
       {std::pair{"disturbance.force_sensor.noise", "0.3"},
        std::pair{"uncertainty.thrust_constant", "0.05"}, std::pair{"tuning.objective", "quantile"},
        std::pair{"tuning.objective_level", "0.95"}, std::pair{"monte_carlo.samples", "7"}}) {
    ASSERT_TRUE(ApplyOverride(key, value, &paper).ok()) << key;
  }
  EXPECT_EQ(ScenarioToYaml(RealisticPaperScenario(7)), ScenarioToYaml(paper));
}

TEST_F(Folder, PlotChecksItsFolderAndItsInputsBeforeWritingAnything) {
  PlotRequest r;
  r.dir = At("nope");
  EXPECT_EQ(WritePlotData(r, {}).message(), Field("dir") + ": " + At("nope") + " is not a folder");
  r.dir = dir_.string();
  r.fixed = "150";
  EXPECT_EQ(WritePlotData(r, {}).message(), Field("scenario") + ", " + Field("set") + " and " +
                                                Field("fixed") + " go with " + Field("model"));
  r.fixed.reset();
  const Status s = WritePlotData(r, {});
  EXPECT_EQ(s.field(), "dir");
  EXPECT_EQ(s.message(), Field("dir") + ": " + dir_.string() +
                             " has no sweep.csv; run `tandemtune run`, or give " + Field("model"));
  r.model = At("m.json");
  Spit(At("m.json"), "{");
  EXPECT_EQ(WritePlotData(r, {}).message().rfind(At("m.json") + ": ", 0), 0u);
  EXPECT_EQ(Names(), (std::vector<std::string>{"m.json"}));
}

}  // namespace
