#include "tandemtune/engine/scenario_inputs.hpp"

#include <fmt/format.h>

#include "tandemtune/core/scenario_yaml.hpp"
#include "tandemtune/core/text.hpp"
#include "tandemtune/engine/file_io.hpp"
#include "tandemtune/engine/manoeuvre_log.hpp"

namespace tandemtune {

Status ParseSetText(std::string_view text, ScenarioOverride* out) {
  const std::size_t eq = text.find('=');
  if (eq == std::string_view::npos || eq == 0) {
    return Status::InvalidField("set", fmt::format("expected key=value, got '{}'", Echo(text)));
  }
  *out = {"set", std::string(text.substr(0, eq)), std::string(text.substr(eq + 1))};
  return {};
}

Status LoadScenario(const ScenarioInputs& inputs, Scenario* scenario) {
  *scenario = Scenario{};
  std::vector<ScenarioOverride> overrides;  // each text checked before the file is read
  for (const std::string& text : inputs.sets) {
    if (Status s = ParseSetText(text, &overrides.emplace_back()); !s.ok()) return s;
  }
  overrides.insert(overrides.end(), inputs.overrides.begin(), inputs.overrides.end());
  if (inputs.samples) overrides.push_back({"samples", "monte_carlo.samples", *inputs.samples});
  if (inputs.seed) overrides.push_back({"seed", "monte_carlo.seed", *inputs.seed});
  if (const std::optional<std::string>& path = inputs.path) {
    if (path->empty()) return Status::InvalidField("scenario", "empty path");
    std::string text;
    Status problem = ReadFileBounded(*path, kScenarioInput.limit, kScenarioInput.what, &text);
    if (problem.ok()) problem = ApplyScenarioYaml(text, scenario);
    if (!problem.ok()) {
      return Status::Invalid(fmt::format("{}: {}", EchoPath(*path), problem.message()))
          .WithField("scenario");
    }
  }
  for (const ScenarioOverride& o : overrides) {
    const std::string problem = ApplyOverride(o.key, o.value, scenario).message();
    if (problem.empty()) continue;
    // "<mass>: must be >= 0 (got -1)" for dedicated inputs, "<set> follower.p_z: ..." for set.
    if (o.field == "set") {
      return Status::Invalid(fmt::format("{} {}", Field("set"), problem)).WithField("set");
    }
    return Status::InvalidField(o.field, problem.substr(problem.find(": ") + 2));
  }
  // A logged manoeuvre's CSV, once the scenario names it (docs/model.md §3).
  if (Status problem = ReadManoeuvreLog(scenario); !problem.ok()) {
    return Status::Invalid(fmt::format("scenario: {}", problem.message()));
  }
  if (const std::string problem = Validate(*scenario).message(); !problem.empty()) {
    return Status::Invalid(inputs.path && overrides.empty()
                               ? fmt::format("{}: {}", EchoPath(*inputs.path), problem)
                               : fmt::format("scenario: {}", problem));
  }
  return {};
}

}  // namespace tandemtune
