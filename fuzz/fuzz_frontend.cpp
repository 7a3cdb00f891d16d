// libFuzzer harness of what both front ends do with a value a user types: the CLI's
// `--set key=value` and the Python module's `scenario[key] = value` both hand the text to
// ApplyOverride. Input: the key, a newline, the value. No input may crash it; a refusal is one
// printable line (the module raises it as its message: no control character, no NUL); an accepted
// value that leaves the scenario valid as a whole gives YAML that reads back to the same scenario.
#include <cstdint>
#include <cstdlib>
#include <string>
#include <string_view>

#include "tandemtune/core/scenario_schema.hpp"
#include "tandemtune/core/scenario_yaml.hpp"
#include "tandemtune/core/text.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string_view input(reinterpret_cast<const char*>(data), size);
  const std::size_t newline = input.find('\n');
  if (newline == std::string_view::npos) return 0;
  const std::string key(input.substr(0, newline));
  const std::string value(input.substr(newline + 1));
  tandemtune::Scenario scenario;
  const std::string problem = tandemtune::ApplyOverride(key, value, &scenario).message();
  if (!problem.empty()) {
    for (const char c : problem) {
      const auto u = static_cast<unsigned char>(c);
      if (u < 0x20 || u == 0x7F) std::abort();  // a raw control character in a message
    }
    if (tandemtune::OneLine(problem) != problem) std::abort();
    return 0;
  }
  // A value can be valid alone and leave the scenario invalid as a whole (a weight of 0 beside
  // other weights of 0): every run refuses that scenario, and so does the YAML reader.
  if (!tandemtune::Validate(scenario).ok()) return 0;
  tandemtune::Scenario again;
  if (!tandemtune::ApplyScenarioYaml(tandemtune::ScenarioToYaml(scenario), &again).ok() ||
      !(again == scenario)) {
    std::abort();
  }
  return 0;
}
