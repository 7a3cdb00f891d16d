#include "plot_script.hpp"

#include <fmt/format.h>
#include <sys/wait.h>
#include <unistd.h>

#include <array>
#include <cerrno>
#include <cstdlib>
#include <filesystem>
#include <stdexcept>

#include "cli_common.hpp"
#include "tandemtune/core/text.hpp"

namespace tandemtune::cli {
namespace fs = std::filesystem;
namespace {

// $TANDEMTUNE_PLOT_SCRIPT (plot.py only), else beside the installed executable, else the source
// tree's scripts/.
std::string FindScript(const char* name) {
  if (const char* env = std::getenv("TANDEMTUNE_PLOT_SCRIPT");
      env != nullptr && std::string_view(name) == "plot.py") {
    return env;
  }
  std::error_code ec;
  const fs::path exe = fs::read_symlink("/proc/self/exe", ec);
  if (!ec) {
    const fs::path installed = exe.parent_path().parent_path() / "share" / "tandemtune" / name;
    if (fs::exists(installed, ec)) return installed.string();
  }
  return std::string(TANDEMTUNE_SOURCE_DIR) + "/scripts/" + name;
}

// Runs `python script dir` with an argument vector, never a shell (a folder name is only ever a
// name); returns its exit status and what it printed on stdout and stderr.
int RunScript(const std::string& python, const std::string& script,
              const std::vector<std::string>& args, std::string& output) {
  int fds[2];
  if (::pipe(fds) != 0) throw std::runtime_error("cannot start the plot script: no pipe");
  const pid_t pid = ::fork();
  if (pid < 0) throw std::runtime_error("cannot start the plot script: fork failed");
  if (pid == 0) {
    ::dup2(fds[1], STDOUT_FILENO);
    ::dup2(fds[1], STDERR_FILENO);
    ::close(fds[0]);
    ::close(fds[1]);
    std::vector<const char*> argv = {python.c_str(), script.c_str()};
    for (const std::string& a : args) argv.push_back(a.c_str());
    argv.push_back(nullptr);
    ::execvp(argv[0], const_cast<char* const*>(argv.data()));
    ::_exit(127);
  }
  ::close(fds[1]);
  std::array<char, 512> buffer{};
  for (ssize_t n; (n = ::read(fds[0], buffer.data(), buffer.size())) != 0;) {
    if (n < 0) {
      if (errno == EINTR) continue;
      break;
    }
    output.append(buffer.data(), static_cast<std::size_t>(n));
  }
  ::close(fds[0]);
  int status = 0;
  while (::waitpid(pid, &status, 0) < 0 && errno == EINTR) {
  }
  return status;
}

// Runs scripts/<name> with `args`; its output. InputError when it refused an input (exit 2).
std::string RunPython(const char* name, const std::vector<std::string>& args) {
  const std::string script = FindScript(name);
  if (!fs::exists(script))
    throw std::runtime_error(fmt::format("plot script {} not found", script));
  const std::string python = fs::exists("/usr/bin/python3") ? "/usr/bin/python3" : "python3";
  std::string output;
  const int status = RunScript(python, script, args, output);
  if (WIFEXITED(status) && WEXITSTATUS(status) == 2) {  // the script refused an input
    const std::size_t at = output.find("error: ");
    const std::string line = at == std::string::npos ? output : output.substr(at + 7);
    throw InputError(line.substr(0, line.find('\n')));
  }
  if (status != 0) {  // its last line says why (a Python exception's is its type and message)
    std::string last = output;
    while (!last.empty() && (last.back() == '\n' || last.back() == ' ')) last.pop_back();
    last = last.substr(last.rfind('\n') == std::string::npos ? 0 : last.rfind('\n') + 1);
    throw std::runtime_error(fmt::format("the plot script failed ({}, {}): {}", name,
                                         WIFEXITED(status)
                                             ? fmt::format("exit code {}", WEXITSTATUS(status))
                                             : std::string("killed by a signal"),
                                         OneLine(last, 300)));
  }
  return output;
}

}  // namespace

DrawnFigures RunPlotScript(const std::string& dir) {
  DrawnFigures drawn;
  if (!World().root()) return drawn;  // under MPI, rank 0 draws
  const std::string output = RunPython("plot.py", {dir});
  std::size_t start = 0;
  for (std::size_t end; (end = output.find('\n', start)) != std::string::npos; start = end + 1) {
    const std::string line = output.substr(start, end - start);
    if (line.starts_with("figures/")) drawn.figures.push_back(line);
    if (line.starts_with("matplotlib ")) drawn.matplotlib = line.substr(11);
  }
  return drawn;
}

DrawnFigures RunStudyPlotScript(const std::string& dir) {
  return RunFolderScript("study_plot.py", dir);
}

DrawnFigures RunCalibrationPlotScript(const std::string& dir) {
  return RunFolderScript("calibration_plot.py", dir);
}

DrawnFigures RunFolderScript(const char* script, const std::string& dir) {
  DrawnFigures drawn;
  if (!World().root()) return drawn;
  const std::string output = RunPython(script, {dir});
  std::size_t start = 0;
  for (std::size_t end; (end = output.find('\n', start)) != std::string::npos; start = end + 1) {
    const std::string line = output.substr(start, end - start);
    if (line.starts_with("figures/")) drawn.figures.push_back(line);
  }
  return drawn;
}

DrawnFigures DrawOrSay(const std::function<DrawnFigures(const std::string&)>& draw,
                       const std::string& dir) {
  try {
    return draw(dir);
  } catch (const InputError&) {
    throw;
  } catch (const std::runtime_error& e) {
    DrawnFigures none;
    none.problem = OneLine(e.what(), 300);
    Warn("no figures drawn: " + none.problem);
    return none;
  }
}

void DrawStabilityMap(const std::vector<std::string>& csvs, const std::string& png) {
  if (!World().root()) return;
  std::vector<std::string> args = {png};
  args.insert(args.end(), csvs.begin(), csvs.end());
  RunPython("stability_map.py", args);
}

}  // namespace tandemtune::cli
