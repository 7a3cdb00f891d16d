// The three exporters of a TS gain schedule (issue 4, SPEC §6). Every number is printed with
// "{:.17g}", so it reads back to the same double; nothing depends on the time, the locale or an
// address, so the same model always gives the same bytes. The model is expected to pass
// TsModel::Check() (the fitter and the model reader only produce such models).
#include "tandemtune/exporters.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <iterator>
#include <limits>
#include <string>
#include <utility>
#include <vector>

namespace tandemtune {
namespace {

using Shape = MembershipFunction::Shape;

constexpr const char* kEngineName = "tandemtune_schedule";
constexpr const char* kInputName = "payload_mass";
constexpr const char* kOutputName = "pz_opt";

// Appends fmt-formatted text to `out`.
template <typename... Args>
void Put(std::string& out, fmt::format_string<Args...> format, Args&&... args) {
  fmt::format_to(std::back_inserter(out), format, std::forward<Args>(args)...);
}

std::string Number(double v) {
  return fmt::format("{:.17g}", v);
}

// A C++ double literal: "{:.17g}" plus ".0" when it reads as an integer, so that "-0" keeps its
// sign and no literal is an int.
std::string CppLiteral(double v) {
  std::string s = Number(v);
  if (s.find_first_of(".eEn") == std::string::npos) s += ".0";
  return s;
}

// Text safe inside a // comment of a C++11 header: no control characters (a newline would end the
// comment), no backslash (a trailing one continues the comment on the next line) and no "??"
// (trigraphs are on in ISO C++11, and -Wtrigraphs -Werror rejects them).
std::string CommentText(const std::string& text) {
  std::string out;
  for (char c : text) {
    const auto u = static_cast<unsigned char>(c);
    if (u < 0x20 || u == 0x7f) c = ' ';
    if (c == '\\') c = '/';
    if (c == '?' && !out.empty() && out.back() == '?') out += ' ';
    out += c;
  }
  return out;
}

// The term names used in the .fis and .fll files: the rule labels, except that a label fuzzylite
// would read as part of a rule (if, is, then, and, or, with, a hedge, a variable's name) or that
// repeats an earlier one gets '_' appended until it is neither. fuzzylite turns the .fis rules
// into "if payload_mass is <name> then pz_opt is <name>", so this matters for both formats.
std::vector<std::string> TermNames(const TsModel& model) {
  static const std::vector<std::string> kReserved = {
      "if",  "is",     "then",     "and",  "or",        "with",     "any",
      "not", "seldom", "somewhat", "very", "extremely", kInputName, kOutputName};
  std::vector<std::string> names;
  for (std::size_t i = 0; i < model.rules.size(); ++i) {
    std::string name =
        model.rules[i].label.empty() ? fmt::format("R{}", i + 1) : model.rules[i].label;
    while (std::find(kReserved.begin(), kReserved.end(), name) != kReserved.end() ||
           std::find(names.begin(), names.end(), name) != names.end()) {
      name += '_';
    }
    names.push_back(name);
  }
  return names;
}

// The parameters of a premise as a fuzzylite/MATLAB trapezoid or triangle. A shoulder becomes a
// trapezoid whose extra side lies wholly outside the domain, one width w beyond the shoulder's
// flat end, so that inside the domain it equals the shoulder (and fuzzylite computes the sloped
// side with the same subtraction and division as MembershipFunction::Degree).
struct FuzzyTerm {
  bool trapezoid = false;
  std::vector<double> vertices;
};

FuzzyTerm ToFuzzyTerm(const MembershipFunction& m) {
  switch (m.shape) {
    case Shape::kLeftShoulder: {
      const double w = m.c - m.b;
      return {true, {m.b - 2.0 * w, m.b - w, m.b, m.c}};
    }
    case Shape::kRightShoulder: {
      const double w = m.b - m.a;
      return {true, {m.a, m.b, m.b + w, m.b + 2.0 * w}};
    }
    case Shape::kTriangle:
      break;
  }
  return {false, {m.a, m.b, m.c}};
}

std::string Joined(const std::vector<double>& values) {
  std::string out;
  for (std::size_t i = 0; i < values.size(); ++i) {
    if (i > 0) out += ' ';
    out += Number(values[i]);
  }
  return out;
}

// The output range written into the .fis and .fll files: the smallest and the largest value the
// schedule takes over the domain. The breakpoints inside the domain cut it into pieces on which
// every weight is linear in mP; on a piece [x0, x1], with mP = x0 + t (x1 - x0) and t in [0, 1],
// w_i = p_i + q_i t and y_i = u_i + v_i t, so the output is N(t) / D(t) with N = A t^2 + B t + C
// and D = E t + F, and its derivative vanishes where A E t^2 + 2 A F t + (B F - C E) = 0. The
// range is the extremes of TsModel::Evaluate at the ends of the pieces and at those roots; it is
// widened only when the schedule is constant, so that lo < hi.
struct OutputRange {
  double lo, hi;
};

OutputRange ComputeOutputRange(const TsModel& model) {
  std::vector<double> cuts = {model.domain_min, model.domain_max};
  for (const TsRule& r : model.rules) {
    for (const double v : {r.premise.a, r.premise.b, r.premise.c}) {
      if (v > model.domain_min && v < model.domain_max) cuts.push_back(v);
    }
  }
  std::sort(cuts.begin(), cuts.end());
  cuts.erase(std::unique(cuts.begin(), cuts.end()), cuts.end());

  double lo = std::numeric_limits<double>::infinity();
  double hi = -lo;
  const auto consider = [&](double x) {
    const double y = model.Evaluate(x);
    lo = std::min(lo, y);
    hi = std::max(hi, y);
  };
  for (std::size_t k = 0; k + 1 < cuts.size(); ++k) {
    const double x0 = cuts[k], x1 = cuts[k + 1];
    consider(x0);
    double a = 0.0, b = 0.0, c = 0.0, e = 0.0, f = 0.0;
    for (const TsRule& r : model.rules) {
      const double p = r.premise.Degree(x0), q = r.premise.Degree(x1) - p;
      const double u = r.slope * x0 + r.intercept, v = r.slope * x1 + r.intercept - u;
      a += q * v;
      b += p * v + q * u;
      c += p * u;
      e += q;
      f += p;
    }
    const double c2 = a * e, c1 = 2.0 * a * f, c0 = b * f - c * e;
    std::vector<double> roots;
    if (c2 == 0.0) {
      if (c1 != 0.0) roots.push_back(-c0 / c1);
    } else if (const double disc = c1 * c1 - 4.0 * c2 * c0; disc >= 0.0) {
      const double h = -0.5 * (c1 + std::copysign(std::sqrt(disc), c1));
      roots.push_back(h / c2);
      if (h != 0.0) roots.push_back(c0 / h);
    }
    for (const double t : roots) {
      if (t > 0.0 && t < 1.0) consider(x0 + t * (x1 - x0));
    }
  }
  consider(cuts.back());
  return {lo, hi};  // lo == hi for a constant schedule; both tools accept that range
}

std::string ShapeName(Shape shape) {
  switch (shape) {
    case Shape::kLeftShoulder:
      return "left shoulder: 1 for mP <= b, falling linearly to 0 at c";
    case Shape::kRightShoulder:
      return "right shoulder: 0 at a, rising linearly to 1 at b, 1 for mP >= b";
    case Shape::kTriangle:
      break;
  }
  return "triangle: 0 at a, rising to 1 at b, falling to 0 at c";
}

}  // namespace

// The header writes the rules out one after the other, with one named scalar constant per
// parameter, rather than looping over constexpr arrays: an inline function that indexes an array
// with internal linkage odr-uses it, which is an ODR violation once two translation units include
// the header; reading a scalar constant's value is not an odr-use. The comparisons, subtractions,
// divisions and sums are those of MembershipFunction::Degree and TsModel::Evaluate, in the same
// order, so the header returns the same doubles.
std::string ExportCppHeader(const TsModel& model) {
  const std::size_t n = model.rules.size();
  std::string out;
  const std::string lo = Number(model.domain_min), hi = Number(model.domain_max);
  const TsFitReport& fit = model.fit;

  Put(out,
      "// P_Z,opt gain schedule: a first-order Takagi-Sugeno model generated by tandemtune.\n");
  Put(out, "// Generated file: regenerate it from the model rather than edit it.\n");
  Put(out, "//\n");
  Put(out, "//   double tandemtune::generated::pz_opt(double payload_mass_kg) noexcept\n");
  Put(out, "//\n");
  Put(out,
      "// Input:  the payload mass mP [kg], domain [{}, {}]. A mass outside the domain is clamped "
      "to\n",
      lo, hi);
  Put(out,
      "//         it: below {} (and -inf) gives pz_opt({}), above {} (and +inf) gives "
      "pz_opt({}).\n",
      lo, lo, hi, hi);
  Put(out, "// Output: the follower's vertical gain P_Z,opt [rpm/N].\n");
  Put(out, "// NaN:    a NaN mass returns {} [rpm/N], the output at the domain's upper end\n",
      Number(model.NanOutput()));
  Put(out,
      "//         (the heaviest payload, the gentlest gain). NaN is detected with x != x: do "
      "not\n");
  Put(out, "//         compile with -ffast-math.\n");
  Put(out,
      "// Rules:  {}, one input; triangular membership functions with shoulders at both ends,\n",
      n);
  Put(out,
      "//         consequents y_i = slope_i * mP + intercept_i, output sum(w_i y_i) / sum(w_i).\n");
  if (fit.points > 0) {
    Put(out, "// Fit:    RMSE {} [rpm/N], leave-one-out RMSE {} [rpm/N], max |error| {} [rpm/N]\n",
        Number(fit.rmse), Number(fit.loo_rmse), Number(fit.max_abs_error));
    Put(out, "//         over {} points; membership functions: {}.\n", fit.points,
        fit.membership.empty() ? std::string("(not recorded)") : CommentText(fit.membership));
  } else {
    Put(out, "// Fit:    none recorded (the rules were not fitted by tandemtune).\n");
  }
  Put(out, "// Source: {}\n",
      fit.source.empty() ? std::string("(not recorded)") : CommentText(fit.source));
  Put(out, "//\n");
  Put(out, "// Self-contained C++11: no includes, no heap, no exceptions, constexpr parameters.\n");
  Put(out, "#ifndef TANDEMTUNE_GENERATED_PZ_OPT_HPP_\n");
  Put(out, "#define TANDEMTUNE_GENERATED_PZ_OPT_HPP_\n\n");
  Put(out, "namespace tandemtune {{\nnamespace generated {{\nnamespace detail {{\n\n");
  Put(out, "constexpr double kDomainMin = {};  // [kg]\n", CppLiteral(model.domain_min));
  Put(out, "constexpr double kDomainMax = {};  // [kg]\n", CppLiteral(model.domain_max));
  Put(out, "constexpr double kNanOutput = {};  // [rpm/N]\n", CppLiteral(model.NanOutput()));

  bool used[3] = {false, false, false};
  for (std::size_t i = 0; i < n; ++i) {
    const TsRule& r = model.rules[i];
    const MembershipFunction& m = r.premise;
    used[static_cast<int>(m.shape)] = true;
    Put(out, "\n// Rule {} ({}), {}.\n", i + 1, CommentText(r.label), ShapeName(m.shape));
    Put(out, "// P_Z = slope * mP + intercept [rpm/N per kg, rpm/N].\n");
    if (m.shape != Shape::kLeftShoulder)
      Put(out, "constexpr double kRule{}A = {};\n", i + 1, CppLiteral(m.a));
    Put(out, "constexpr double kRule{}B = {};\n", i + 1, CppLiteral(m.b));
    if (m.shape != Shape::kRightShoulder)
      Put(out, "constexpr double kRule{}C = {};\n", i + 1, CppLiteral(m.c));
    Put(out, "constexpr double kRule{}Slope = {};\n", i + 1, CppLiteral(r.slope));
    Put(out, "constexpr double kRule{}Intercept = {};\n", i + 1, CppLiteral(r.intercept));
  }

  Put(out,
      "\n// Degrees of membership in [0, 1]; each division happens only strictly inside a side.\n");
  if (used[static_cast<int>(Shape::kLeftShoulder)]) {
    Put(out, "inline double LeftShoulder(double x, double b, double c) noexcept {{\n");
    Put(out, "  if (x <= b) return 1.0;\n");
    Put(out, "  if (x >= c) return 0.0;\n");
    Put(out, "  return (c - x) / (c - b);\n");
    Put(out, "}}\n\n");
  }
  if (used[static_cast<int>(Shape::kTriangle)]) {
    Put(out, "inline double Triangle(double x, double a, double b, double c) noexcept {{\n");
    Put(out, "  if (x < a || x > c) return 0.0;\n");
    Put(out, "  if (x < b) return (x - a) / (b - a);\n");
    Put(out, "  if (x > b) return (c - x) / (c - b);\n");
    Put(out, "  return 1.0;\n");
    Put(out, "}}\n\n");
  }
  if (used[static_cast<int>(Shape::kRightShoulder)]) {
    Put(out, "inline double RightShoulder(double x, double a, double b) noexcept {{\n");
    Put(out, "  if (x >= b) return 1.0;\n");
    Put(out, "  if (x <= a) return 0.0;\n");
    Put(out, "  return (x - a) / (b - a);\n");
    Put(out, "}}\n\n");
  }
  Put(out, "}}  // namespace detail\n\n");

  Put(out, "// P_Z,opt(mP) [rpm/N] for the payload mass mP [kg]; see the top of this file.\n");
  Put(out, "inline double pz_opt(double payload_mass_kg) noexcept {{\n");
  Put(out, "  if (payload_mass_kg != payload_mass_kg) return detail::kNanOutput;  // NaN\n");
  Put(out, "  const double lower =\n");
  Put(out, "      payload_mass_kg < detail::kDomainMin ? detail::kDomainMin : payload_mass_kg;\n");
  Put(out, "  const double x = detail::kDomainMax < lower ? detail::kDomainMax : lower;\n");
  Put(out, "  double weighted = 0.0;\n");
  Put(out, "  double total = 0.0;\n");
  Put(out, "  double w = 0.0;\n");
  for (std::size_t i = 0; i < n; ++i) {
    const std::size_t k = i + 1;
    switch (model.rules[i].premise.shape) {
      case Shape::kLeftShoulder:
        Put(out, "  w = detail::LeftShoulder(x, detail::kRule{0}B, detail::kRule{0}C);\n", k);
        break;
      case Shape::kTriangle:
        Put(out,
            "  w = detail::Triangle(x, detail::kRule{0}A, detail::kRule{0}B, detail::kRule{0}C);\n",
            k);
        break;
      case Shape::kRightShoulder:
        Put(out, "  w = detail::RightShoulder(x, detail::kRule{0}A, detail::kRule{0}B);\n", k);
        break;
    }
    Put(out, "  weighted += w * (detail::kRule{0}Slope * x + detail::kRule{0}Intercept);\n", k);
    Put(out, "  total += w;\n");
  }
  Put(out, "  return weighted / total;\n");
  Put(out, "}}\n\n");
  Put(out, "}}  // namespace generated\n}}  // namespace tandemtune\n\n");
  Put(out, "#endif  // TANDEMTUNE_GENERATED_PZ_OPT_HPP_\n");
  return out;
}

std::string ExportFis(const TsModel& model) {
  const std::size_t n = model.rules.size();
  const std::vector<std::string> names = TermNames(model);
  const OutputRange range = ComputeOutputRange(model);
  std::string out;
  Put(out, "[System]\n");
  Put(out, "Name='{}'\n", kEngineName);
  Put(out, "Type='sugeno'\n");
  Put(out, "Version=2.0\n");
  Put(out, "NumInputs=1\n");
  Put(out, "NumOutputs=1\n");
  Put(out, "NumRules={}\n", n);
  Put(out, "AndMethod='prod'\n");
  Put(out, "OrMethod='probor'\n");
  Put(out, "ImpMethod='prod'\n");
  Put(out, "AggMethod='sum'\n");
  Put(out, "DefuzzMethod='wtaver'\n");
  Put(out, "\n[Input1]\n");
  Put(out, "Name='{}'\n", kInputName);
  Put(out, "Range=[{} {}]\n", Number(model.domain_min), Number(model.domain_max));
  Put(out, "NumMFs={}\n", n);
  for (std::size_t i = 0; i < n; ++i) {
    const FuzzyTerm t = ToFuzzyTerm(model.rules[i].premise);
    Put(out, "MF{}='{}':'{}',[{}]\n", i + 1, names[i], t.trapezoid ? "trapmf" : "trimf",
        Joined(t.vertices));
  }
  Put(out, "\n[Output1]\n");
  Put(out, "Name='{}'\n", kOutputName);
  Put(out, "Range=[{} {}]\n", Number(range.lo), Number(range.hi));
  Put(out, "NumMFs={}\n", n);
  for (std::size_t i = 0; i < n; ++i) {
    Put(out, "MF{}='{}':'linear',[{}]\n", i + 1, names[i],
        Joined({model.rules[i].slope, model.rules[i].intercept}));
  }
  Put(out, "\n[Rules]\n");
  for (std::size_t i = 0; i < n; ++i) Put(out, "{0}, {0} (1) : 1\n", i + 1);
  return out;
}

std::string ExportFll(const TsModel& model) {
  const std::size_t n = model.rules.size();
  const std::vector<std::string> names = TermNames(model);
  const OutputRange range = ComputeOutputRange(model);
  std::string out;
  // No '#' anywhere: it starts a comment in FLL.
  Put(out, "Engine: {}\n", kEngineName);
  Put(out,
      "description: P_Z,opt gain schedule, a first-order Takagi-Sugeno model generated by "
      "tandemtune ({} rules)\n",
      n);
  Put(out, "InputVariable: {}\n", kInputName);
  Put(out, "  description: payload mass mP [kg]\n");
  Put(out, "  enabled: true\n");
  Put(out, "  range: {} {}\n", Number(model.domain_min), Number(model.domain_max));
  Put(out, "  lock-range: false\n");
  for (std::size_t i = 0; i < n; ++i) {
    const FuzzyTerm t = ToFuzzyTerm(model.rules[i].premise);
    Put(out, "  term: {} {} {}\n", names[i], t.trapezoid ? "Trapezoid" : "Triangle",
        Joined(t.vertices));
  }
  Put(out, "OutputVariable: {}\n", kOutputName);
  Put(out, "  description: follower vertical gain P_Z,opt [rpm/N]\n");
  Put(out, "  enabled: true\n");
  Put(out, "  range: {} {}\n", Number(range.lo), Number(range.hi));
  Put(out, "  lock-range: false\n");
  Put(out, "  aggregation: none\n");
  Put(out, "  defuzzifier: WeightedAverage TakagiSugeno\n");
  // Used by fuzzylite when no rule fires, which cannot happen inside the domain; the same value as
  // the header's answer to a NaN mass, so that no file carries a non-number.
  Put(out, "  default: {}\n", Number(model.NanOutput()));
  Put(out, "  lock-previous: false\n");
  for (std::size_t i = 0; i < n; ++i) {
    Put(out, "  term: {} Linear {}\n", names[i],
        Joined({model.rules[i].slope, model.rules[i].intercept}));
  }
  Put(out, "RuleBlock: rules\n");
  Put(out, "  enabled: true\n");
  Put(out, "  conjunction: none\n");
  Put(out, "  disjunction: none\n");
  Put(out, "  implication: none\n");
  Put(out, "  activation: General\n");
  for (std::size_t i = 0; i < n; ++i) {
    Put(out, "  rule: if {} is {} then {} is {}\n", kInputName, names[i], kOutputName, names[i]);
  }
  return out;
}

}  // namespace tandemtune
