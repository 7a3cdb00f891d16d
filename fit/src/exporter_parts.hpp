// What the three exporters share (exporters.cpp, export_cpp.cpp, export_fis.cpp, export_fll.cpp):
// the variables' names, the numbers' text, the provenance lines, the rules every form is written
// as in the fuzzy formats, and the form's words. Internal to the fit library.
#pragma once

#include <fmt/format.h>

#include <algorithm>
#include <cctype>
#include <charconv>
#include <cmath>
#include <iterator>
#include <limits>
#include <string>
#include <utility>
#include <vector>

#include "tandemtune/core/scenario_schema.hpp"
#include "tandemtune/core/text.hpp"
#include "tandemtune/fit/exporters.hpp"

namespace tandemtune::exporter_detail {

using Shape = MembershipFunction::Shape;

// The variables of the .fis and .fll files: "payload_mass" and "pz_opt" for the article's
// schedule, "<input key with '_' for '.'>" and "<short name>_opt" for any other.
inline std::string InputName(const ScheduleModel& model) {
  std::string name;
  for (char c : model.input_key) name += std::isalnum(static_cast<unsigned char>(c)) ? c : '_';
  if (name.empty() || std::isdigit(static_cast<unsigned char>(name[0]))) name = "x_" + name;
  return name;
}
inline std::string OutputName(const ScheduleModel& model) {
  std::string name;
  for (char c : ShortName(model.output_key)) {
    name += std::isalnum(static_cast<unsigned char>(c)) ? c : '_';
  }
  if (name.empty() || std::isdigit(static_cast<unsigned char>(name[0]))) name = "y_" + name;
  return name + "_opt";
}

// Appends fmt-formatted text to `out`.
template <typename... Args>
void Put(std::string& out, fmt::format_string<Args...> format, Args&&... args) {
  fmt::format_to(std::back_inserter(out), format, std::forward<Args>(args)...);
}

inline std::string Number(double v) {
  return fmt::format("{:.17g}", v);
}

// Text safe inside a // comment of a C++11 header: no control characters (a newline would end the
// comment), no backslash (a trailing one continues the comment on the next line) and no "??"
// (trigraphs are on in ISO C++11, and -Wtrigraphs -Werror rejects them).
inline std::string CommentText(const std::string& text) {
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

// A unit as part of an identifier: "kg" → "kg", "rpm/N" → "rpm_per_N", "N*s/m" → "N_s_per_m".
inline std::string UnitIdentifier(const std::string& unit) {
  std::string out;
  for (char c : unit) {
    if (c == '/') {
      out += "_per_";
    } else if (std::isalnum(static_cast<unsigned char>(c))) {
      out += c;
    } else if (!out.empty() && out.back() != '_') {
      out += '_';
    }
  }
  while (!out.empty() && out.back() == '_') out.pop_back();
  return out;
}

// The generated function's argument: the input's key and unit, "payload.mass" [kg] →
// "payload_mass_kg".
inline std::string ArgumentName(const ScheduleModel& model) {
  std::string name = InputName(model);
  const std::string unit = UnitIdentifier(model.input_unit);
  if (!unit.empty() && unit != "_") name += "_" + unit;
  return name;
}

// Where the model came from, as comment lines (without the comment marker) for every exporter.
inline std::vector<std::string> ProvenanceLines(const ScheduleModel& model) {
  const TsProvenance& p = model.provenance;
  const auto text = [](const std::string& v) {
    return v.empty() ? std::string("(not recorded)") : CommentText(v);
  };
  std::vector<std::string> lines;
  lines.push_back(fmt::format("Provenance: fitted by tandemtune {} to the table {} (hash {})",
                              text(p.tool_version), text(p.table_file), text(p.table_hash)));
  if (p.scenario_hash.empty()) {
    // Front-end neutral: the files are the same whichever front end wrote them.
    lines.push_back("            for a scenario not recorded (fit was given no scenario)");
  } else {
    lines.push_back(fmt::format("            for the scenario {} (hash {}), tuning metric {}",
                                text(p.scenario_file), text(p.scenario_hash), text(p.metric)));
  }
  // The grip exists only in the physical coupling.
  const std::string grip = p.grip.empty() ? std::string() : ", grip " + CommentText(p.grip);
  lines.push_back(fmt::format("            tuned on: coupling {}{}, follower law {}, objective {}",
                              text(p.coupling), grip, text(p.law), text(p.objective)));
  lines.push_back(fmt::format("            acceptance: {}", p.acceptance.empty()
                                                                ? std::string("not validated")
                                                                : CommentText(p.acceptance)));
  return lines;
}

// Whether the model records its output range (else ±infinity; ScheduleModel::Check allows no
// half-recorded range).
inline bool RecordsOutputRange(const ScheduleModel& m) {
  return std::isfinite(m.output_min) && std::isfinite(m.output_max);
}

// Why a NaN input returns what it returns, for the files' comments (docs/fit.md, the NaN policy),
// as two lines, the second "" when one suffices.
inline std::pair<std::string, std::string> NanReason(const ScheduleModel& m,
                                                     const ExportOptions& options) {
  for (const auto& [key, value] : options.nan_output) {
    if (key == m.output_key) return {"the value the export was given for it", ""};
  }
  return {"the output at the domain's lower end,",
          m.input_key == "payload.mass"
              ? std::string("the gain the schedule gives the lightest payload it was fitted to")
              : fmt::format("the gain the schedule gives the smallest {} it was fitted to",
                            CommentText(m.input_key))};
}

// The parameters of a premise as a fuzzylite/MATLAB trapezoid or triangle. A shoulder becomes a
// trapezoid whose extra side lies wholly outside the domain, one width w beyond the shoulder's
// flat end, so that inside the domain it equals the shoulder (and fuzzylite computes the sloped
// side with the same subtraction and division as MembershipFunction::Degree).
struct FuzzyTerm {
  bool trapezoid = false;
  std::vector<double> vertices;
};

inline FuzzyTerm ToFuzzyTerm(const MembershipFunction& m) {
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

inline std::string Joined(const std::vector<double>& values) {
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
// range is the extremes of ScheduleModel::Evaluate at the ends of the pieces and at those roots; it
// is widened only when the schedule is constant, so that lo < hi.
struct OutputRange {
  double lo, hi;
};

inline OutputRange ComputeOutputRange(const ScheduleModel& model,
                                      const std::vector<TsRule>& rules) {
  std::vector<double> cuts = {model.domain_min, model.domain_max};
  for (const TsRule& r : rules) {
    for (const double v : {r.premise.a, r.premise.b, r.premise.c}) {
      if (v > model.domain_min && v < model.domain_max) cuts.push_back(v);
    }
  }
  std::sort(cuts.begin(), cuts.end());
  cuts.erase(std::unique(cuts.begin(), cuts.end()), cuts.end());

  double lo = std::numeric_limits<double>::infinity();
  double hi = -lo;
  const auto consider = [&](double x) {
    const double y = model.Evaluate(x);  // the TS equivalent evaluates to the same within 1e-13
    lo = std::min(lo, y);
    hi = std::max(hi, y);
  };
  for (std::size_t k = 0; k + 1 < cuts.size(); ++k) {
    const double x0 = cuts[k], x1 = cuts[k + 1];
    consider(x0);
    double a = 0.0, b = 0.0, c = 0.0, e = 0.0, f = 0.0;
    for (const TsRule& r : rules) {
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
  if (rules.empty()) {  // a Function term: the extremes of a dense sample, for the file's range
    constexpr int kSamples = 1024;
    for (int k = 1; k < kSamples; ++k) {
      consider(model.domain_min + (model.domain_max - model.domain_min) * k / kSamples);
    }
  }
  return {lo, hi};  // lo == hi for a constant schedule; both tools accept that range
}

// The output range the .fis and .fll files carry: the table's gain range when the model records
// it (the .fll locks its output to it, as the header clamps), else the schedule's own extremes.
inline OutputRange FileOutputRange(const ScheduleModel& model, const std::vector<TsRule>& rules) {
  if (RecordsOutputRange(model)) return {model.output_min, model.output_max};
  return ComputeOutputRange(model, rules);
}

inline std::string ShapeName(Shape shape) {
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

// The rules a .fis or .fll file carries for one gain: the TS model's own; for a lookup table, one
// rule per knot with a constant consequent (triangles whose feet are the neighbouring knots, so the
// weighted average is the linear interpolation); for a polynomial of degree at most 2, two rules
// with shoulders at the domain's ends whose linear consequents make the weighted average that
// polynomial exactly: with w = (1 ∓ u)/2 and consequents p ∓ ... below,
//   ((1 − u)(p1 + q1 u) + (1 + u)(p2 + q2 u)) / 2 = c0 + c1 u + c2 u²
// for p1 = c0 − c1, p2 = c0 + c1, q1 = −c2, q2 = c2. The analytic law and higher polynomials have
// no such rules: the .fll writes them as a fuzzylite Function, the .fis cannot carry them.
struct FuzzyGain {
  const ScheduleModel* model = nullptr;
  std::string output;         ///< the output variable's name
  std::vector<TsRule> rules;  ///< the TS rules; empty when `function` is used
  std::string function;       ///< a fuzzylite Function of the input variable
};

inline std::vector<TsRule> EquivalentRules(const ScheduleModel& m) {
  const double lo = m.domain_min, hi = m.domain_max;
  switch (m.form) {
    case ScheduleForm::kTs:
      return m.rules;
    case ScheduleForm::kLut: {
      std::vector<TsRule> rules;
      const std::size_t n = m.coefficients.size();
      for (std::size_t j = 0; j < n; ++j) {
        TsRule r;
        r.label = fmt::format("K{}", j + 1);
        const double b = m.Knot(j);
        if (j == 0) {
          r.premise = {Shape::kLeftShoulder, b, b, m.Knot(1)};
        } else if (j + 1 == n) {
          r.premise = {Shape::kRightShoulder, m.Knot(j - 1), b, b};
        } else {
          r.premise = {Shape::kTriangle, m.Knot(j - 1), b, m.Knot(j + 1)};
        }
        r.intercept = m.coefficients[j];
        rules.push_back(r);
      }
      return rules;
    }
    case ScheduleForm::kPoly: {
      if (m.coefficients.size() > 3) return {};
      const double c0 = m.coefficients[0];
      const double c1 = m.coefficients.size() > 1 ? m.coefficients[1] : 0.0;
      const double c2 = m.coefficients.size() > 2 ? m.coefficients[2] : 0.0;
      // Consequent p + q u in the input x: u = (2x − lo − hi)/(hi − lo).
      const auto rule = [&](const char* label, MembershipFunction premise, double p, double q) {
        return TsRule{label, premise, 2.0 * q / (hi - lo), p - q * (lo + hi) / (hi - lo)};
      };
      return {rule("Low", {Shape::kLeftShoulder, lo, lo, hi}, c0 - c1, -c2),
              rule("High", {Shape::kRightShoulder, lo, hi, hi}, c0 + c1, c2)};
    }
    case ScheduleForm::kAnalytic:
      break;
  }
  return {};
}

// A number for a fuzzylite Function, whose parser knows neither exponents nor a unary minus: fixed
// notation with 17 significant digits (which reads back to the same double), a negative one as
// (0.0 - |v|), exact.
inline std::string FunctionNumber(double v) {
  const double a = std::abs(v);
  const int exponent = a == 0.0 ? 0 : static_cast<int>(std::floor(std::log10(a)));
  const std::string text = fmt::format("{:.{}f}", a, std::max(1, 16 - exponent));
  return v < 0.0 ? "(0.0 - " + text + ")" : text;
}

// The schedule as a fuzzylite Function of the input variable `x`, the operations of
// ScheduleModel::Evaluate in the same order.
inline std::string FunctionOf(const ScheduleModel& m, const std::string& x) {
  if (m.form == ScheduleForm::kAnalytic) {
    const AnalyticLaw& l = m.law;
    return fmt::format("{} / (4.0 * sqrt({} * {} * ({} + {} * {})))", FunctionNumber(l.kappa),
                       FunctionNumber(l.thrust_constant), FunctionNumber(l.gravity),
                       FunctionNumber(l.vehicle_mass), FunctionNumber(l.payload_share), x);
  }
  const std::string u = fmt::format("((2.0 * {} - {} - {}) / ({} - {}))", x,
                                    FunctionNumber(m.domain_min), FunctionNumber(m.domain_max),
                                    FunctionNumber(m.domain_max), FunctionNumber(m.domain_min));
  std::string y = FunctionNumber(m.coefficients.back());
  for (std::size_t j = m.coefficients.size() - 1; j-- > 0;) {
    y = fmt::format("({} * {} + {})", y, u, FunctionNumber(m.coefficients[j]));
  }
  return y;
}

inline std::vector<FuzzyGain> FuzzyGains(const ScheduleSet& set) {
  std::vector<FuzzyGain> gains;
  std::vector<std::string> used = {InputName(set.gains.front())};
  for (const ScheduleModel& m : set.gains) {
    FuzzyGain g;
    g.model = &m;
    g.output = OutputName(m);
    while (std::find(used.begin(), used.end(), g.output) != used.end()) g.output += '_';
    used.push_back(g.output);
    g.rules = EquivalentRules(m);
    if (g.rules.empty()) g.function = FunctionOf(m, InputName(m));
    gains.push_back(std::move(g));
  }
  return gains;
}

// The term names used in the .fis and .fll files, one per rule of every gain in order (a Function
// gain's one rule takes its form's name): the rule labels, except that a label fuzzylite would read
// as part of a rule (if, is, then, and, or, with, a hedge, a variable's name) or that repeats an
// earlier one gets '_' appended until it is neither. fuzzylite turns the .fis rules into "if
// payload_mass is <name> then pz_opt is <name>", so this matters for both formats.
inline std::vector<std::vector<std::string>> TermNames(const std::vector<FuzzyGain>& gains) {
  std::vector<std::string> reserved = {"if",  "is",  "then",   "and",      "or",   "with",
                                       "any", "not", "seldom", "somewhat", "very", "extremely"};
  reserved.push_back(InputName(*gains.front().model));
  for (const FuzzyGain& g : gains) reserved.push_back(g.output);
  std::vector<std::string> all;
  std::vector<std::vector<std::string>> names;
  for (const FuzzyGain& g : gains) {
    std::vector<std::string> labels;
    for (std::size_t i = 0; i < g.rules.size(); ++i) {
      labels.push_back(g.rules[i].label.empty() ? fmt::format("R{}", i + 1) : g.rules[i].label);
    }
    if (g.rules.empty())
      labels.push_back(g.model->form == ScheduleForm::kAnalytic ? "law" : "poly");
    std::vector<std::string> mine;
    for (std::string name : labels) {
      while (std::find(reserved.begin(), reserved.end(), name) != reserved.end() ||
             std::find(all.begin(), all.end(), name) != all.end()) {
        name += '_';
      }
      all.push_back(name);
      mine.push_back(name);
    }
    names.push_back(std::move(mine));
  }
  return names;
}

// What a gain's form is, for the files' comments.
inline std::string FormDescription(const ScheduleModel& m) {
  switch (m.form) {
    case ScheduleForm::kTs:
      return "a first-order Takagi-Sugeno model";
    case ScheduleForm::kAnalytic:
      return "the acceleration-matching law scaled by kappa";
    case ScheduleForm::kPoly:
      return fmt::format("a polynomial of degree {}", m.coefficients.size() - 1);
    case ScheduleForm::kLut:
      return fmt::format("a lookup table of {} knots", m.coefficients.size());
  }
  return "?";
}

}  // namespace tandemtune::exporter_detail
