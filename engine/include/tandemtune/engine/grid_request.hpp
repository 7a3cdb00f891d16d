// A job's grid from the texts its caller was given (docs/optimize.md): the scheduling variable
// (`by`, or `masses` for payload.mass), the gain (`gain`, or `pz` for follower.p_z), further swept
// parameters, each as "a:step:b" or "a,b,c" (and "key=..." where the key is given too). The CLI
// (`sweep`, `table`, `validate`, `analyze`) and the Python module build their grids here, so a grid
// means the same and is refused with the same reasons in both; messages name the inputs by their
// fields (text.hpp's Field), which each front end spells its own way (`--masses`, `masses`).
#pragma once

#include <initializer_list>
#include <optional>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "tandemtune/core/scenario.hpp"
#include "tandemtune/core/scenario_schema.hpp"
#include "tandemtune/core/status.hpp"
#include "tandemtune/core/text.hpp"
#include "tandemtune/engine/file_io.hpp"
#include "tandemtune/optimize/grid.hpp"

namespace tandemtune {

/// The default grid of docs/optimize.md.
inline constexpr const char* kDefaultMasses = "0:0.25:5";
inline constexpr const char* kDefaultGains = "40:5:210";
/// The default masses where the beam is a body of its own (it refuses m_P < 0.1 kg).
inline constexpr const char* kDefaultBeamMasses = "0.25:0.25:5";
/// The default masses of `coupling`: kDefaultBeamMasses where it has a beam, else kDefaultMasses.
const char* DefaultMasses(Coupling coupling);

/// One axis's values as the caller has them: a text ("0:0.25:5", "1,2.5,4"), parsed by
/// ParseAxisValues, or the numbers themselves (a front end's list), checked by CheckAxisValues.
struct AxisValues {
  AxisValues() = default;
  AxisValues(std::string text) : text(std::move(text)) {}  // NOLINT: a text is an axis's values
  AxisValues(const char* text) : text(text) {}             // NOLINT
  AxisValues(std::vector<double> numbers) : numbers(std::move(numbers)), given_as_numbers(true) {}
  std::string text;
  std::vector<double> numbers;
  bool given_as_numbers = false;
};

/// A parameter and its values: the text "key=values", or the key and the values given apart.
struct KeyedAxis {
  KeyedAxis() = default;
  KeyedAxis(std::string text) : text(std::move(text)) {}  // NOLINT: "key=values"
  KeyedAxis(const char* text) : text(text) {}             // NOLINT
  KeyedAxis(std::string key, AxisValues values) : key(std::move(key)), values(std::move(values)) {}
  std::string text;                  ///< "key=values", or "" when key and values are apart
  std::string key;                   ///< the key given apart
  std::optional<AxisValues> values;  ///< the values given apart
  /// The key: the given one, or the text's part before its '='.
  std::string Key() const;
};

/// Several keyed axes; from the texts a command line collects, too.
struct KeyedAxes : std::vector<KeyedAxis> {
  KeyedAxes() = default;
  KeyedAxes(const std::vector<std::string>& texts)  // NOLINT: each "key=values"
      : std::vector<KeyedAxis>(texts.begin(), texts.end()) {}
  KeyedAxes(std::vector<KeyedAxis> axes) : std::vector<KeyedAxis>(std::move(axes)) {}  // NOLINT
  KeyedAxes(std::initializer_list<KeyedAxis> axes) : std::vector<KeyedAxis>(axes) {}   // NOLINT
};

struct GridRequest {
  std::optional<KeyedAxis> by;       ///< the scheduling variable and its values
  std::optional<AxisValues> masses;  ///< values of payload.mass (when `by` is not given)
  KeyedAxes gain;                    ///< several only for a table (joint gains)
  std::optional<AxisValues> pz;      ///< values of follower.p_z (when `gain` is not given)
  KeyedAxes sweeps;                  ///< inner axes (not for a table)
  /// The masses when none are given; kDefaultMasses is the coupling's DefaultMasses.
  std::string default_masses = kDefaultMasses;
  bool table = false;  ///< a table's grid (MakeTableGrid): the scheduling variable, then gains
  /// The keys the scheduling variable and the gain must be (a model's, for validate), or nullptr.
  const ParameterInfo* expect_by = nullptr;
  const ParameterInfo* expect_gain = nullptr;
  /// A model of several gains (validate): its further gains, in its order. Each gain's grid is
  /// then given by one `gain` entry (or `pz` for follower.p_z) in any order; the grid's gain axes
  /// follow the model's order.
  std::vector<const ParameterInfo*> expect_more_gains;
  /// The most memory the job may hold (JobMemoryBytes) [bytes]; 0: no limit.
  double memory_limit_bytes = kMemoryLimitBytes;
};

/// Parses the values of one axis of `key` ("0:0.25:5"); invalid "<name>: <problem>". A range that
/// stops short of its end adds "<name>: <warning>" to *warnings.
Status ParseAxisText(std::string_view name, const ParameterInfo& param, std::string_view text,
                     std::vector<double>* values, std::vector<std::string>* warnings);

/// "key=values" ("follower.d_z=1:1:5"): the parameter and its values, or why not in one line.
Status ParseKeyAxisText(std::string_view name, std::string_view text, const ParameterInfo** param,
                        std::vector<double>* values, std::vector<std::string>* warnings);

/// The values of one axis of `key`, as a text (ParseAxisText) or as numbers (CheckAxisValues);
/// invalid "<name>: <problem>".
Status ParseAxis(std::string_view name, const ParameterInfo& param, const AxisValues& given,
                 std::vector<double>* values, std::vector<std::string>* warnings);

/// A keyed axis, as a text (ParseKeyAxisText) or as a key and its values, or why not in one line.
Status ParseKeyAxis(std::string_view name, const KeyedAxis& given, const ParameterInfo** param,
                    std::vector<double>* values, std::vector<std::string>* warnings);

/// The grid of `request` over `base`, its memory checked, then every point of it against `base`
/// (ValidatePoints). Invalid: one line naming the input and what is wrong, its field() the input
/// of the request it is about (by, masses, gain, pz, sweep) where it is one input's; the axes'
/// warnings go to *warnings.
Status MakeRequestedGrid(const Scenario& base, const GridRequest& request, SweepGrid* grid,
                         std::vector<std::string>* warnings);

}  // namespace tandemtune
