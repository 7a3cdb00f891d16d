#include "tandemtune/optimize/grid.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <charconv>
#include <cmath>
#include <set>

#include "tandemtune/core/text.hpp"

namespace tandemtune {
namespace {

std::string_view Trim(std::string_view s) {
  while (!s.empty() && s.front() == ' ') s.remove_prefix(1);
  while (!s.empty() && s.back() == ' ') s.remove_suffix(1);
  return s;
}

// Parses one number of a range with the parameter's checks but without its range (a step may be
// anything positive).
Status ParseNumber(std::string_view text, std::string_view what, double* value) {
  static const ParameterInfo kAnyReal{"",   "",   "", ParamType::kReal, -HUGE_VAL, HUGE_VAL,
                                      true, true, {}, nullptr,          nullptr};
  const Status problem = ParseValue(kAnyReal, text, value);
  return problem.ok() ? problem : Status::Invalid(fmt::format("{} {}", what, problem.message()));
}

// The decimal places a number is written with: "0.25" → 2, "5" → 0, "1e-3" → 3, "2.5e1" → 0.
int DecimalPlaces(std::string_view text) {
  text = Trim(text);
  const std::size_t e = text.find_first_of("eE");
  const std::string_view mantissa = text.substr(0, e);
  const std::size_t dot = mantissa.find('.');
  int places = dot == std::string_view::npos ? 0 : static_cast<int>(mantissa.size() - dot - 1);
  if (e != std::string_view::npos) {
    int exponent = 0;
    const std::string_view digits = text.substr(e + 1);
    const char* first = digits.data() + (digits.starts_with('+') ? 1 : 0);
    std::from_chars(first, digits.data() + digits.size(), exponent);
    places -= exponent;
  }
  return std::max(places, 0);
}

}  // namespace

Status ParseAxisValues(const ParameterInfo& param, std::string_view text,
                       std::vector<double>* values, std::string* warning) {
  values->clear();
  if (warning != nullptr) warning->clear();
  text = Trim(text);
  if (text.empty()) return Status::Invalid("empty list of values");
  const std::size_t first_colon = text.find(':');
  if (first_colon != std::string_view::npos) {
    if (param.type == ParamType::kChoice) {
      return Status::Invalid(
          fmt::format("takes a list of names ({}), not a range", RangeText(param)));
    }
    const std::size_t second_colon = text.find(':', first_colon + 1);
    if (second_colon == std::string_view::npos ||
        text.find(':', second_colon + 1) != std::string_view::npos) {
      return Status::Invalid(fmt::format("expected a range a:step:b, got '{}'", Echo(text)));
    }
    double a = 0, step = 0, b = 0;
    Status problem = ParseNumber(text.substr(0, first_colon), "range start:", &a);
    if (problem.ok()) {
      problem = ParseNumber(text.substr(first_colon + 1, second_colon - first_colon - 1),
                            "range step:", &step);
    }
    if (problem.ok()) problem = ParseNumber(text.substr(second_colon + 1), "range end:", &b);
    if (!problem.ok()) return problem;
    if (!(step > 0)) return Status::Invalid(fmt::format("range step must be > 0 (got {})", step));
    if (b < a) return Status::Invalid(fmt::format("range end {} is below its start {}", b, a));
    const double intervals = (b - a) / step;
    if (intervals >= static_cast<double>(kMaxGridPoints)) {
      return Status::Invalid(fmt::format("range {} has more than {} values", text, kMaxGridPoints));
    }
    const double whole = std::round(intervals);
    // docs/optimize.md: b is included when (b − a)/step is a whole number within 1e-9. Value i is
    // a + i·step (never accumulated), rounded to the decimal places the range is written with, so
    // that 0:0.1:1 gives 0.7 and not 0.7000000000000001.
    const bool reaches_end = std::abs(intervals - whole) <= 1e-9;
    const auto count =
        static_cast<std::size_t>(reaches_end ? whole + 1 : std::floor(intervals) + 1);
    const int places =
        std::max({DecimalPlaces(text.substr(0, first_colon)),
                  DecimalPlaces(text.substr(first_colon + 1, second_colon - first_colon - 1)),
                  DecimalPlaces(text.substr(second_colon + 1))});
    const double scale = std::pow(10.0, places);
    values->reserve(count);
    for (std::size_t i = 0; i < count; ++i) {
      const double v = a + static_cast<double>(i) * step;
      values->push_back(places <= 15 && std::abs(v * scale) < 1e15 ? std::round(v * scale) / scale
                                                                   : v);
    }
    if (reaches_end) {
      values->back() = b;  // exactly the end given
    } else if (warning != nullptr) {
      *warning = fmt::format("the range {} ends at {}: the step {} does not divide the span",
                             Echo(text), values->back(), step);
    }
  } else {
    std::size_t start = 0;
    while (true) {
      const std::size_t comma = text.find(',', start);
      const std::string_view item = Trim(text.substr(start, comma - start));
      if (item.empty())
        return Status::Invalid(fmt::format("empty value in the list '{}'", Echo(text)));
      double v = 0;
      if (Status problem = ParseValue(param, item, &v); !problem.ok()) return problem;
      values->push_back(v);
      if (comma == std::string_view::npos) break;
      start = comma + 1;
    }
  }
  return CheckAxisValues(param, *values);
}

Status CheckAxisValues(const ParameterInfo& param, std::span<const double> values) {
  if (values.empty()) return Status::Invalid("empty list of values");
  std::set<double> seen;
  for (double v : values) {
    if (Status problem = CheckValue(param, v); !problem.ok()) return problem;
    if (!seen.insert(v).second) {
      return Status::Invalid(fmt::format("value {} is given twice", FormatValue(param, v)));
    }
  }
  return {};
}

Status SweepGrid::AddAxis(SweepAxis axis) {
  for (const SweepAxis& a : axes_) {
    if (a.param == axis.param)
      return Status::Invalid(fmt::format("{}: swept twice", axis.param->key));
  }
  if (axis.values.empty()) return Status::Invalid(fmt::format("{}: no values", axis.param->key));
  if (static_cast<double>(size()) * static_cast<double>(axis.values.size()) >
      static_cast<double>(kMaxGridPoints)) {
    return Status::Invalid(fmt::format("the grid would have more than {} points", kMaxGridPoints));
  }
  axes_.push_back(std::move(axis));
  return {};
}

std::size_t SweepGrid::size() const {
  std::size_t n = 1;
  for (const SweepAxis& a : axes_) n *= a.values.size();
  return n;
}

void SweepGrid::Coordinates(std::size_t index, std::size_t* coordinates) const {
  for (std::size_t i = axes_.size(); i-- > 0;) {
    const std::size_t n = axes_[i].values.size();
    coordinates[i] = index % n;
    index /= n;
  }
}

Scenario SweepGrid::ScenarioAt(const Scenario& base, std::size_t index) const {
  Scenario s = base;
  for (std::size_t i = axes_.size(); i-- > 0;) {
    const std::size_t n = axes_[i].values.size();
    axes_[i].param->set(s, axes_[i].values[index % n]);
    index /= n;
  }
  return s;
}

Status SweepGrid::ValidatePoints(const Scenario& base) const {
  // Per-value ranges were checked when parsing; cross-field rules (steps dividing the horizon, …)
  // depend on the combination, so every point is validated (about a microsecond each).
  const std::size_t n = size();
  for (std::size_t i = 0; i < n; ++i) {
    if (Status problem = Validate(ScenarioAt(base, i)); !problem.ok()) {
      return axes_.empty() ? problem : problem.WithContext(fmt::format("grid point {}", i));
    }
  }
  return {};
}

std::string SweepGrid::Describe() const {
  std::string out;
  for (const SweepAxis& a : axes_) {
    out += a.param->key;
    for (double v : a.values) out += fmt::format(" {:.17g}", v);
    out += '\n';
  }
  return out;
}

}  // namespace tandemtune
