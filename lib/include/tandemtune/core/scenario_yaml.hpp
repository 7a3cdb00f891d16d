// Scenario files in YAML: a nested mapping whose leaves are the schema's parameters
// (scenario_schema.hpp). Any subset may be given; the rest keep their values. Text in, text out:
// the caller owns the files.
#pragma once

#include <string>
#include <string_view>
#include <vector>

#include "tandemtune/core/scenario.hpp"
#include "tandemtune/core/status.hpp"

namespace tandemtune {

/// Applies the YAML document `text` on top of *scenario and validates the result. Ok on success;
/// otherwise invalid with one line such as "line 4: follower.p_z: must be > 0 (got -1)", and
/// *scenario is left unchanged.
Status ApplyScenarioYaml(std::string_view text, Scenario* scenario);

/// Sets one parameter from its text ("follower.p_z", "120"), or the path of `manoeuvre.log`; the
/// scenario is not re-validated as a whole (call Validate). Ok, or invalid with "follower.p_z: must
/// be > 0 (got -1)".
Status ApplyOverride(std::string_view key, std::string_view value, Scenario* scenario);

/// The full scenario as YAML, every parameter with its unit as a comment. Reads back to the same
/// values (ApplyScenarioYaml).
std::string ScenarioToYaml(const Scenario& scenario);

/// A logged manoeuvre's samples as 16 hex digits (FNV-1a of their bits): ScenarioToYaml writes it
/// beside manoeuvre.log, so that the scenario's hash is the log's too.
std::string ManoeuvreLogDigest(const ManoeuvreLog& log);

/// The scenario's identity: HashText of ScenarioToYaml, so the same values hash the same however
/// the file that gave them was written.
std::string ScenarioHash(const Scenario& scenario);

/// The keys whose values differ between two scenarios, in schema order.
std::vector<std::string> DifferingKeys(const Scenario& a, const Scenario& b);

}  // namespace tandemtune
