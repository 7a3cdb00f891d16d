// A temporary folder and a way to run the real `tandemtune` binary in it, for end-to-end tests.
#pragma once

#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <set>
#include <span>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

#include "file_text.hpp"

namespace tandemtune::testing_cli {

namespace fs = std::filesystem;

struct Result {
  int code;
  std::string out;
  std::string err;
};

class Cli : public ::testing::Test {
 protected:
  void SetUp() override {
    // A parameterised test's name is "Name/3": one folder per test, not a folder per suite name
    // with the instance inside it, so TearDown removes all of it.
    std::string name = ::testing::UnitTest::GetInstance()->current_test_info()->name();
    std::replace(name.begin(), name.end(), '/', '_');
    dir_ =
        fs::temp_directory_path() / ("tandemtune_cli_" + std::to_string(::getpid()) + "_" + name);
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }

  // Runs `tandemtune args` in the folder; `prefix` goes before the executable: environment
  // assignments ("VAR=1") and a launcher ("mpirun -np 2").
  Result Tool(const std::string& args, const std::string& prefix = "") {
    return Run(TANDEMTUNE_CLI, args, prefix);
  }
  // The same with the test build, whose fault hooks (TANDEMTUNE_FAULT_*) are live.
  Result HookedTool(const std::string& args, const std::string& prefix = "") {
    return Run(TANDEMTUNE_CLI_HOOKS, args, prefix);
  }
  Result Run(const std::string& binary, const std::string& args, const std::string& prefix) {
    const std::string cmd = "cd '" + dir_.string() + "' && " + prefix + " '" + binary + "' " +
                            args + " > stdout.txt 2> stderr.txt < /dev/null";
    const int status = std::system(cmd.c_str());
    Result r{WIFEXITED(status) ? WEXITSTATUS(status) : -1, Slurp(dir_ / "stdout.txt"),
             Slurp(dir_ / "stderr.txt")};
    fs::remove(dir_ / "stdout.txt");
    fs::remove(dir_ / "stderr.txt");
    return r;
  }

  // Each (args, message): `tandemtune args` exits 2 with exactly `message` on standard error.
  void ExpectRefused(std::span<const std::pair<const char*, const char*>> cases) {
    for (const auto& [args, message] : cases) {
      const Result r = Tool(args);
      EXPECT_EQ(r.code, 2) << args;
      EXPECT_EQ(r.err, message) << args;
    }
  }

  // Files in the folder, so a test can check that a failed command wrote none.
  std::vector<std::string> Files() { return Files(dir_); }
  static std::vector<std::string> Files(const fs::path& folder) {
    std::vector<std::string> names;
    for (const auto& e : fs::directory_iterator(folder))
      names.push_back(e.path().filename().string());
    std::sort(names.begin(), names.end());
    return names;
  }

  fs::path dir_;
};

}  // namespace tandemtune::testing_cli
