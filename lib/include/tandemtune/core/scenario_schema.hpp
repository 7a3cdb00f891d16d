// The one schema of the scenario (docs/model.md §2–§5): every settable parameter with its key,
// unit, default, valid range and meaning. The YAML reader and writer, `Validate`, `--set`/`--sweep`
// overrides and the generated docs (docs/scenario.md) all go through this table.
#pragma once

#include <span>
#include <string>
#include <string_view>

#include "tandemtune/core/scenario.hpp"
#include "tandemtune/core/status.hpp"

namespace tandemtune {

enum class ParamType {
  kReal,     ///< a finite double
  kInteger,  ///< a whole number (stored as double in the accessors)
  kChoice,   ///< one of `choices`, stored as its index
};

/// One scenario parameter. Every value is read and written as a double through `get` and `set`
/// (a choice as its index), so sweeps and overrides treat all parameters alike.
struct ParameterInfo {
  std::string_view key;          ///< dotted path, also the YAML nesting: "follower.p_z"
  std::string_view unit;         ///< "rpm/N", "-" for dimensionless, "" for choices
  std::string_view description;  ///< one line
  ParamType type = ParamType::kReal;
  double lower = 0.0;  ///< valid range [lower, upper], open where the flags say
  double upper = 0.0;
  bool lower_open = false;
  bool upper_open = false;
  std::span<const std::string_view> choices;  ///< for kChoice: fixed names ...
  double (*get)(const Scenario&) = nullptr;
  void (*set)(Scenario&, double) = nullptr;
  /// ... or the names of a kind of part, which the part lists and registrations give
  /// (composition.hpp): follower.law, simulation.coupling.
  std::span<const std::string_view> (*choices_of)() = nullptr;

  /// The names of a kChoice, in the order of their values.
  std::span<const std::string_view> Choices() const {
    return choices_of != nullptr ? choices_of() : choices;
  }
};

/// All parameters, in the order the YAML file and the docs list them: the library's, then those
/// registered parts added (AddScenarioParameter).
std::span<const ParameterInfo> ScenarioParameters();

/// Adds a registered part's setting (compose.hpp's RegisterFollowerLaw), before any scenario is
/// read; its key must be new. Throws std::logic_error otherwise or beyond 64 added rows.
void AddScenarioParameter(const ParameterInfo& info);

/// The parameter with this key, or nullptr.
const ParameterInfo* FindParameter(std::string_view key);

/// How generated names and labels call a parameter (a table's columns, an exported schedule's
/// variables, a figure's axes). The article's two keys keep the article's names.
/// ShortName: "mass", "pz", else the key's last part ("d_z"): identifiers.
/// Symbol: "mP", "P_Z", else the key: formulas and short labels.
/// DisplayName: "payload mass mP", "follower vertical gain P_Z", else the key: descriptions.
std::string ShortName(std::string_view key);
std::string Symbol(std::string_view key);
std::string DisplayName(std::string_view key);

/// Ok when `value` is valid for `info`, otherwise invalid with "must be > 0 (got -1)" and the like
/// (no field: the caller puts the key before it).
Status CheckValue(const ParameterInfo& info, double value);

/// The valid range as text: "> 0", "[0, 1]", "any finite", "rk4 | cvode".
std::string RangeText(const ParameterInfo& info);

/// A value as the YAML file writes it: shortest text that reads back to the same double, or the
/// choice's name.
std::string FormatValue(const ParameterInfo& info, double value);

/// Parses the text of one value ("200", "1e-8", "cvode"). Ok on success (and sets *value),
/// otherwise invalid with what is wrong ("expected a number, got 'abc'"), without the key.
Status ParseValue(const ParameterInfo& info, std::string_view text, double* value);

/// The schema as a Markdown table (key, unit, default, valid range, meaning).
std::string SchemaMarkdown();

}  // namespace tandemtune
