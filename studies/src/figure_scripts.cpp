// The plotting scripts (scripts/*.py), run on a folder the pipeline wrote: found, started without a
// shell, and their output read back (figures.hpp).
#include <fmt/format.h>
#include <sys/wait.h>
#include <unistd.h>

#include <array>
#include <cerrno>
#include <cstdlib>
#include <filesystem>

#include "tandemtune/core/text.hpp"
#include "tandemtune/studies/figures.hpp"

namespace tandemtune {
namespace fs = std::filesystem;
namespace {

// $TANDEMTUNE_PLOT_SCRIPT (plot.py only), else beside the installed executable, else the source
// tree's scripts/.
std::string FindScript(std::string_view name) {
  if (const char* env = std::getenv("TANDEMTUNE_PLOT_SCRIPT");
      env != nullptr && name == "plot.py") {
    return env;
  }
  std::error_code ec;
  const fs::path exe = fs::read_symlink("/proc/self/exe", ec);
  if (!ec) {
    const fs::path installed = exe.parent_path().parent_path() / "share" / "tandemtune" / name;
    if (fs::exists(installed, ec)) return installed.string();
  }
  return std::string(TANDEMTUNE_SOURCE_DIR) + "/scripts/" + std::string(name);
}

// Runs `python script args...` with an argument vector, never a shell (a folder name is only ever
// a name); its exit status, and what it printed on stdout and stderr in *output.
Status RunScript(const std::string& python, const std::string& script,
                 const std::vector<std::string>& args, std::string* output, int* status) {
  int fds[2];
  if (::pipe(fds) != 0) return Status::Failed("cannot start the plot script: no pipe");
  const pid_t pid = ::fork();
  if (pid < 0) return Status::Failed("cannot start the plot script: fork failed");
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
    output->append(buffer.data(), static_cast<std::size_t>(n));
  }
  ::close(fds[0]);
  while (::waitpid(pid, status, 0) < 0 && errno == EINTR) {
  }
  return {};
}

}  // namespace

FigureScriptResult RunFigureScript(std::string_view name, const std::vector<std::string>& args) {
  FigureScriptResult r;
  const std::string script = FindScript(name);
  if (!fs::exists(script)) {
    r.status = Status::Failed(fmt::format("plot script {} not found", script));
    return r;
  }
  const std::string python = fs::exists("/usr/bin/python3") ? "/usr/bin/python3" : "python3";
  std::string output;
  int status = 0;
  if (r.status = RunScript(python, script, args, &output, &status); !r.status.ok()) return r;
  if (WIFEXITED(status) && WEXITSTATUS(status) == 2) {  // the script refused an input
    const std::size_t at = output.find("error: ");
    const std::string line = at == std::string::npos ? output : output.substr(at + 7);
    r.status = Status::Invalid(line.substr(0, line.find('\n')));
    return r;
  }
  if (status != 0) {  // its last line says why (a Python exception's is its type and message)
    std::string last = output;
    while (!last.empty() && (last.back() == '\n' || last.back() == ' ')) last.pop_back();
    last = last.substr(last.rfind('\n') == std::string::npos ? 0 : last.rfind('\n') + 1);
    r.status = Status::Failed(fmt::format("the plot script failed ({}, {}): {}", name,
                                          WIFEXITED(status)
                                              ? fmt::format("exit code {}", WEXITSTATUS(status))
                                              : std::string("killed by a signal"),
                                          OneLine(last, 300)));
    return r;
  }
  std::size_t start = 0;
  for (std::size_t end; (end = output.find('\n', start)) != std::string::npos; start = end + 1) {
    const std::string line = output.substr(start, end - start);
    if (line.starts_with("figures/")) r.figures.figures.push_back(line);
    if (line.starts_with("matplotlib ")) r.figures.matplotlib = line.substr(11);
  }
  return r;
}

Status PlanFigure(const std::string& png, std::string_view field, IoPlan* plan) {
  if (!png.ends_with(".png")) {
    return Status::InvalidField(field, fmt::format("must end in .png (got '{}')", EchoPath(png)));
  }
  plan->AddOutput(Field(field), png);
  plan->AddOutput(Field(field), png.substr(0, png.size() - 4) + ".svg", "its .svg");
  return {};
}

}  // namespace tandemtune
