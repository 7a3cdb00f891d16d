// A scenario as a front end's user gives it: the embedded default, then a YAML file read with the
// library's bound (file_io.hpp), then overrides in order, each checked against the schema, and the
// result validated as a whole. Messages name the inputs by their fields (text.hpp's Field).
#pragma once

#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "tandemtune/core/scenario.hpp"
#include "tandemtune/core/status.hpp"

namespace tandemtune {

/// One schema key set to a text: through `set` ("key=value"), or a dedicated input ("mass").
struct ScenarioOverride {
  std::string field;  ///< the input it came from: "set", "mass", "samples", …
  std::string key;    ///< schema key
  std::string value;  ///< text
};

/// "key=value" of the input `set` as an override, or invalid "<set>: expected key=value, got …".
Status ParseSetText(std::string_view text, ScenarioOverride* out);

/// What sets the scenario, applied in this order.
struct ScenarioInputs {
  std::optional<std::string> path;           ///< the YAML file (field scenario)
  std::vector<std::string> sets;             ///< "key=value" each (field set)
  std::vector<ScenarioOverride> overrides;   ///< the front end's dedicated inputs
  std::optional<std::string> samples, seed;  ///< monte_carlo.samples and .seed (docs/robust.md)
};

/// The scenario of `inputs`, or invalid: "<scenario>: empty path", "<path>: <what is wrong>" (the
/// file or, with nothing applied after it, the whole), "<set>: expected key=value, got …", "<set>
/// follower.p_z: …", "<mass>: must be …", or "scenario: …" (the whole, after what was applied).
Status LoadScenario(const ScenarioInputs& inputs, Scenario* scenario);

}  // namespace tandemtune
