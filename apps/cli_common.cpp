// What the subcommands share (cli_common.hpp).
#include "cli_common.hpp"

#include <fmt/format.h>
#include <omp.h>
#include <unistd.h>

#include <CLI/CLI.hpp>
#include <algorithm>
#include <charconv>
#include <filesystem>
#include <iostream>

#include "tandemtune/engine/jobs.hpp"

namespace tandemtune::cli {
namespace {
Distributor* g_world = nullptr;
}  // namespace

Distributor& World() {
  return g_world != nullptr ? *g_world : OneProcess();
}

void SetWorld(Distributor* world) {
  g_world = world;
}

const Spellings& CliSpellings() {
  // A field's flag is "--" and the field with '-' for '_' (keep_at_bound: --keep-at-bound), but
  // for these.
  static const Spellings kFlags = {{{"xtol_abs", "--xtol"},
                                    {"ftol_abs", "--ftol"},
                                    {"table_gains", "--gains"},
                                    {"rate_hz", "--rate"},
                                    {"controller_export", "export --controller"}},
                                   [](std::string_view field) {
                                     std::string flag = "--";
                                     flag += field;
                                     std::replace(flag.begin(), flag.end(), '_', '-');
                                     return flag;
                                   }};
  return kFlags;
}

std::string Spelled(std::string_view text) {
  return CliSpellings().Spell(text);
}

void OrThrow(const Status& status) {
  if (status.code() == Status::Code::kInvalid) throw InputError(status.message());
  if (status.code() == Status::Code::kFailed) throw std::runtime_error(status.message());
}

void Say(const std::string& line) {
  std::cout << line << "\n" << std::flush;
}

void Warn(const std::string& text) {
  if (World().root()) std::cerr << "tandemtune: warning: " << OneLine(Spelled(text)) << "\n";
}

void Warn(const std::vector<std::string>& texts) {
  for (const std::string& text : texts) Warn(text);
}

std::string ReadInput(const std::string& flag, const std::string& path, InputKind kind) {
  if (path.empty()) throw InputError(fmt::format("{}: empty path", flag));
  std::string text;
  if (Status problem = ReadFileBounded(path, kind.limit, kind.what, &text); !problem.ok()) {
    throw InputError(fmt::format("{}: {}", EchoPath(path), problem.message()));
  }
  return text;
}

void WriteOutput(const std::string& path, std::string_view content) {
  if (!World().root()) return;  // under MPI, rank 0 writes every file
  if (Status problem = WriteFileAtomic(path, content); !problem.ok()) {
    throw std::runtime_error(problem.message());
  }
}

Scenario LoadScenario(const std::optional<std::string>& scenario_path,
                      const std::vector<std::string>& sets, const MonteCarloFlags& monte_carlo,
                      const std::vector<Override>& more) {
  Scenario scenario;
  OrThrow(tandemtune::LoadScenario(
      {scenario_path, sets, more, monte_carlo.samples, monte_carlo.seed}, &scenario));
  return scenario;
}

void MonteCarloFlags::Register(CLI::App* cmd) {
  cmd->add_option("--samples", samples,
                  "Monte Carlo samples per point (monte_carlo.samples; docs/robust.md)");
  cmd->add_option("--seed", seed,
                  "Monte Carlo seed (monte_carlo.seed): the same seed, the same samples");
}

std::vector<double> ParseAxisFlag(const std::string& flag, std::string_view key,
                                  const std::string& text) {
  std::vector<double> values;
  std::vector<std::string> warnings;
  const Status status = ParseAxisText(flag, *FindParameter(key), text, &values, &warnings);
  OrThrow(status);
  Warn(warnings);
  return values;
}

int ParseThreads(const std::optional<std::string>& text) {
  if (!text) return omp_get_max_threads();
  int threads = 0;
  const char* end = text->data() + text->size();
  const auto [ptr, ec] = std::from_chars(text->data(), end, threads);
  if (text->empty() || ec != std::errc() || ptr != end || threads < 1 || threads > 1024) {
    throw InputError(
        fmt::format("--threads: must be a whole number from 1 to 1024 (got '{}')", Echo(*text)));
  }
  return threads;
}

void Progress::Begin(std::string_view label, std::size_t total, std::size_t done,
                     std::string_view unit) {
  label_ = label;
  unit_ = unit;
  total_ = total;
  done_ = start_done_ = done;
  enabled_ = ::isatty(STDERR_FILENO) == 1 && World().root();
  start_ = last_draw_ = std::chrono::steady_clock::now();
  Draw(true);
}

void Progress::End() {
  Draw(true);
  if (enabled_) std::fputc('\n', stderr);
  enabled_ = false;
}

void Progress::Draw(bool force) {
  if (!enabled_) return;
  const auto now = std::chrono::steady_clock::now();
  if (!force && now - last_draw_ < std::chrono::milliseconds(100)) return;
  last_draw_ = now;
  const double elapsed = std::chrono::duration<double>(now - start_).count();
  const double rate = elapsed > 0 ? static_cast<double>(done_ - start_done_) / elapsed : 0.0;
  const double left = rate > 0 ? static_cast<double>(total_ - done_) / rate : 0.0;
  constexpr int kWidth = 30;
  const int filled = total_ > 0 ? static_cast<int>(kWidth * done_ / total_) : kWidth;
  std::fprintf(stderr, "\r%s [%s%s] %zu/%zu %s, %.0f/s, %d:%02d left ", label_.c_str(),
               std::string(static_cast<std::size_t>(filled), '#').c_str(),
               std::string(static_cast<std::size_t>(kWidth - filled), '.').c_str(), done_, total_,
               unit_.c_str(), rate, static_cast<int>(left) / 60, static_cast<int>(left) % 60);
  std::fflush(stderr);
}

JobContext JobRunner::Context(int threads) {
  JobContext c;
  c.threads = threads;
  c.distributor = &World();
  c.progress = &progress;
  c.stop = interruption.token();
  c.on_point = [this] { interruption.CountPoint(); };
  return c;
}

int JobRunner::Stopped(const Status& interrupted) const {
  if (World().root()) {
    std::cerr << fmt::format("tandemtune: {}: run the same command again to resume\n",
                             interrupted.message());
  }
  return interruption.exit_code();
}

DrawnFigures RunFolderScript(const char* script, const std::string& dir) {
  if (!World().root()) return {};  // under MPI, rank 0 draws
  FigureScriptResult r = RunFigureScript(script, {dir});
  OrThrow(r.status);
  return std::move(r.figures);
}

DrawnFigures DrawOrSay(const char* script, const std::string& dir, bool skip) {
  if (skip) return {};
  try {
    return RunFolderScript(script, dir);
  } catch (const InputError&) {
    throw;
  } catch (const std::runtime_error& e) {
    DrawnFigures none;
    none.problem = OneLine(e.what(), 300);
    Warn("no figures drawn: " + none.problem);
    return none;
  }
}

int StoppedExit(const Status& status, std::string_view command, const Interruption& interruption) {
  OrThrow(status);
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
  OrThrow(PlanOf(inputs, outputs).Check());
}

std::string CheckFolderPlan(const FlagPaths& inputs, const std::string& out,
                            const std::vector<std::string>& files, bool no_figures,
                            std::span<const char* const> figures) {
  IoPlan plan = PlanOf(inputs, {});
  OrThrow(PlanOutputFolder(out, files, &plan));
  std::error_code ec;
  if (!no_figures && std::filesystem::is_directory(out, ec)) {
    AddFigureOutputs(plan, "--out", out, figures);
  }
  OrThrow(plan.Check());
  return out;
}

void WriteFiles(const std::string& dir,
                const std::vector<std::pair<std::string, std::string>>& files) {
  for (const auto& [name, text] : files) {
    WriteOutput((std::filesystem::path(dir) / name).string(), text);
  }
}

}  // namespace tandemtune::cli
