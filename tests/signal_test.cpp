// SIGINT and SIGTERM sent to a real `tandemtune` process: the checkpoint keeps every
// finished point, no result file is written or clobbered, the exit code says which signal, and the
// rerun resumes to the same bytes as an uninterrupted run. The hook TANDEMTUNE_FAULT_PAUSE_AFTER=N
// holds the process after N points, so the signal always lands at the same place.
#include <signal.h>
#include <spawn.h>

#include <chrono>
#include <thread>

#include "cli_fixture.hpp"

extern char** environ;

namespace {

using namespace tandemtune::testing_cli;
namespace fs = std::filesystem;

struct SignalCase {
  const char* args;  // without --out
  const char* out;   // the result file whose bytes are compared
  int pause_after;   // points before the pause
  int signal;
  int exit_code;
};
void PrintTo(const SignalCase& c, std::ostream* os) {
  *os << "'" << c.args << "' signal " << c.signal;
}

class Signals : public Cli, public ::testing::WithParamInterface<SignalCase> {
 protected:
  // Starts tandemtune in the folder with the pause hook, waits until it pauses, sends the signal
  // and returns the exit code.
  int InterruptedRun(const std::string& args, int pause_after, int sig) {
    const std::string cmd = "cd '" + dir_.string() + "' && exec env TANDEMTUNE_FAULT_PAUSE_AFTER=" +
                            std::to_string(pause_after) + " '" TANDEMTUNE_CLI_HOOKS "' " + args +
                            " > run.out 2> run.err";
    pid_t pid = 0;
    const char* argv[] = {"/bin/sh", "-c", cmd.c_str(), nullptr};
    if (posix_spawn(&pid, "/bin/sh", nullptr, nullptr, const_cast<char**>(argv), environ) != 0)
      return -1;
    const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(120);
    while (Slurp(dir_ / "run.err").find("paused after") == std::string::npos) {
      if (std::chrono::steady_clock::now() > deadline) {
        kill(pid, SIGKILL);
        break;
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(5));
    }
    kill(pid, sig);
    int status = 0;
    waitpid(pid, &status, 0);
    return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  }
};

TEST_P(Signals, KeepTheCheckpointAndTheRerunResumesToTheSameBytes) {
  const SignalCase& c = GetParam();
  // `run` writes into a folder, the others into a file.
  const bool is_run = std::string(c.args).starts_with("run");
  auto out = [&](const std::string& folder) {
    return is_run ? " --out " + folder : " --out " + folder + "/" + c.out;
  };
  fs::create_directories(dir_ / "ref");
  fs::create_directories(dir_ / "cut");
  const Result reference = Tool(std::string(c.args) + out("ref"));
  ASSERT_EQ(reference.code, 0) << reference.err;
  const fs::path result = dir_ / "cut" / c.out;
  if (!is_run) Spit(result, "previous result\n");
  EXPECT_EQ(InterruptedRun(std::string(c.args) + out("cut"), c.pause_after, c.signal), c.exit_code)
      << Slurp(dir_ / "run.err");
  EXPECT_NE(Slurp(dir_ / "run.err").find("run the same command again to resume"), std::string::npos)
      << Slurp(dir_ / "run.err");
  if (is_run) {
    EXPECT_FALSE(fs::exists(result)) << "the interrupted stage's result was written";
  } else {
    EXPECT_EQ(Slurp(result), "previous result\n");
  }
  bool has_checkpoint = false;
  for (const auto& e : fs::directory_iterator(dir_ / "cut")) {
    has_checkpoint = has_checkpoint || e.path().extension() == ".checkpoint";
  }
  EXPECT_TRUE(has_checkpoint);
  const Result rerun = Tool(std::string(c.args) + out("cut"));
  ASSERT_EQ(rerun.code, 0) << rerun.err;
  EXPECT_EQ(Slurp(result), Slurp(dir_ / "ref" / c.out));
}

INSTANTIATE_TEST_SUITE_P(
    RealProcesses, Signals,
    ::testing::Values(
        SignalCase{"sweep --masses 4,5 --pz 100:10:160 --threads 2", "s.csv", 5, SIGINT, 130},
        SignalCase{"table --masses 3:1:5 --pz 100:10:150 --threads 2", "t.csv", 9, SIGTERM, 143},
        SignalCase{"table --masses 3:1:5 --pz 100:10:150 --threads 1", "t.csv", 19, SIGINT, 130},
        // A weighted effort, and Monte Carlo points (docs/robust.md): they resume with them.
        SignalCase{"table --masses 3:1:5 --pz 100:10:150 --threads 2 --set "
                   "tuning.effort_weight=1e-4",
                   "t.csv", 9, SIGTERM, 143},
        SignalCase{"table --masses 3:1:5 --pz 100:10:150 --threads 2 --samples 4 --set "
                   "uncertainty.thrust_constant=0.05 --set tuning.objective=quantile",
                   "t.csv", 9, SIGTERM, 143},
        // A table of two gains (docs/optimize.md): its rows carry both gains through the store.
        SignalCase{"table --masses 3:1:5 --gain follower.p_z=100:10:150 --gain follower.d_z=0,1 "
                   "--threads 2",
                   "t.csv", 9, SIGTERM, 143},
        // Held noise and wind (docs/model.md §11): a resumed point draws the same realisation.
        SignalCase{"table --masses 3:1:5 --pz 100:10:150 --threads 2 --samples 3 --set "
                   "disturbance.force_sensor.noise=0.2 --set disturbance.wind.turbulence=0.5 "
                   "--set disturbance.wind.drag=0.2 --set tuning.objective=mean",
                   "t.csv", 9, SIGINT, 130},
        // 6 x 8 table points + 6 rows, then the validation's own points: the signal lands there.
        SignalCase{
            "run --masses 0:1:5 --pz 60:20:200 --validate-masses 1:1:5 --rules 2 --threads 2",
            "validate.csv", 60, SIGTERM, 143}));

}  // namespace
