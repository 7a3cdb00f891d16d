#include "tandemtune/ts_model.hpp"

#include <fmt/format.h>

#include <algorithm>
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

double TsModel::Evaluate(double payload_mass) const {
  if (std::isnan(payload_mass)) return NanOutput();
  const double x = std::min(std::max(payload_mass, domain_min), domain_max);
  double weighted = 0.0, total = 0.0;
  for (const TsRule& r : rules) {
    const double w = r.premise.Degree(x);
    weighted += w * (r.slope * x + r.intercept);
    total += w;
  }
  return weighted / total;
}

double TsModel::NanOutput() const {
  return Evaluate(domain_max);
}

std::string TsModel::Check() const {
  if (!(std::isfinite(domain_min) && std::isfinite(domain_max) && domain_min < domain_max)) {
    return fmt::format("domain [{}, {}] is not a finite interval", domain_min, domain_max);
  }
  if (rules.size() < 2) return fmt::format("needs at least 2 rules (has {})", rules.size());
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
      return fmt::format("{}: label must match [A-Za-z_][A-Za-z0-9_]*", where);
    }
    if (!std::isfinite(m.a) || !std::isfinite(m.b) || !std::isfinite(m.c) ||
        !std::isfinite(r.slope) || !std::isfinite(r.intercept)) {
      return fmt::format("{}: a parameter is not a finite number", where);
    }
    const Shape expected = i == 0
                               ? Shape::kLeftShoulder
                               : (i + 1 == rules.size() ? Shape::kRightShoulder : Shape::kTriangle);
    if (m.shape != expected) {
      return fmt::format("{}: must be a {}", where,
                         expected == Shape::kLeftShoulder    ? "left shoulder"
                         : expected == Shape::kRightShoulder ? "right shoulder"
                                                             : "triangle");
    }
    if (!(m.a <= m.b && m.b <= m.c))
      return fmt::format("{}: breakpoints must satisfy a <= b <= c", where);
    if ((m.shape == Shape::kLeftShoulder && !(m.c > m.b)) ||
        (m.shape == Shape::kRightShoulder && !(m.b > m.a)) ||
        (m.shape == Shape::kTriangle && !(m.c > m.a))) {
      return fmt::format("{}: has zero width", where);
    }
    if (i > 0 && !(m.b > rules[i - 1].premise.b)) {
      return fmt::format("{}: centre must lie above the previous rule's", where);
    }
    // Coverage: between two neighbouring centres, the left one must still fire where the right one
    // starts.
    if (i > 0 && !(m.a < rules[i - 1].premise.c)) {
      return fmt::format("{}: leaves a gap without a firing rule after rule {}", where, i);
    }
  }
  if (!(rules.front().premise.b <= domain_min) || !(rules.back().premise.b >= domain_max)) {
    return "the shoulders must cover both ends of the domain";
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
        return fmt::format(
            "rule {} ({}): slope * mP + intercept overflows at mP = {} kg; the schedule cannot be "
            "evaluated or exported faithfully",
            i + 1, rules[i].label, x);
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
    if (!std::isfinite(Evaluate(x))) {
      return fmt::format("the schedule is not finite at mP = {} kg", x);
    }
  }
  return {};
}

}  // namespace tandemtune
