// Sweep grids (docs/optimize.md): the cross product of value lists of any scenario parameters.
// The first axis is outermost; points are numbered row-major, values ascend as given.
#pragma once

#include <cstddef>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "tandemtune/core/scenario.hpp"
#include "tandemtune/core/scenario_schema.hpp"
#include "tandemtune/core/status.hpp"

namespace tandemtune {

/// The values of one swept parameter.
struct SweepAxis {
  const ParameterInfo* param = nullptr;
  std::vector<double> values;
};

/// Parses the values of one axis: a range "a:step:b" or a comma-separated list "1,2.5,4" (names for
/// a choice parameter: "rk4,cvode"). A range's values are a + i·step, never accumulated, rounded to
/// the decimal places it is written with (0:0.1:1 gives 0.7, not 0.7000000000000001); b is included
/// when (b − a)/step is a whole number within 1e-9, and otherwise *warning (when given) says where
/// the range ends instead. Every value is checked against the parameter's valid range; values must
/// be distinct. Ok, or invalid with one line saying what is wrong (without the parameter's key).
Status ParseAxisValues(const ParameterInfo& param, std::string_view text,
                       std::vector<double>* values, std::string* warning = nullptr);
/// The checks ParseAxisValues makes of the values it parsed, for values given as numbers: at
/// least one, each in the parameter's valid range, all distinct. Ok, or invalid with one line.
Status CheckAxisValues(const ParameterInfo& param, std::span<const double> values);

/// The most points a grid may have.
inline constexpr std::size_t kMaxGridPoints = 100'000'000;

class SweepGrid {
 public:
  /// Adds an axis; ok, or invalid with why not (a parameter swept twice, too many points).
  Status AddAxis(SweepAxis axis);

  const std::vector<SweepAxis>& axes() const { return axes_; }
  std::size_t size() const;  ///< number of points (1 for a grid without axes)

  /// The index of each axis's value at point `index` (first axis outermost).
  void Coordinates(std::size_t index, std::size_t* coordinates) const;
  /// `base` with point `index`'s values applied.
  Scenario ScenarioAt(const Scenario& base, std::size_t index) const;
  /// Ok when every point's scenario passes Validate, else the first failing point's status
  /// ("grid point 3: …"; the scenario's own message for a grid without axes).
  Status ValidatePoints(const Scenario& base) const;
  /// A canonical text of the grid (keys and every value as %.17g), for checkpoint keys.
  std::string Describe() const;

 private:
  std::vector<SweepAxis> axes_;
};

}  // namespace tandemtune
