#include "tandemtune/fit/schedule_model.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <charconv>
#include <cmath>
#include <limits>
#include <vector>

namespace tandemtune {

// The branches never divide by a zero width: each division happens only strictly inside an edge.
double MembershipFunction::Degree(double x) const {
  switch (shape) {
    case Shape::kLeftShoulder:
      if (x <= b) return 1.0;
      if (x >= c) return 0.0;
      return (c - x) / (c - b);
    case Shape::kRightShoulder:
      if (x >= b) return 1.0;
      if (x <= a) return 0.0;
      return (x - a) / (b - a);
    case Shape::kTriangle:
      if (x < a || x > c) return 0.0;
      if (x < b) return (x - a) / (b - a);
      if (x > b) return (c - x) / (c - b);
      return 1.0;
  }
  return 0.0;
}

std::string ToString(const FormSpec& spec) {
  switch (spec.form) {
    case ScheduleForm::kTs:
      return "ts";
    case ScheduleForm::kAnalytic:
      return "analytic";
    case ScheduleForm::kPoly:
      return fmt::format("poly:{}", spec.n);
    case ScheduleForm::kLut:
      return fmt::format("lut:{}", spec.n);
  }
  return "?";
}

Status ParseFormSpec(std::string_view text, FormSpec* spec) {
  const std::string shown(text.substr(0, 40));
  if (text == "ts" || text == "analytic") {
    *spec = {text == "ts" ? ScheduleForm::kTs : ScheduleForm::kAnalytic, 0};
    return {};
  }
  const std::size_t colon = text.find(':');
  const std::string_view kind = text.substr(0, colon);
  if (colon == std::string_view::npos || (kind != "poly" && kind != "lut")) {
    return Status::Invalid(fmt::format("must be ts, analytic, poly:N or lut:N (got '{}')", shown));
  }
  const std::string_view digits = text.substr(colon + 1);
  int n = 0;
  const auto [end, ec] = std::from_chars(digits.data(), digits.data() + digits.size(), n);
  if (digits.empty() || ec != std::errc() || end != digits.data() + digits.size()) {
    return Status::Invalid(fmt::format("{}:N needs a whole number N (got '{}')", kind, shown));
  }
  if (kind == "poly") {
    if (n < 0)
      return Status::Invalid(
          fmt::format("{} has zero parameters; a polynomial has degree N >= 0", shown));
    if (n > kMaxPolyDegree) {
      return Status::Invalid(fmt::format("{}: the degree is at most {}", shown, kMaxPolyDegree));
    }
    *spec = {ScheduleForm::kPoly, n};
    return {};
  }
  if (n <= 0) {
    return Status::Invalid(
        fmt::format("{} has zero parameters; a lookup table needs at least 2 knots", shown));
  }
  if (n < 2)
    return Status::Invalid(fmt::format("{}: a lookup table needs at least 2 knots", shown));
  if (n > kMaxLutKnots)
    return Status::Invalid(fmt::format("{}: at most {} knots", shown, kMaxLutKnots));
  *spec = {ScheduleForm::kLut, n};
  return {};
}

FormSpec ScheduleModel::Spec() const {
  switch (form) {
    case ScheduleForm::kPoly:
      return {form, static_cast<int>(coefficients.size()) - 1};
    case ScheduleForm::kLut:
      return {form, static_cast<int>(coefficients.size())};
    default:
      return {form, 0};
  }
}

int ScheduleModel::Parameters() const {
  switch (form) {
    case ScheduleForm::kTs:
      return 2 * static_cast<int>(rules.size());
    case ScheduleForm::kAnalytic:
      return 1;
    default:
      return static_cast<int>(coefficients.size());
  }
}

double ScheduleModel::Knot(std::size_t j) const {
  const std::size_t last = coefficients.size() - 1;
  if (j == 0) return domain_min;
  if (j >= last) return domain_max;
  return domain_min +
         (domain_max - domain_min) * static_cast<double>(j) / static_cast<double>(last);
}

// The exporters repeat these operations in the same order (exporters.cpp), so that the header
// returns the same doubles: the input clamped to the domain, the form evaluated, the output clamped
// to the output range (an identity when it is not recorded, ±infinity).
double ScheduleModel::Evaluate(double payload_mass) const {
  if (std::isnan(payload_mass)) return NanOutput();
  const double x = std::min(std::max(payload_mass, domain_min), domain_max);
  return std::min(std::max(Unclamped(x), output_min), output_max);
}

double ScheduleModel::Unclamped(double x) const {
  switch (form) {
    case ScheduleForm::kTs:
      break;
    case ScheduleForm::kAnalytic:
      return law.kappa / (4.0 * std::sqrt(law.thrust_constant * law.gravity *
                                          (law.vehicle_mass + law.payload_share * x)));
    case ScheduleForm::kPoly: {
      const double u = (2.0 * x - domain_min - domain_max) / (domain_max - domain_min);
      double y = coefficients.back();
      for (std::size_t j = coefficients.size() - 1; j-- > 0;) y = y * u + coefficients[j];
      return y;
    }
    case ScheduleForm::kLut: {
      std::size_t j = 0;
      while (j + 2 < coefficients.size() && x > Knot(j + 1)) ++j;
      const double x0 = Knot(j), x1 = Knot(j + 1);
      const double t = (x - x0) / (x1 - x0);
      return coefficients[j] + t * (coefficients[j + 1] - coefficients[j]);
    }
  }
  double weighted = 0.0, total = 0.0;
  for (const TsRule& r : rules) {
    const double w = r.premise.Degree(x);
    weighted += w * (r.slope * x + r.intercept);
    total += w;
  }
  return weighted / total;
}

double ScheduleModel::NanOutput() const {
  return Evaluate(domain_min);
}

Status ScheduleModel::Check() const {
  if (!(std::isfinite(domain_min) && std::isfinite(domain_max) && domain_min < domain_max)) {
    return Status::Invalid(
        fmt::format("domain [{}, {}] is not a finite interval", domain_min, domain_max));
  }
  constexpr double kInf = std::numeric_limits<double>::infinity();
  if (!(output_min == -kInf && output_max == kInf)) {
    if (!std::isfinite(output_min) || !std::isfinite(output_max)) {
      return Status::Invalid(fmt::format(
          "output range [{}, {}] must be finite at both ends (or not recorded: -inf and inf)",
          output_min, output_max));
    }
    if (output_min > output_max) {
      return Status::Invalid(fmt::format(
          "output range [{}, {}] is inverted: its min lies above its max", output_min, output_max));
    }
  }
  if (form != ScheduleForm::kTs) return CheckForm();
  if (!coefficients.empty()) return Status::Invalid("a ts schedule has rules, not coefficients");
  if (rules.size() < 2)
    return Status::Invalid(fmt::format("needs at least 2 rules (has {})", rules.size()));
  using Shape = MembershipFunction::Shape;
  for (std::size_t i = 0; i < rules.size(); ++i) {
    const TsRule& r = rules[i];
    const MembershipFunction& m = r.premise;
    const std::string where = fmt::format("rule {} ({})", i + 1, r.label);
    if (r.label.empty() ||
        !(std::isalpha(static_cast<unsigned char>(r.label[0])) || r.label[0] == '_') ||
        !std::all_of(r.label.begin(), r.label.end(), [](char c) {
          return std::isalnum(static_cast<unsigned char>(c)) || c == '_';
        })) {
      return Status::Invalid(fmt::format("{}: label must match [A-Za-z_][A-Za-z0-9_]*", where));
    }
    if (!std::isfinite(m.a) || !std::isfinite(m.b) || !std::isfinite(m.c) ||
        !std::isfinite(r.slope) || !std::isfinite(r.intercept)) {
      return Status::Invalid(fmt::format("{}: a parameter is not a finite number", where));
    }
    const Shape expected = i == 0
                               ? Shape::kLeftShoulder
                               : (i + 1 == rules.size() ? Shape::kRightShoulder : Shape::kTriangle);
    if (m.shape != expected) {
      return Status::Invalid(fmt::format("{}: must be a {}", where,
                                         expected == Shape::kLeftShoulder    ? "left shoulder"
                                         : expected == Shape::kRightShoulder ? "right shoulder"
                                                                             : "triangle"));
    }
    if (!(m.a <= m.b && m.b <= m.c))
      return Status::Invalid(fmt::format("{}: breakpoints must satisfy a <= b <= c", where));
    if ((m.shape == Shape::kLeftShoulder && !(m.c > m.b)) ||
        (m.shape == Shape::kRightShoulder && !(m.b > m.a)) ||
        (m.shape == Shape::kTriangle && !(m.c > m.a))) {
      return Status::Invalid(fmt::format("{}: has zero width", where));
    }
    if (i > 0 && !(m.b > rules[i - 1].premise.b)) {
      return Status::Invalid(fmt::format("{}: centre must lie above the previous rule's", where));
    }
    // Coverage: between two neighbouring centres, the left one must still fire where the right one
    // starts.
    if (i > 0 && !(m.a < rules[i - 1].premise.c)) {
      return Status::Invalid(
          fmt::format("{}: leaves a gap without a firing rule after rule {}", where, i));
    }
  }
  if (!(rules.front().premise.b <= domain_min) || !(rules.back().premise.b >= domain_max)) {
    return Status::Invalid("the shoulders must cover both ends of the domain");
  }
  // Faithful evaluation: inside the domain the output is a convex combination of the consequents,
  // each linear in mP, so it is finite everywhere when every consequent stays below
  // DBL_MAX / (2 n) in magnitude at both ends of the domain (then no sum can overflow either).
  const double bound =
      std::numeric_limits<double>::max() / (2.0 * static_cast<double>(rules.size()));
  for (std::size_t i = 0; i < rules.size(); ++i) {
    for (const double x : {domain_min, domain_max}) {
      const double y = rules[i].slope * x + rules[i].intercept;
      if (!std::isfinite(y) || std::abs(y) > bound) {
        return Status::Invalid(fmt::format(
            "rule {} ({}): slope * mP + intercept overflows at mP = {} kg; the schedule cannot be "
            "evaluated or exported faithfully",
            i + 1, rules[i].label, x));
      }
    }
  }
  // And checked where it is evaluated: at every breakpoint and on a dense sample of the domain.
  std::vector<double> xs;
  for (const TsRule& r : rules) {
    for (const double v : {r.premise.a, r.premise.b, r.premise.c}) {
      if (v >= domain_min && v <= domain_max) xs.push_back(v);
    }
  }
  constexpr int kSamples = 1024;
  for (int k = 0; k <= kSamples; ++k) {
    xs.push_back(domain_min + (domain_max - domain_min) * k / kSamples);
  }
  for (const double x : xs) {
    if (!std::isfinite(Unclamped(x))) {
      return Status::Invalid(fmt::format("the schedule is not finite at mP = {} kg", x));
    }
  }
  return {};
}

Status ScheduleModel::CheckForm() const {
  const FormSpec spec = Spec();
  if (!rules.empty())
    return Status::Invalid(fmt::format("a {} schedule has no rules", ToString(spec)));
  for (double c : coefficients) {
    if (!std::isfinite(c)) return Status::Invalid("a coefficient is not a finite number");
  }
  switch (form) {
    case ScheduleForm::kTs:
      break;
    case ScheduleForm::kAnalytic: {
      if (!coefficients.empty()) return Status::Invalid("an analytic schedule has no coefficients");
      const AnalyticLaw& l = law;
      if (!std::isfinite(l.kappa) || !(l.kappa > 0.0))
        return Status::Invalid(fmt::format("law.kappa: must be > 0 (got {})", l.kappa));
      if (!std::isfinite(l.thrust_constant) || !(l.thrust_constant > 0.0))
        return Status::Invalid(
            fmt::format("law.thrust_constant: must be > 0 (got {})", l.thrust_constant));
      if (!std::isfinite(l.gravity) || !(l.gravity > 0.0))
        return Status::Invalid(fmt::format("law.gravity: must be > 0 (got {})", l.gravity));
      if (!std::isfinite(l.payload_share) || l.payload_share < 0.0 || l.payload_share > 1.0)
        return Status::Invalid(
            fmt::format("law.payload_share: must lie in [0, 1] (got {})", l.payload_share));
      if (!std::isfinite(l.vehicle_mass) ||
          !(l.vehicle_mass + l.payload_share * std::min(domain_min, domain_max) > 0.0))
        return Status::Invalid(
            fmt::format("law.vehicle_mass: the follower's mass must be > 0 over the domain (got "
                        "{} kg)",
                        l.vehicle_mass));
      break;
    }
    case ScheduleForm::kPoly:
      if (coefficients.empty() || spec.n > kMaxPolyDegree) {
        return Status::Invalid(fmt::format("a polynomial needs 1 to {} coefficients (has {})",
                                           kMaxPolyDegree + 1, coefficients.size()));
      }
      break;
    case ScheduleForm::kLut:
      if (coefficients.size() < 2 || spec.n > kMaxLutKnots) {
        return Status::Invalid(fmt::format("a lookup table needs 2 to {} values (has {})",
                                           kMaxLutKnots, coefficients.size()));
      }
      break;
  }
  constexpr int kSamples = 1024;
  for (int k = 0; k <= kSamples; ++k) {
    const double x = domain_min + (domain_max - domain_min) * k / kSamples;
    const double y = Unclamped(x);
    if (!std::isfinite(y) || std::abs(y) > 1e300) {
      return Status::Invalid(
          fmt::format("the schedule is not finite at {} = {} {}", input_key, x, input_unit));
    }
  }
  return {};
}

Status ScheduleSet::Check() const {
  if (gains.empty()) return Status::Invalid("a schedule set needs at least one gain");
  const ScheduleModel& first = gains.front();
  for (std::size_t i = 0; i < gains.size(); ++i) {
    const ScheduleModel& g = gains[i];
    const std::string where = gains.size() == 1 ? "" : fmt::format("outputs[{}]: ", i);
    if (Status p = g.Check(); !p.ok()) return Status::Invalid(where + p.message());
    if (g.input_key != first.input_key || g.input_unit != first.input_unit ||
        g.domain_min != first.domain_min || g.domain_max != first.domain_max) {
      return Status::Invalid(where + "every gain must share the first's input and domain");
    }
    for (std::size_t j = 0; j < i; ++j) {
      if (gains[j].output_key == g.output_key) {
        return Status::Invalid(fmt::format("{}the gain {} repeats", where, g.output_key));
      }
    }
  }
  return {};
}

}  // namespace tandemtune
