// libFuzzer harness of the scenario reader: no input may crash it, and whatever it
// accepts must write back to YAML that reads to the same scenario.
#include <cstdint>
#include <cstdlib>
#include <string_view>

#include "tandemtune/core/scenario_yaml.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  tandemtune::Scenario scenario;
  if (!tandemtune::ApplyScenarioYaml(text, &scenario).ok()) return 0;
  tandemtune::Scenario again;
  if (!tandemtune::ApplyScenarioYaml(tandemtune::ScenarioToYaml(scenario), &again).ok() ||
      !(again == scenario)) {
    std::abort();  // an accepted scenario that does not round-trip
  }
  return 0;
}
