#include "cli_common.hpp"

#include <fmt/format.h>
#include <unistd.h>

#include <CLI/CLI.hpp>
#include <filesystem>
#include <iostream>

#include "tandemtune/core/scenario_yaml.hpp"
#include "tandemtune/core/text.hpp"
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
  static const Spellings kFlags = {
      {"by", "--by"},
      {"masses", "--masses"},
      {"gain", "--gain"},
      {"pz", "--pz"},
      {"sweep", "--sweep"},
      {"gains", "--gains"},
      {"laws", "--laws"},
      {"grips", "--grips"},
      {"validate_masses", "--validate-masses"},
      {"scenario", "--scenario"},
      {"set", "--set"},
      {"out", "--out"},
      {"keep_at_bound", "--keep-at-bound"},
      {"form", "--form"},
      {"fresh", "--fresh"},
      {"param", "--param"},
      {"target", "--target"},
      {"header", "--header"},
      {"fll", "--fll"},
      {"rules", "--rules"},
      {"restarts", "--restarts"},
      {"max_iterations", "--max-iterations"},
      {"controller_export", "export --controller"},
      {"controller", "--controller"},
      {"xtol_abs", "--xtol"},
      {"ftol_abs", "--ftol"},
      {"max_evals", "--max-evals"},
      {"starts", "--starts"},
      {"step", "--step"},
      {"name", "--name"},
      {"table_gains", "--gains"},
      {"forms", "--forms"},
      {"design_masses", "--design-masses"},
      {"rates", "--rates"},
      {"model", "--model"},
      {"max_step", "--max-step"},
      {"smoothing", "--smoothing"},
      {"rate_hz", "--rate"},
      {"nan_output", "--nan-output"},
      {"acceptance", "--acceptance"},
      {"fis", "--fis"},
  };
  return kFlags;
}

std::string Spelled(std::string_view text) {
  return CliSpellings().Spell(text);
}

void Warn(const std::string& text) {
  if (World().root()) std::cerr << "tandemtune: warning: " << OneLine(Spelled(text)) << "\n";
}

std::string ReadInput(const std::string& flag, const std::string& path, InputKind kind) {
  if (path.empty()) throw InputError(fmt::format("{}: empty path", flag));
  std::string text;
  if (Status problem = ReadFileBounded(path, kind.limit, kind.what, &text); !problem.ok()) {
    throw InputError(fmt::format("{}: {}", EchoPath(path), problem.message()));
  }
  return text;
}

void CheckPlan(const IoPlan& plan) {
  if (Status problem = plan.Check(); !problem.ok()) throw InputError(problem.message());
}

void WriteOutput(const std::string& path, std::string_view content) {
  if (!World().root()) return;  // under MPI, rank 0 writes every file
  if (Status problem = WriteFileAtomic(path, content); !problem.ok()) {
    throw std::runtime_error(problem.message());
  }
}

void CheckMemory(const std::string& what, double bytes) {
  if (std::string p = MemoryProblem(what, bytes, kMemoryLimitBytes); !p.empty()) {
    throw InputError(p);
  }
}

Scenario LoadScenario(const std::optional<std::string>& scenario_path,
                      const std::vector<Override>& overrides) {
  Scenario scenario;
  if (scenario_path) {
    const std::string text = ReadInput("--scenario", *scenario_path, kScenarioInput);
    const std::string problem = ApplyScenarioYaml(text, &scenario).message();
    if (!problem.empty())
      throw InputError(fmt::format("{}: {}", EchoPath(*scenario_path), problem));
  }
  for (const Override& o : overrides) {
    const std::string problem = ApplyOverride(o.key, o.value, &scenario).message();
    if (!problem.empty()) {
      // "--mass: must be >= 0 (got -1)" for dedicated flags, "--set follower.p_z: ..." for --set.
      const std::size_t colon = problem.find(": ");
      throw InputError(o.flag == "--set"
                           ? fmt::format("--set {}", problem)
                           : fmt::format("{}: {}", o.flag, problem.substr(colon + 2)));
    }
  }
  const std::string problem = Validate(scenario).message();
  if (!problem.empty()) {
    throw InputError(scenario_path && overrides.empty()
                         ? fmt::format("{}: {}", EchoPath(*scenario_path), problem)
                         : fmt::format("scenario: {}", problem));
  }
  return scenario;
}

void MonteCarloFlags::Register(CLI::App* cmd) {
  cmd->add_option("--samples", samples,
                  "Monte Carlo samples per point (monte_carlo.samples; docs/robust.md)");
  cmd->add_option("--seed", seed,
                  "Monte Carlo seed (monte_carlo.seed): the same seed, the same samples");
}

void MonteCarloFlags::AddTo(std::vector<Override>& overrides) const {
  if (samples) overrides.push_back({"--samples", "monte_carlo.samples", *samples});
  if (seed) overrides.push_back({"--seed", "monte_carlo.seed", *seed});
}

Override ParseSetOption(const std::string& text) {
  const std::size_t eq = text.find('=');
  if (eq == std::string::npos || eq == 0) {
    throw InputError(fmt::format("--set: expected key=value, got '{}'", Echo(text)));
  }
  return Override{"--set", text.substr(0, eq), text.substr(eq + 1)};
}

std::string CheckOutputFolder(const std::string& out, const std::vector<std::string>& files,
                              IoPlan& plan) {
  namespace fs = std::filesystem;
  const fs::path dir(out);
  std::error_code ec;
  if (out.empty()) throw InputError("--out: empty path");
  if (fs::exists(dir, ec) && !fs::is_directory(dir, ec)) {
    throw InputError(fmt::format("--out: {} exists and is not a folder", EchoPath(out)));
  }
  if (fs::is_directory(dir, ec)) {
    for (const std::string& name : files) plan.AddOutput("--out", (dir / name).string());
  }
  return dir.string();
}

void CreateOutputFolder(const std::string& out) {
  std::error_code ec;
  std::filesystem::create_directories(out, ec);
  if (ec) throw InputError(fmt::format("--out: cannot create {}: {}", EchoPath(out), ec.message()));
  if (::access(out.c_str(), W_OK) != 0) {
    throw InputError(fmt::format("--out: {} is not writable", EchoPath(out)));
  }
}

OutputFolder::OutputFolder(const std::string& out) {
  namespace fs = std::filesystem;
  std::error_code ec;
  fs::path p = fs::absolute(out, ec).lexically_normal();
  if (!p.has_filename()) p = p.parent_path();  // "dir/" names dir
  for (; !fs::exists(p, ec) && p != p.parent_path(); p = p.parent_path()) {
    created_.push_back(p.string());
  }
  CreateOutputFolder(out);
}

OutputFolder::~OutputFolder() {
  if (keep_) return;
  std::error_code ec;
  for (const std::string& p : created_) std::filesystem::remove(p, ec);  // only if empty
}

Scenario LoadScenario(const std::optional<std::string>& scenario_path,
                      const std::vector<std::string>& sets, const MonteCarloFlags& monte_carlo) {
  std::vector<Override> overrides;
  for (const std::string& s : sets) overrides.push_back(ParseSetOption(s));
  monte_carlo.AddTo(overrides);
  return LoadScenario(scenario_path, overrides);
}

}  // namespace tandemtune::cli
