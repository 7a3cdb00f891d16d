// The classes of defect of docs/reliability.md's "Safety", end to end against the real tool
// (docs/reliability.md): each test fails on the tool before the fix. Devices, FIFOs and sockets are
// made inside the test's own folder, never the system's.
#include <signal.h>
#include <spawn.h>
#include <sys/resource.h>
#include <sys/socket.h>
#include <sys/stat.h>
#include <sys/sysmacros.h>
#include <sys/un.h>

#include <chrono>
#include <random>
#include <regex>
#include <thread>

#include "cli_fixture.hpp"
#include "tandemtune/engine/checkpoint.hpp"
#include "tandemtune/engine/records.hpp"

extern char** environ;

namespace {

using namespace tandemtune::testing_cli;
namespace fs = std::filesystem;

constexpr const char* kSmallTable = "table --masses 3:1:5 --pz 100:10:150 --threads 1";
const std::string kArticleTable =
    std::string(TANDEMTUNE_SOURCE_DIR) + "/data/table2_adaptation.csv";

class Safety : public Cli {
 protected:
  // A character device like /dev/null, a FIFO, a socket and a symlink to the device, in the folder.
  void MakeNodes() {
    if (::geteuid() == 0) {
      ASSERT_EQ(::mknod((dir_ / "null").c_str(), S_IFCHR | 0666, ::makedev(1, 3)), 0);
    }
    ASSERT_EQ(::mkfifo((dir_ / "fifo").c_str(), 0644), 0);
    const int fd = ::socket(AF_UNIX, SOCK_STREAM, 0);
    sockaddr_un address{};
    address.sun_family = AF_UNIX;
    // A socket's path holds at most 107 bytes: bound by its name from inside the folder, so that
    // the suite also runs under a deep TMPDIR.
    std::snprintf(address.sun_path, sizeof(address.sun_path), "%s", "sock");
    const fs::path here = fs::current_path();
    fs::current_path(dir_);
    const int bound = ::bind(fd, reinterpret_cast<sockaddr*>(&address), sizeof(address));
    fs::current_path(here);
    ASSERT_EQ(bound, 0);
    ::close(fd);
    if (::geteuid() == 0) fs::create_symlink("null", dir_ / "link");
  }
  std::vector<std::string> Nodes() const {
    return ::geteuid() == 0 ? std::vector<std::string>{"null", "fifo", "sock", "link"}
                            : std::vector<std::string>{"fifo", "sock"};
  }
  mode_t Type(const std::string& name) const {
    struct stat st {};
    ::lstat((dir_ / name).c_str(), &st);
    return st.st_mode & S_IFMT;
  }
  // The table's checkpoint after an interruption by the fault hook (test build).
  std::string InterruptedCheckpoint(int stop_after) {
    EXPECT_EQ(HookedTool(std::string(kSmallTable) + " --out t.csv",
                         "TANDEMTUNE_FAULT_STOP_AFTER=" + std::to_string(stop_after))
                  .code,
              130);
    return Slurp(dir_ / "t.csv.checkpoint");
  }
};

// 1. Outputs are regular files or nothing.
TEST_F(Safety, NoCommandReplacesADeviceAFifoASocketOrASymlinkToOne) {
  MakeNodes();
  ASSERT_EQ(Tool("fit --table '" + kArticleTable + "' --rules 3 --out m.json").code, 0);
  fs::create_directories(dir_ / "run" / "figures");
  for (const std::string& node : Nodes()) {
    const mode_t type = Type(node);
    const std::vector<std::string> calls = {"simulate --out " + node,
                                            "scenario --out " + node,
                                            "sweep --masses 5 --pz 100 --out " + node,
                                            "table --masses 3:1:5 --pz 100:10:150 --out " + node,
                                            "fit --table '" + kArticleTable + "' --out " + node,
                                            "export --model m.json --header " + node,
                                            "export --model m.json --fis " + node,
                                            "export --model m.json --fll " + node,
                                            "validate --model m.json --masses 1,2 --out " + node,
                                            "bench --repeats 1 --masses 5 --pz 100 --json " + node};
    for (const std::string& call : calls) {
      const Result r = Tool(call);
      EXPECT_EQ(r.code, 2) << call << ": " << r.err;
      EXPECT_NE(r.err.find("not a regular file; outputs are written only to regular files"),
                std::string::npos)
          << call << ": " << r.err;
      EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
      EXPECT_EQ(Type(node), type) << call << " replaced " << node;
    }
  }
  // Derived outputs: the summary and the checkpoint beside --out, a file of a run folder, a figure.
  fs::remove(dir_ / "s.csv.summary.json");
  ASSERT_EQ(::mkfifo((dir_ / "s.csv.summary.json").c_str(), 0644), 0);
  Result r = Tool("sweep --masses 5 --pz 100 --out s.csv");
  EXPECT_EQ(r.code, 2);
  EXPECT_EQ(r.err,
            "tandemtune: error: --out: s.csv.summary.json (the timing summary of --out) is a FIFO, "
            "not a regular file; outputs are written only to regular files\n");
  EXPECT_FALSE(fs::exists(dir_ / "s.csv"));
  ASSERT_EQ(::mkfifo((dir_ / "run" / "report.md").c_str(), 0644), 0);
  r = Tool("run --masses 0:1:5 --pz 60:20:200 --validate-masses 1:1:5 --rules 3 --out run");
  EXPECT_EQ(r.code, 2);
  EXPECT_EQ(r.err,
            "tandemtune: error: --out: run/report.md is a FIFO, not a regular file; outputs are "
            "written only to regular files\n");
  EXPECT_EQ(Type("run/report.md"), S_IFIFO);
  EXPECT_FALSE(fs::exists(dir_ / "run" / "table.csv"));  // refused before any work
}

// 2. Temporary files cannot be planted: a symlink at the name the tool used to write through
// (`<out>.tmp.<pid>`, the pid known since `exec` keeps it) is never followed.
TEST_F(Safety, APlantedSymlinkAtATemporaryNameIsNeverFollowed) {
  Spit(dir_ / "victim", "precious\n");
  const std::string cmd =
      "cd '" + dir_.string() +
      "' && sh -c 'ln -s victim s.csv.tmp.$$ && ln -s victim .s.csv.tandemtune-$$-"
      "AAAAAA && exec \"$0\" simulate --out s.csv' '" TANDEMTUNE_CLI "' > /dev/null 2>&1";
  ASSERT_EQ(std::system(cmd.c_str()), 0);
  EXPECT_EQ(Slurp(dir_ / "victim"), "precious\n");
  EXPECT_NE(Slurp(dir_ / "s.csv").find("t_s,"), std::string::npos);
  EXPECT_TRUE(fs::is_regular_file(fs::symlink_status(dir_ / "s.csv")));
}

TEST_F(Safety, AStaleTemporaryOfAKilledRunIsRemovedWhenTheSameOutputIsWrittenAgain) {
  // A run killed while it wrote s.csv: its temporary is left, named after its (now gone) process.
  const std::string cmd =
      "cd '" + dir_.string() +
      "' && sh -c 'exec \"$0\" simulate --set simulation.horizon=3000 --out s.csv' '" +
      std::string(TANDEMTUNE_CLI) +
      "' > /dev/null 2>&1 & pid=$!; sleep 0.5; kill -9 $pid; wait $pid";
  std::system(cmd.c_str());
  std::size_t stale = 0;
  for (const auto& e : fs::directory_iterator(dir_)) {
    stale += e.path().filename().string().starts_with(".s.csv.tandemtune-") ? 1 : 0;
  }
  ASSERT_EQ(stale, 1u) << "the killed run left no temporary to clean";
  ASSERT_EQ(Tool("simulate --out s.csv").code, 0);
  EXPECT_EQ(Files(), std::vector<std::string>{"s.csv"});
}

// 3. Every path written is compared with every path read, as files.
TEST_F(Safety, AnOutputIsNeverAnInputWhateverTheSpelling) {
  ASSERT_EQ(Tool("scenario --out s.yaml").code, 0);
  fs::create_hard_link(dir_ / "s.yaml", dir_ / "hard.csv");
  fs::create_symlink("s.yaml", dir_ / "soft.csv");
  for (const std::string out : {"hard.csv", "soft.csv", "./s.yaml"}) {
    const Result r = Tool("simulate --scenario s.yaml --out " + out);
    EXPECT_EQ(r.code, 2);
    EXPECT_EQ(r.err, "tandemtune: error: --out: " + out +
                         " is also the input --scenario; choose another output\n");
  }
  // The scenario is the derived checkpoint or summary path of --out.
  fs::copy_file(dir_ / "s.yaml", dir_ / "t.csv.checkpoint");
  Result r = Tool("table --scenario t.csv.checkpoint --out t.csv");
  EXPECT_EQ(r.code, 2);
  EXPECT_EQ(
      r.err,
      "tandemtune: error: --out: t.csv.checkpoint (the checkpoint of --out) is also the input "
      "--scenario; choose another output\n");
  // The run folder holds the scenario it would overwrite.
  fs::create_directories(dir_ / "run");
  fs::copy_file(dir_ / "s.yaml", dir_ / "run" / "scenario.yaml");
  r = Tool("run --scenario run/scenario.yaml --out run");
  EXPECT_EQ(r.code, 2);
  EXPECT_EQ(r.err,
            "tandemtune: error: --out: run/scenario.yaml is also the input --scenario; choose "
            "another output\n");
  // Two exports onto one file.
  ASSERT_EQ(Tool("fit --table '" + kArticleTable + "' --rules 3 --out m.json").code, 0);
  r = Tool("export --model m.json --header x.hpp --fll ./x.hpp");
  EXPECT_EQ(r.code, 2);
  EXPECT_EQ(r.err, "tandemtune: error: --fll: ./x.hpp is also the output --header\n");
}

TEST_F(Safety, FreshDeletesOnlyACheckpointOfThisTool) {
  Spit(dir_ / "t.csv.checkpoint", "my notes, not a checkpoint\n");
  for (const char* fresh : {"", " --fresh"}) {
    const Result r = Tool(std::string(kSmallTable) + " --out t.csv" + fresh);
    EXPECT_EQ(r.code, 2);
    EXPECT_EQ(r.err,
              "tandemtune: error: t.csv.checkpoint: exists and is not a tandemtune checkpoint; "
              "move it away or choose another output\n");
    EXPECT_EQ(Slurp(dir_ / "t.csv.checkpoint"), "my notes, not a checkpoint\n");
  }
}

// 4. A checkpoint is evidence, not truth.
TEST_F(Safety, EditedCheckpointRecordsAreRedoneAndTheResultIsAnUninterruptedRunsBytes) {
  ASSERT_EQ(Tool(std::string(kSmallTable) + " --out ref.csv").code, 0);
  const std::string original = InterruptedCheckpoint(12);
  std::mt19937 random(20261214);
  for (int trial = 0; trial < 16; ++trial) {
    std::string edited = original;
    const std::size_t body = edited.find('\n') + 1;  // the records, not the header
    if (trial < 8) {
      // A plausible edit: one digit of a record's peak changed, the record still well formed.
      std::size_t line = body;
      for (int skip = 0; skip < trial; ++skip) line = edited.find('\n', line) + 1;
      const std::size_t peak =
          edited.find(' ', edited.find(' ', edited.find(' ', line) + 1) + 1) + 4;
      edited[peak] = edited[peak] == '9' ? '1' : static_cast<char>(edited[peak] + 1);
    } else {
      for (int flips = 0; flips < 1 + trial % 3; ++flips) {
        const std::size_t at = body + random() % (edited.size() - body);
        edited[at] = static_cast<char>(edited[at] ^ (1 + random() % 127));
      }
    }
    Spit(dir_ / "t.csv.checkpoint", edited);
    fs::remove(dir_ / "t.csv");
    const Result r = Tool(std::string(kSmallTable) + " --out t.csv");
    ASSERT_EQ(r.code, 0) << r.err;
    EXPECT_EQ(Slurp(dir_ / "t.csv"), Slurp(dir_ / "ref.csv")) << "trial " << trial;
  }
}

TEST_F(Safety, ForgedRecordsOfImpossibleRunsAreDroppedWithAWarning) {
  ASSERT_EQ(Tool(std::string(kSmallTable) + " --out ref.csv").code, 0);
  // A complete checkpoint (interrupted after every point and row), then each record forged in turn
  // with a valid checksum: the tool cannot tell by the checksum, only by what no run produces.
  // 18 grid points and 2 of the 3 rows: each forgery goes before the genuine record it imitates.
  const std::string original = InterruptedCheckpoint(20);
  const std::string header = original.substr(0, original.find('\n'));
  const std::string key = header.substr(header.find("key=") + 4);
  const double nan = std::nan("");
  tandemtune::PointResult ok;
  ok.status = tandemtune::RunStatus::kOk;
  ok.metrics = {0.01, 0.01, -0.005, 0.004, 0.03, 0.001};
  tandemtune::PointResult diverged = ok;
  diverged.status = tandemtune::RunStatus::kDiverged;
  tandemtune::PointResult without = ok;
  without.metrics.peak_abs = nan;
  tandemtune::PointResult negative = ok;
  negative.metrics = {-0.01, 0.01, -0.005, 0.004, 0.03, 0.001};
  tandemtune::TableRow row;
  row.status = tandemtune::RowStatus::kOk;
  row.gain_grid = 130;
  row.err_grid = 0.5;
  row.gain_opt = 1000;
  row.err_opt = 0.1;
  row.evals = 3;
  row.nlopt_code = 4;  // XTOL_REACHED
  struct Forgery {
    std::string record, why;
  };
  const std::vector<Forgery> forgeries = {
      {tandemtune::EncodePoint('P', 2, without), "ok without metrics"},
      {tandemtune::EncodePoint('P', 2, negative), "peak is not max(|max|, |min|)"},
      {tandemtune::EncodePoint('P', 2, diverged), "diverged with metrics"},
      {tandemtune::EncodeRow(1, row), "a grid optimum that is not the grid's"}};
  for (const Forgery& f : forgeries) {
    std::string forged =
        header + "\n" + f.record + " #" + tandemtune::RecordChecksum(key, f.record) + "\n";
    for (std::size_t start = original.find('\n') + 1, end;
         (end = original.find('\n', start)) != std::string::npos; start = end + 1) {
      forged += original.substr(start, end - start + 1);
    }
    Spit(dir_ / "t.csv.checkpoint", forged);
    const Result r = Tool(std::string(kSmallTable) + " --out t.csv");
    ASSERT_EQ(r.code, 0) << r.err;
    EXPECT_EQ(r.err,
              "tandemtune: warning: t.csv.checkpoint: 1 records describe no possible run "
              "(the first: " +
                  f.why + "); their work is done again\n");
    EXPECT_EQ(Slurp(dir_ / "t.csv"), Slurp(dir_ / "ref.csv")) << f.record;
  }
}

// 5. Readers are bounded before they read.
TEST_F(Safety, AnEndlessOrHugeInputIsRefusedAtOnceUsingLittleMemory) {
  const auto start = std::chrono::steady_clock::now();
  const Result r = Tool("simulate --scenario /dev/zero", "timeout 20");
  EXPECT_EQ(r.code, 2);
  EXPECT_EQ(r.err,
            "tandemtune: error: /dev/zero: is larger than 1 MiB, the limit for a scenario\n");
  EXPECT_LT(std::chrono::steady_clock::now() - start, std::chrono::seconds(10));
  rusage usage{};
  ::getrusage(RUSAGE_CHILDREN, &usage);
  // Sparse files: refused from their size without a byte read.
  for (const auto& [name, args, limit] :
       {std::tuple{"s.yaml", "simulate --scenario s.yaml", "1 MiB, the limit for a scenario"},
        std::tuple{"m.json", "export --model m.json --header x.hpp",
                   "1 MiB, the limit for a model file"},
        std::tuple{"t.csv", "fit --table t.csv", "64 MiB, the limit for an adaptation table"}}) {
    std::ofstream(dir_ / name).close();
    fs::resize_file(dir_ / name, std::uintmax_t{1} << 32);
    const Result big = Tool(args);
    EXPECT_EQ(big.code, 2);
    EXPECT_EQ(big.err,
              std::string("tandemtune: error: ") + name + ": is larger than " + limit + "\n");
    fs::remove(dir_ / name);
  }
}

// 6. Runs are bounded and responsive.
TEST_F(Safety, SimulateStreamsItsTimeSeriesInsteadOfHoldingIt) {
  // The peak memory of a 600 s run (150,001 samples of 31 numbers: ~96 MB of CSV, which the tool
  // used to hold) against a 15 s run: streamed, the two differ by far less than the series.
  const auto peak_kib = [&](const std::string& horizon, const std::string& out) {
    const std::string cmd = "cd '" + dir_.string() +
                            "' && /usr/bin/time -f %M '" TANDEMTUNE_CLI
                            "' simulate --set simulation.horizon=" +
                            horizon + " --out " + out + " > /dev/null 2> rss.txt";
    EXPECT_EQ(std::system(cmd.c_str()), 0);
    return std::stol(Slurp(dir_ / "rss.txt"));
  };
  const long short_run = peak_kib("15", "short.csv");
  const long long_run = peak_kib("600", "long.csv");
  EXPECT_GT(fs::file_size(dir_ / "long.csv"), 90'000'000u);
  EXPECT_LT(long_run, short_run + 16 * 1024)
      << "peak RSS " << long_run << " KiB against " << short_run << " KiB";
}

TEST_F(Safety, ACommandWhoseMemoryWouldExceedTheLimitIsRefusedUpFront) {
  const Result r = Tool("sweep --masses 0:0.001:5 --pz 40:0.01:210 --out s.csv", "timeout 60");
  EXPECT_EQ(r.code, 2);
  EXPECT_EQ(
      r.err,
      "tandemtune: error: grid: needs an estimated 50.7 GiB of memory, more than the limit of 2 "
      "GiB (docs/reliability.md); split it into smaller runs\n");
  EXPECT_EQ(Files(), std::vector<std::string>{});
}

TEST_F(Safety, ASignalStopsOneLongRunWithinASecond) {
  // CVODE at a tight tolerance over a day of flight: hours of work, stopped between two samples.
  const std::string cmd = "cd '" + dir_.string() +
                          "' && exec '" TANDEMTUNE_CLI
                          "' simulate --integrator cvode --set simulation.cvode_rtol=1e-12 "
                          "--set simulation.horizon=86400 --out day.csv > out.txt 2> err.txt";
  pid_t pid = 0;
  const char* argv[] = {"/bin/sh", "-c", cmd.c_str(), nullptr};
  ASSERT_EQ(posix_spawn(&pid, "/bin/sh", nullptr, nullptr, const_cast<char**>(argv), environ), 0);
  std::this_thread::sleep_for(std::chrono::milliseconds(700));
  ::kill(pid, SIGINT);
  const auto signalled = std::chrono::steady_clock::now();
  int status = 0;
  while (::waitpid(pid, &status, WNOHANG) == 0) {
    if (std::chrono::steady_clock::now() - signalled > std::chrono::seconds(10)) {
      ::kill(pid, SIGKILL);
      ::waitpid(pid, &status, 0);
      FAIL() << "still running 10 s after SIGINT";
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  EXPECT_LT(std::chrono::steady_clock::now() - signalled, std::chrono::seconds(1));
  ASSERT_TRUE(WIFEXITED(status));
  EXPECT_EQ(WEXITSTATUS(status), 130);
  EXPECT_NE(Slurp(dir_ / "err.txt").find("tandemtune: interrupted at t = "), std::string::npos);
  for (const auto& e : fs::directory_iterator(dir_)) {
    EXPECT_FALSE(e.path().filename().string().starts_with(".day.csv")) << "temporary left";
  }
  EXPECT_FALSE(fs::exists(dir_ / "day.csv"));
}

// 8. Counts are true.
TEST_F(Safety, TheSummaryCountsWhatWasComputed) {
  ASSERT_EQ(Tool("sweep --masses 4,5 --pz 100:20:160 --threads 2 --out s.csv").code, 0);
  EXPECT_NE(Slurp(dir_ / "s.csv.summary.json").find("\"computed_points\": 8,"), std::string::npos)
      << Slurp(dir_ / "s.csv.summary.json");
  const Result cut = HookedTool("sweep --masses 4,5 --pz 100:20:160 --threads 1 --out r.csv",
                                "TANDEMTUNE_FAULT_STOP_AFTER=3");
  EXPECT_EQ(cut.code, 130);
  EXPECT_NE(cut.err.find("interrupted with 3 of 8 points done"), std::string::npos) << cut.err;
  ASSERT_EQ(Tool("sweep --masses 4,5 --pz 100:20:160 --threads 2 --out r.csv").code, 0);
  const std::string summary = Slurp(dir_ / "r.csv.summary.json");
  EXPECT_NE(summary.find("\"computed_points\": 5,"), std::string::npos) << summary;
  EXPECT_NE(summary.find("\"resumed_points\": 3,"), std::string::npos) << summary;
}

// 9. Messages are one line and safe to print.
TEST_F(Safety, EchoedInputIsEscapedAndCut) {
  Result r = Tool("simulate --set \"$(printf 'follower.p\\033[31mz\\nfake: line=1')\"");
  EXPECT_EQ(r.code, 2);
  EXPECT_EQ(r.err,
            "tandemtune: error: --set follower.p\\x1b[31mz\\nfake: line: unknown parameter\n");
  Spit(dir_ / "bad.yaml", std::string("payload:\n  mass: \"\x1b]0;owned\x07\"\n"));
  r = Tool("simulate --scenario bad.yaml");
  EXPECT_EQ(r.err,
            "tandemtune: error: bad.yaml: line 2: payload.mass: expected a number, got "
            "'\\x1b]0;owned\\x07'\n");
  Spit(dir_ / "t.csv", "mass_kg,pz_opt_rpm_per_N\n0," + std::string(5000, '9') + "x\n");
  r = Tool("fit --table t.csv");
  EXPECT_EQ(r.code, 2);
  EXPECT_LT(r.err.size(), 300u) << r.err;
  EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1);
  EXPECT_TRUE(r.err.ends_with("...'\n")) << r.err;
  r = Tool("simulate --scenario ''");
  EXPECT_EQ(r.err, "tandemtune: error: --scenario: empty path\n");
  r = Tool("fit --table \"$(printf 'a\\nb.csv')\"");
  EXPECT_EQ(r.err, "tandemtune: error: a\\nb.csv: cannot read: No such file or directory\n");
}

// 10. Fault-injection hooks are not live in the released binary.
TEST_F(Safety, TheReleasedToolIgnoresTheFaultHooks) {
  const Result r = Tool(std::string(kSmallTable) + " --out t.csv",
                        "TANDEMTUNE_FAULT_STOP_AFTER=1 TANDEMTUNE_FAULT_KILL_RANK=0:1");
  EXPECT_EQ(r.code, 0) << r.err;
  EXPECT_TRUE(fs::exists(dir_ / "t.csv"));
}

// 11. Export refuses models it cannot write faithfully; generated files carry no non-number.
TEST_F(Safety, AModelThatOverflowsIsRefusedByEveryReaderAndNothingIsWritten) {
  ASSERT_EQ(Tool("fit --table '" + kArticleTable + "' --rules 3 --out m.json").code, 0);
  std::string model = Slurp(dir_ / "m.json");
  const std::size_t at = model.find("\"slope\": ");
  model.replace(at, model.find('\n', at) - at, "\"slope\": 1e308");
  Spit(dir_ / "big.json", model);
  for (const std::string& call :
       {std::string("export --model big.json --header h.hpp --fll h.fll"),
        std::string("validate --model big.json --masses 1 --out v.csv")}) {
    const Result r = Tool(call);
    EXPECT_EQ(r.code, 2) << call;
    EXPECT_EQ(r.err,
              "tandemtune: error: big.json: rule 1 (R1): slope * mP + intercept overflows at mP = "
              "5 kg; the schedule cannot be evaluated or exported faithfully\n");
  }
  ASSERT_EQ(Tool("export --model m.json --header h.hpp --fis h.fis --fll h.fll").code, 0);
  for (const char* file : {"h.hpp", "h.fis", "h.fll"}) {
    const std::string text = Slurp(dir_ / file);
    for (const char* bad : {" nan", " inf", "=nan", "=inf", "[nan", "[inf"}) {
      EXPECT_EQ(text.find(bad), std::string::npos) << file << " holds '" << bad << "'";
    }
  }
}

// 12. The smaller ones.
TEST_F(Safety, TheSmallerDefectsAreMended) {
  // A path that is not UTF-8 in the model's provenance.
  fs::copy_file(kArticleTable, dir_ / "\xff.csv");
  Result r = Tool("fit --table \"$(printf '\\377.csv')\" --rules 3 --out m.json");
  EXPECT_EQ(r.code, 0) << r.err;
  EXPECT_NE(Slurp(dir_ / "m.json").find("\"file\": \"\xEF\xBF\xBD.csv\""), std::string::npos);
  // fit refuses P_Z <= 0 and negative masses.
  Spit(dir_ / "neg.csv", "mass_kg,pz_opt_rpm_per_N\n-1,200\n0,190\n1,180\n2,170\n");
  EXPECT_EQ(Tool("fit --table neg.csv").err,
            "tandemtune: error: neg.csv: line 2: mass_kg: must be in [0, 200] (got -1)\n");
  Spit(dir_ / "zero.csv", "mass_kg,pz_opt_rpm_per_N\n0,200\n1,0\n2,170\n3,160\n");
  EXPECT_EQ(Tool("fit --table zero.csv").err,
            "tandemtune: error: zero.csv: line 3: pz_opt_rpm_per_N: must be in (0, 1e9] (got 0)\n");
  // A multi-document YAML is refused.
  Spit(dir_ / "two.yaml", "payload:\n  mass: 1\n---\npayload:\n  mass: 2\n");
  EXPECT_EQ(Tool("simulate --scenario two.yaml").err,
            "tandemtune: error: two.yaml: line 3: a scenario is one YAML document, this file has "
            "more (---)\n");
  // Masses outside the model's domain are warned about once.
  r = Tool("validate --model m.json --masses 4:0.5:7 --pz 60:20:200 --out v.csv");
  EXPECT_EQ(r.code, 0) << r.err;
  EXPECT_EQ(r.err,
            "tandemtune: warning: --masses: 4 of the 7 masses (5.5 to 7 kg) lie outside the "
            "model's domain [0, 5] kg; the schedule holds its value at the nearer end there\n");
  // plot refuses a malformed sweep.csv instead of drawing blank figures.
  ASSERT_EQ(
      Tool("run --masses 0:1:5 --pz 60:20:200 --validate-masses 1:1:5 --rules 2 --out r").code, 0);
  std::string sweep = Slurp(dir_ / "r" / "sweep.csv");
  sweep.replace(sweep.find('\n') + 1, 1, "x");
  Spit(dir_ / "r" / "sweep.csv", sweep);
  r = Tool("plot --dir r");
  EXPECT_EQ(r.code, 2);
  EXPECT_EQ(r.err.substr(0, 38), "tandemtune: error: r/sweep.csv: line 2");
  // Ceres' glog never reaches the terminal raw.
  Spit(dir_ / "wild.csv",
       "mass_kg,pz_opt_rpm_per_N\n0,1\n1,1e300\n2,1\n3,1e300\n4,1\n5,1\n6,1e308\n7,1\n8,1\n9,1\n"
       "10,1\n11,1\n");
  r = Tool("fit --table wild.csv");
  EXPECT_EQ(r.code, 2);
  EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
  EXPECT_EQ(r.err.find("trust_region"), std::string::npos) << r.err;
}

}  // namespace

namespace tandemtune::testing_cli {
namespace {
// The docs speak of the project itself: what a thing is, never which tracker entry asked for it.
TEST(Docs, NameNoIssueNumbers) {
  const std::regex cited(R"(\bissues? ?#?[0-9]+)", std::regex::icase);
  const fs::path root = TANDEMTUNE_SOURCE_DIR;
  std::vector<fs::path> files = {root / "README.md"};
  for (const char* folder : {"docs", "tests", "apps", "lib", "optimize", "fit", "engine", "studies",
                             "mpi", "python", "scripts"}) {
    for (const auto& e : fs::recursive_directory_iterator(root / folder)) {
      const std::string ext = e.path().extension().string();
      if (e.is_regular_file() && (ext == ".md" || ext == ".cpp" || ext == ".hpp" || ext == ".py"))
        files.push_back(e.path());
    }
  }
  for (const fs::path& f : files) {
    const std::string text = Slurp(f);
    std::smatch m;
    EXPECT_FALSE(std::regex_search(text, m, cited)) << f << ": " << m.str();
  }
}
}  // namespace
}  // namespace tandemtune::testing_cli
