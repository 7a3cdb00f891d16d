#include "cli_common.hpp"

#include <fmt/format.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "distributed.hpp"
#include "tandemtune/scenario_yaml.hpp"

namespace tandemtune::cli {
namespace fs = std::filesystem;

std::string ReadTextFile(const std::string& path) {
  std::error_code ec;
  if (fs::is_directory(path, ec))
    throw InputError(fmt::format("{}: is a folder, not a file", path));
  std::ifstream in(path, std::ios::binary);
  if (!in) {
    throw InputError(fmt::format("{}: cannot read: {}", path, std::strerror(errno)));
  }
  std::ostringstream text;
  text << in.rdbuf();
  if (in.bad()) throw InputError(fmt::format("{}: cannot read: {}", path, std::strerror(errno)));
  return text.str();
}

void CheckOutputPath(const std::string& flag, const std::string& path,
                     const std::vector<std::string>& inputs) {
  if (path.empty()) throw InputError(fmt::format("{}: empty path", flag));
  std::error_code ec;
  const fs::path target(path);
  if (fs::is_directory(target, ec)) {
    throw InputError(fmt::format("{}: {} is a folder, not a file", flag, path));
  }
  for (const std::string& input : inputs) {
    if (fs::exists(input, ec) && fs::equivalent(input, target, ec)) {
      throw InputError(fmt::format("{}: {} is also an input; choose another output", flag, path));
    }
  }
  fs::path folder = target.parent_path();
  if (folder.empty()) folder = ".";
  if (!fs::is_directory(folder, ec)) {
    throw InputError(fmt::format("{}: folder {} does not exist", flag, folder.string()));
  }
  if (::access(folder.c_str(), W_OK) != 0) {
    throw InputError(fmt::format("{}: folder {} is not writable", flag, folder.string()));
  }
}

void WriteFileAtomic(const std::string& path, const std::string& content) {
  if (!GetWorld().root()) return;  // under MPI, rank 0 writes every file
  const std::string temporary = fmt::format("{}.tmp.{}", path, ::getpid());
  {
    std::FILE* file = std::fopen(temporary.c_str(), "wb");
    if (file == nullptr) {
      throw std::runtime_error(
          fmt::format("{}: cannot write: {}", temporary, std::strerror(errno)));
    }
    const bool written = std::fwrite(content.data(), 1, content.size(), file) == content.size();
    const bool flushed = std::fflush(file) == 0 && ::fsync(::fileno(file)) == 0;
    const bool closed = std::fclose(file) == 0;
    if (!written || !flushed || !closed) {
      std::remove(temporary.c_str());
      throw std::runtime_error(fmt::format("{}: write failed: {}", path, std::strerror(errno)));
    }
  }
  if (std::rename(temporary.c_str(), path.c_str()) != 0) {
    const int error = errno;
    std::remove(temporary.c_str());
    throw std::runtime_error(fmt::format("{}: cannot replace: {}", path, std::strerror(error)));
  }
}

Scenario LoadScenario(const std::optional<std::string>& scenario_path,
                      const std::vector<Override>& overrides) {
  Scenario scenario;
  if (scenario_path) {
    const std::string text = ReadTextFile(*scenario_path);
    const std::string problem = ApplyScenarioYaml(text, &scenario);
    if (!problem.empty()) throw InputError(fmt::format("{}: {}", *scenario_path, problem));
  }
  for (const Override& o : overrides) {
    const std::string problem = ApplyOverride(o.key, o.value, &scenario);
    if (!problem.empty()) {
      // "--mass: must be >= 0 (got -1)" for dedicated flags, "--set follower.p_z: ..." for --set.
      throw InputError(o.flag == "--set"
                           ? fmt::format("--set {}", problem)
                           : fmt::format("{}: {}", o.flag, problem.substr(o.key.size() + 2)));
    }
  }
  const std::string problem = Validate(scenario);
  if (!problem.empty()) {
    throw InputError(scenario_path && overrides.empty()
                         ? fmt::format("{}: {}", *scenario_path, problem)
                         : fmt::format("scenario: {}", problem));
  }
  return scenario;
}

Override ParseSetOption(const std::string& text) {
  const std::size_t eq = text.find('=');
  if (eq == std::string::npos || eq == 0) {
    throw InputError(fmt::format("--set: expected key=value, got '{}'", text));
  }
  return Override{"--set", text.substr(0, eq), text.substr(eq + 1)};
}

}  // namespace tandemtune::cli
