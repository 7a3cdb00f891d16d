#include "job_cli.hpp"

#include <fmt/format.h>

#include <filesystem>
#include <iostream>
#include <stdexcept>

#include "cli_common.hpp"
#include "long_run.hpp"
#include "plot_script.hpp"

namespace tandemtune::cli {

void ThrowIfFailed(const Status& status) {
  if (status.code() == Status::Code::kInvalid) throw InputError(status.message());
  if (status.code() == Status::Code::kFailed) throw std::runtime_error(status.message());
}

int StoppedExit(const Status& status, std::string_view command, const Interruption& interruption) {
  ThrowIfFailed(status);
  if (status.ok()) return -1;
  std::cerr << fmt::format("tandemtune: {} interrupted; nothing written\n", command);
  return interruption.exit_code();
}

void ThrowIfProblem(std::string_view prefix, const Status& problem) {
  if (!problem.ok()) throw InputError(std::string(prefix) + problem.message());
}

namespace {

IoPlan PlanOf(const FlagPaths& inputs, const FlagPaths& outputs) {
  IoPlan plan;
  for (const auto& [flag, path] : inputs) {
    if (path) plan.AddInput(flag, *path);
  }
  for (const auto& [flag, path] : outputs) {
    if (path) plan.AddOutput(flag, *path);
  }
  return plan;
}

}  // namespace

void CheckFilePlan(const FlagPaths& inputs, const FlagPaths& outputs) {
  CheckPlan(PlanOf(inputs, outputs));
}

std::string CheckFolderPlan(const FlagPaths& inputs, const std::string& out,
                            const std::vector<std::string>& files, bool no_figures,
                            std::span<const char* const> figures) {
  IoPlan plan = PlanOf(inputs, {});
  const std::string dir = CheckOutputFolder(out, files, plan);
  std::error_code ec;
  if (!no_figures && std::filesystem::is_directory(dir, ec)) {
    AddFigureOutputs(plan, "--out", dir, figures);
  }
  CheckPlan(plan);
  return dir;
}

void WriteFiles(const std::string& dir,
                const std::vector<std::pair<std::string, std::string>>& files) {
  for (const auto& [name, text] : files) {
    WriteOutput((std::filesystem::path(dir) / name).string(), text);
  }
}

DrawnFigures DrawFolderFigures(bool no_figures, const char* script, const std::string& dir) {
  if (no_figures) return {};
  return DrawOrSay([script](const std::string& d) { return RunFolderScript(script, d); }, dir);
}

}  // namespace tandemtune::cli
