// The three exporters of a TS gain schedule (docs/fit.md). Every number is printed with
// "{:.17g}", so it reads back to the same double; nothing depends on the time, the locale or an
// address, so the same model always gives the same bytes. The model is expected to pass
// ScheduleModel::Check() (the fitter and the model reader only produce such models).
#include "tandemtune/exporters.hpp"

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

#include "tandemtune/scenario_schema.hpp"
#include "tandemtune/text.hpp"

namespace tandemtune {
namespace {

using Shape = MembershipFunction::Shape;

// The variables of the .fis and .fll files: "payload_mass" and "pz_opt" for the article's
// schedule, "<input key with '_' for '.'>" and "<short name>_opt" for any other.
std::string InputName(const ScheduleModel& model) {
  std::string name;
  for (char c : model.input_key) name += std::isalnum(static_cast<unsigned char>(c)) ? c : '_';
  if (name.empty() || std::isdigit(static_cast<unsigned char>(name[0]))) name = "x_" + name;
  return name;
}
std::string OutputName(const ScheduleModel& model) {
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

std::string Number(double v) {
  return fmt::format("{:.17g}", v);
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

// A unit as part of an identifier: "kg" → "kg", "rpm/N" → "rpm_per_N", "N*s/m" → "N_s_per_m".
std::string UnitIdentifier(const std::string& unit) {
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
std::string ArgumentName(const ScheduleModel& model) {
  std::string name = InputName(model);
  const std::string unit = UnitIdentifier(model.input_unit);
  if (!unit.empty() && unit != "_") name += "_" + unit;
  return name;
}

// Where the model came from, as comment lines (without the comment marker) for every exporter.
std::vector<std::string> ProvenanceLines(const ScheduleModel& model) {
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
bool RecordsOutputRange(const ScheduleModel& m) {
  return std::isfinite(m.output_min) && std::isfinite(m.output_max);
}

// Why a NaN input returns what it returns, for the files' comments (docs/fit.md, the NaN policy),
// as two lines, the second "" when one suffices.
std::pair<std::string, std::string> NanReason(const ScheduleModel& m,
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
// range is the extremes of ScheduleModel::Evaluate at the ends of the pieces and at those roots; it
// is widened only when the schedule is constant, so that lo < hi.
struct OutputRange {
  double lo, hi;
};

OutputRange ComputeOutputRange(const ScheduleModel& model, const std::vector<TsRule>& rules) {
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
OutputRange FileOutputRange(const ScheduleModel& model, const std::vector<TsRule>& rules) {
  if (RecordsOutputRange(model)) return {model.output_min, model.output_max};
  return ComputeOutputRange(model, rules);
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

std::vector<TsRule> EquivalentRules(const ScheduleModel& m) {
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
std::string FunctionNumber(double v) {
  const double a = std::abs(v);
  const int exponent = a == 0.0 ? 0 : static_cast<int>(std::floor(std::log10(a)));
  const std::string text = fmt::format("{:.{}f}", a, std::max(1, 16 - exponent));
  return v < 0.0 ? "(0.0 - " + text + ")" : text;
}

// The schedule as a fuzzylite Function of the input variable `x`, the operations of
// ScheduleModel::Evaluate in the same order.
std::string FunctionOf(const ScheduleModel& m, const std::string& x) {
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

std::vector<FuzzyGain> FuzzyGains(const ScheduleSet& set) {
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
std::vector<std::vector<std::string>> TermNames(const std::vector<FuzzyGain>& gains) {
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
std::string FormDescription(const ScheduleModel& m) {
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

}  // namespace

std::vector<std::string> ScheduleFunctionNames(const ScheduleSet& set, const std::string& name) {
  std::vector<std::string> names;
  for (const ScheduleModel& m : set.gains) {
    if (set.gains.size() == 1) {
      names.push_back(name);
      continue;
    }
    std::string f = name + "_";
    for (char c : ShortName(m.output_key)) {
      f += std::isalnum(static_cast<unsigned char>(c)) ? c : '_';
    }
    while (std::find(names.begin(), names.end(), f) != names.end()) f += "_2";
    names.push_back(f);
  }
  return names;
}

std::string CppLiteral(double v, bool single_precision) {
  std::string s = single_precision ? fmt::format("{:.9g}", static_cast<float>(v)) : Number(v);
  if (s.find_first_of(".eEn") == std::string::npos) s += ".0";
  return single_precision ? s + "f" : s;
}

std::string ExportOptions::Check() const {
  static const char* const kKeywords[] = {"alignas",       "alignof",     "and",
                                          "and_eq",        "asm",         "auto",
                                          "bitand",        "bitor",       "bool",
                                          "break",         "case",        "catch",
                                          "char",          "char8_t",     "char16_t",
                                          "char32_t",      "class",       "compl",
                                          "concept",       "const",       "consteval",
                                          "constexpr",     "constinit",   "const_cast",
                                          "continue",      "co_await",    "co_return",
                                          "co_yield",      "decltype",    "default",
                                          "delete",        "do",          "double",
                                          "dynamic_cast",  "else",        "enum",
                                          "explicit",      "export",      "extern",
                                          "false",         "float",       "for",
                                          "friend",        "goto",        "if",
                                          "inline",        "int",         "long",
                                          "mutable",       "namespace",   "new",
                                          "noexcept",      "not",         "not_eq",
                                          "nullptr",       "operator",    "or",
                                          "or_eq",         "private",     "protected",
                                          "public",        "register",    "reinterpret_cast",
                                          "requires",      "return",      "short",
                                          "signed",        "sizeof",      "static",
                                          "static_assert", "static_cast", "struct",
                                          "switch",        "template",    "this",
                                          "thread_local",  "throw",       "true",
                                          "try",           "typedef",     "typeid",
                                          "typename",      "union",       "unsigned",
                                          "using",         "virtual",     "void",
                                          "volatile",      "wchar_t",     "while",
                                          "xor",           "xor_eq",      "tandemtune",
                                          "generated",     "std"};
  const bool identifier = !name.empty() && name.size() <= 64 &&
                          (std::isalpha(static_cast<unsigned char>(name[0])) || name[0] == '_') &&
                          std::all_of(name.begin(), name.end(), [](char c) {
                            return std::isalnum(static_cast<unsigned char>(c)) || c == '_';
                          });
  if (!identifier) {
    return fmt::format("{}: must be a C identifier of at most 64 characters (got '{}')",
                       Field("name"), Echo(name));
  }
  if (name[0] == '_' || name.find("__") != std::string::npos) {
    return fmt::format("{}: names with a leading '_' or a '__' are reserved in C++ (got '{}')",
                       Field("name"), name);
  }
  for (const char* k : kKeywords) {
    if (name == k) {
      return fmt::format("{}: '{}' is a C++ keyword or a namespace it uses", Field("name"), name);
    }
  }
  return {};
}

double ExportOptions::NanOutputFor(const ScheduleModel& model) const {
  for (const auto& [key, value] : nan_output) {
    if (key == model.output_key) return value;
  }
  return model.NanOutput();
}

std::string ParseNanOutputText(std::string_view text, NanOutputArg* arg) {
  const std::size_t eq = text.find('=');
  const std::string_view key =
      eq == std::string_view::npos ? std::string_view() : text.substr(0, eq);
  std::string_view digits = eq == std::string_view::npos ? text : text.substr(eq + 1);
  if (!digits.empty() && digits.front() == '+') digits.remove_prefix(1);
  double value = 0.0;
  const char* end = digits.data() + digits.size();
  const auto [ptr, ec] = std::from_chars(digits.data(), end, value);
  if (eq == 0 || digits.empty() || ec == std::errc::invalid_argument || ptr != end) {
    return fmt::format("expected VALUE or KEY=VALUE with VALUE a number (got '{}')", Echo(text));
  }
  if (ec == std::errc::result_out_of_range) {
    return fmt::format("'{}' is out of the range of a double", Echo(text));
  }
  // from_chars reads "nan" and "inf" too: SetNanOutputs refuses them as values that are not finite.
  *arg = {std::string(key), value};
  return {};
}

std::string SetNanOutputs(const ScheduleSet& set, const std::vector<NanOutputArg>& args,
                          std::string_view name, ExportOptions* options) {
  std::vector<std::pair<std::string, double>> resolved;
  std::string gains;
  for (const ScheduleModel& m : set.gains) gains += (gains.empty() ? "" : ", ") + m.output_key;
  for (const NanOutputArg& a : args) {
    const ScheduleModel* gain = nullptr;
    if (a.key.empty()) {
      if (set.gains.size() != 1) {
        return fmt::format("{}: the model has {} gains ({}); name the gain each value is for", name,
                           set.gains.size(), gains);
      }
      gain = &set.gains.front();
    } else {
      for (const ScheduleModel& m : set.gains) {
        if (m.output_key == a.key) gain = &m;
      }
      if (gain == nullptr) {
        return fmt::format("{}: the model has no gain '{}' (its gains: {})", name, Echo(a.key),
                           gains);
      }
    }
    const std::string& key = gain->output_key;
    for (const auto& [k, v] : resolved) {
      if (k == key) return fmt::format("{}: {} is given twice", name, key);
    }
    if (!std::isfinite(a.value)) {
      return fmt::format("{}: {} must be a finite number (got {})", name, key, a.value);
    }
    if (RecordsOutputRange(*gain) &&
        !(a.value >= gain->output_min && a.value <= gain->output_max)) {
      return fmt::format(
          "{}: {} = {} lies outside the gain range of the table it was fitted to, [{}, {}] {}",
          name, key, a.value, gain->output_min, gain->output_max, gain->output_unit);
    }
    resolved.emplace_back(key, a.value);
  }
  options->nan_output = std::move(resolved);
  return {};
}

std::string DefaultScheduleName(const ScheduleSet& set) {
  return set.gains.size() == 1 ? ShortName(set.gains[0].output_key) + "_schedule" : "gains";
}

std::string FisUnsupported(const ScheduleSet& set) {
  for (const ScheduleModel& m : set.gains) {
    if (EquivalentRules(m).empty()) {
      return fmt::format(
          "the .fis format has only constant and linear rules, and the {} schedule of {} is none; "
          "export it as {} or {}",
          ToString(m.Spec()), m.output_key, Field("header"), Field("fll"));
    }
  }
  return {};
}

// The header writes the rules out one after the other, with one named scalar constant per
// parameter, rather than looping over constexpr arrays: an inline function that indexes an array
// with internal linkage odr-uses it, which is an ODR violation once two translation units include
// the header; reading a scalar constant's value is not an odr-use. The comparisons, subtractions,
// divisions and sums are those of MembershipFunction::Degree and ScheduleModel::Evaluate, in the
// same order, so the double header returns the same doubles. Everything lives in a namespace named
// after the schedule, so two generated headers link and include in one program. A set of several
// gains gives one function per gain, its constants prefixed kG1, kG2, ….
std::string ExportCppHeader(const ScheduleSet& set, const ExportOptions& options) {
  const ScheduleModel& first = set.gains.front();
  const bool several = set.gains.size() > 1;
  const bool single = options.single_precision;
  const char* real = single ? "float" : "double";
  const auto literal = [single](double v) { return CppLiteral(v, single); };
  const std::string& name = options.name;
  const std::vector<std::string> functions = ScheduleFunctionNames(set, name);
  std::string guard;
  for (char c : name) guard += static_cast<char>(std::toupper(static_cast<unsigned char>(c)));
  guard = "TANDEMTUNE_GENERATED_" + guard + (single ? "_FLOAT" : "") + "_HPP_";
  const std::string detail = name + "_detail";
  std::string out;
  const std::string lo = Number(first.domain_min), hi = Number(first.domain_max);
  const std::string in_name = CommentText(first.input_key), in_unit = CommentText(first.input_unit);
  bool analytic = false;
  for (const ScheduleModel& m : set.gains) analytic |= m.form == ScheduleForm::kAnalytic;

  Put(out, "// {}: a gain schedule generated by tandemtune ({}).\n", name,
      several ? fmt::format("{} gains", set.gains.size()) : FormDescription(first));
  Put(out, "// Generated file: regenerate it from the model rather than edit it.\n");
  Put(out, "//\n");
  for (const std::string& f : functions) {
    Put(out, "//   {0} tandemtune::generated::{1}({0} {2}) noexcept\n", real, f,
        ArgumentName(first));
  }
  Put(out, "//\n");
  Put(out, "// Input:  {} [{}], domain [{}, {}]. A value outside the domain is clamped to it:\n",
      in_name, in_unit, lo, hi);
  if (several) {
    Put(out, "//         below {} (and -inf) each function gives its value at {}, above {} (and\n",
        lo, lo, hi);
    Put(out, "//         +inf) its value at {}.\n", hi);
  } else {
    Put(out, "//         below {} (and -inf) gives {}({}), above {} (and +inf) gives {}({}).\n", lo,
        name, lo, hi, name, hi);
  }
  const auto nan_lines = [&] {
    Put(out, "//         NaN is recognised from its bits, so the test survives -ffast-math.\n");
    if (single) {
      Put(out,
          "// Single precision: every constant is the float nearest to the model's double and "
          "the\n"
          "//         arithmetic is float, so the output differs from the model's by float "
          "rounding\n"
          "//         (about 1e-7 relative), for flight computers without double-precision "
          "floats.\n");
    }
  };
  for (std::size_t g = 0; g < set.gains.size(); ++g) {
    const ScheduleModel& m = set.gains[g];
    const std::string out_unit = CommentText(m.output_unit);
    if (several) {
      Put(out, "// Gain {}: {}(), {}.\n", g + 1, functions[g], FormDescription(m));
    }
    Put(out, "// Output: {} [{}].\n", CommentText(m.output_key), out_unit);
    if (RecordsOutputRange(m)) {
      Put(out, "//         Clamped to the gain range of the table it was fitted to:\n");
      Put(out, "//         [{}, {}].\n", Number(m.output_min), Number(m.output_max));
    } else {
      Put(out, "//         Not clamped: the model records no gain range of its table.\n");
    }
    const auto [why, why_more] = NanReason(m, options);
    Put(out, "// NaN:    a NaN input returns {} [{}]: {}{}\n", Number(options.NanOutputFor(m)),
        out_unit, why, why_more.empty() ? "." : "");
    if (!why_more.empty()) Put(out, "//         {}.\n", why_more);
    if (!several) nan_lines();
    switch (m.form) {
      case ScheduleForm::kTs:
        Put(out,
            "// Rules:  {}, one input; triangular membership functions with shoulders at both "
            "ends,\n",
            m.rules.size());
        Put(out,
            "//         consequents y_i = slope_i * x + intercept_i, output sum(w_i y_i) / "
            "sum(w_i).\n");
        break;
      case ScheduleForm::kAnalytic:
        Put(out, "// Form:   y = kappa / (4 sqrt(kF g (mQ + share x))), kappa = {}, the\n",
            Number(m.law.kappa));
        Put(out, "//         dimensionless gain (1 is the acceleration-matching law itself).\n");
        break;
      case ScheduleForm::kPoly:
        Put(out, "// Form:   y = sum_j c_j u^j, u = (2 x - {} - {}) / ({} - {}), degree {}.\n", lo,
            hi, hi, lo, m.coefficients.size() - 1);
        break;
      case ScheduleForm::kLut:
        Put(out,
            "// Form:   values at {} knots evenly spaced over the domain, linear between them.\n",
            m.coefficients.size());
        break;
    }
    const TsFitReport& fit = m.fit;
    if (fit.points > 0) {
      Put(out, "// Fit:    RMSE {} [{}], leave-one-out RMSE {}{}, max |error| {}\n",
          Number(fit.rmse), out_unit, Number(fit.loo_rmse),
          fit.loo_method.empty() ? std::string() : " (" + CommentText(fit.loo_method) + ")",
          Number(fit.max_abs_error));
      if (m.form == ScheduleForm::kTs) {
        Put(out, "//         over {} points; membership functions: {}.\n", fit.points,
            fit.membership.empty() ? std::string("(not recorded)") : CommentText(fit.membership));
      } else {
        Put(out, "//         over {} points; {}.\n", fit.points, CommentText(fit.termination));
      }
    } else {
      Put(out, "// Fit:    none recorded (the {} not fitted by tandemtune).\n",
          m.form == ScheduleForm::kTs ? "rules were" : "parameters were");
    }
  }
  if (several) nan_lines();
  for (const std::string& line : ProvenanceLines(first)) Put(out, "// {}\n", line);
  Put(out, "//\n");
  if (analytic) {
    Put(out,
        "// Self-contained C++11: only <cmath>, <cstdint> and <cstring>, no heap, no "
        "exceptions,\n");
    Put(out, "// constexpr parameters.\n");
  } else {
    Put(out,
        "// Self-contained C++11: only <cstdint> and <cstring>, no heap, no exceptions, "
        "constexpr\n");
    Put(out, "// parameters.\n");
  }
  Put(out, "#ifndef {}\n", guard);
  Put(out, "#define {}\n\n", guard);
  Put(out, "{}#include <cstdint>\n#include <cstring>\n\n", analytic ? "#include <cmath>\n" : "");
  Put(out, "namespace tandemtune {{\nnamespace generated {{\nnamespace {} {{\n\n", detail);
  Put(out, "constexpr {} kDomainMin = {};  // [{}]\n", real, literal(first.domain_min), in_unit);
  Put(out, "constexpr {} kDomainMax = {};  // [{}]\n", real, literal(first.domain_max), in_unit);

  bool used[3] = {false, false, false};
  for (std::size_t g = 0; g < set.gains.size(); ++g) {
    const ScheduleModel& m = set.gains[g];
    const std::string k = several ? fmt::format("kG{}", g + 1) : "k";
    const std::string out_unit = CommentText(m.output_unit);
    if (several) Put(out, "\n// Gain {}: {} [{}].\n", g + 1, CommentText(m.output_key), out_unit);
    Put(out, "constexpr {} {}NanOutput = {};  // [{}]\n", real, k, literal(options.NanOutputFor(m)),
        out_unit);
    if (RecordsOutputRange(m)) {
      Put(out, "constexpr {} {}OutputMin = {};  // [{}]\n", real, k, literal(m.output_min),
          out_unit);
      Put(out, "constexpr {} {}OutputMax = {};  // [{}]\n", real, k, literal(m.output_max),
          out_unit);
    }
    const auto constant = [&](const std::string& what, double v) {
      Put(out, "constexpr {} {}{} = {};\n", real, k, what, literal(v));
    };
    switch (m.form) {
      case ScheduleForm::kTs:
        for (std::size_t i = 0; i < m.rules.size(); ++i) {
          const TsRule& r = m.rules[i];
          const MembershipFunction& mf = r.premise;
          used[static_cast<int>(mf.shape)] = true;
          Put(out, "\n// Rule {} ({}), {}.\n", i + 1, CommentText(r.label), ShapeName(mf.shape));
          Put(out, "// y = slope * x + intercept [{}].\n", out_unit);
          if (mf.shape != Shape::kLeftShoulder) constant(fmt::format("Rule{}A", i + 1), mf.a);
          constant(fmt::format("Rule{}B", i + 1), mf.b);
          if (mf.shape != Shape::kRightShoulder) constant(fmt::format("Rule{}C", i + 1), mf.c);
          constant(fmt::format("Rule{}Slope", i + 1), r.slope);
          constant(fmt::format("Rule{}Intercept", i + 1), r.intercept);
        }
        break;
      case ScheduleForm::kAnalytic:
        Put(out,
            "\n// The law's constants: kappa [-], kF [N/rpm^2], g [m/s^2], mQ [kg], share [-].\n");
        constant("Kappa", m.law.kappa);
        constant("ThrustConstant", m.law.thrust_constant);
        constant("Gravity", m.law.gravity);
        constant("VehicleMass", m.law.vehicle_mass);
        constant("PayloadShare", m.law.payload_share);
        break;
      case ScheduleForm::kPoly:
        Put(out, "\n// The coefficients c_0 ... c_{} [{}].\n", m.coefficients.size() - 1, out_unit);
        for (std::size_t j = 0; j < m.coefficients.size(); ++j) {
          constant(fmt::format("Coefficient{}", j), m.coefficients[j]);
        }
        break;
      case ScheduleForm::kLut:
        Put(out, "\n// The knots [{}] and the values there [{}].\n", in_unit, out_unit);
        for (std::size_t j = 0; j < m.coefficients.size(); ++j) {
          constant(fmt::format("Knot{}", j), m.Knot(j));
          constant(fmt::format("Value{}", j), m.coefficients[j]);
        }
        break;
    }
  }

  Put(out, "\n// NaN from its bits: an all-ones exponent and a non-zero fraction.\n");
  if (single) {
    Put(out, "inline bool IsNan(float x) noexcept {{\n");
    Put(out, "  std::uint32_t bits = 0;\n");
    Put(out, "  std::memcpy(&bits, &x, sizeof bits);\n");
    Put(out, "  return (bits & 0x7F800000u) == 0x7F800000u && (bits & 0x007FFFFFu) != 0u;\n");
  } else {
    Put(out, "inline bool IsNan(double x) noexcept {{\n");
    Put(out, "  std::uint64_t bits = 0;\n");
    Put(out, "  std::memcpy(&bits, &x, sizeof bits);\n");
    Put(out,
        "  return (bits & 0x7FF0000000000000ull) == 0x7FF0000000000000ull &&\n"
        "         (bits & 0x000FFFFFFFFFFFFFull) != 0ull;\n");
  }
  Put(out, "}}\n");
  if (std::any_of(set.gains.begin(), set.gains.end(), RecordsOutputRange)) {
    Put(out,
        "\n// The output clamped to the gain range [lo, hi], with the comparisons of\n"
        "// std::min(std::max(y, lo), hi).\n");
    Put(out, "inline {0} ClampOutput({0} y, {0} lo, {0} hi) noexcept {{\n", real);
    Put(out, "  const {} lower = y < lo ? lo : y;\n", real);
    Put(out, "  return hi < lower ? hi : lower;\n");
    Put(out, "}}\n");
  }
  if (used[0] || used[1] || used[2]) {
    Put(out,
        "\n// Degrees of membership in [0, 1]; each division happens only strictly inside a "
        "side.\n");
  } else {
    Put(out, "\n");
  }
  if (used[static_cast<int>(Shape::kLeftShoulder)]) {
    Put(out, "inline {0} LeftShoulder({0} x, {0} b, {0} c) noexcept {{\n", real);
    Put(out, "  if (x <= b) return {};\n", literal(1.0));
    Put(out, "  if (x >= c) return {};\n", literal(0.0));
    Put(out, "  return (c - x) / (c - b);\n");
    Put(out, "}}\n\n");
  }
  if (used[static_cast<int>(Shape::kTriangle)]) {
    Put(out, "inline {0} Triangle({0} x, {0} a, {0} b, {0} c) noexcept {{\n", real);
    Put(out, "  if (x < a || x > c) return {};\n", literal(0.0));
    Put(out, "  if (x < b) return (x - a) / (b - a);\n");
    Put(out, "  if (x > b) return (c - x) / (c - b);\n");
    Put(out, "  return {};\n", literal(1.0));
    Put(out, "}}\n\n");
  }
  if (used[static_cast<int>(Shape::kRightShoulder)]) {
    Put(out, "inline {0} RightShoulder({0} x, {0} a, {0} b) noexcept {{\n", real);
    Put(out, "  if (x >= b) return {};\n", literal(1.0));
    Put(out, "  if (x <= a) return {};\n", literal(0.0));
    Put(out, "  return (x - a) / (b - a);\n");
    Put(out, "}}\n\n");
  }
  Put(out, "}}  // namespace {}\n\n", detail);

  const std::string arg = ArgumentName(first);
  for (std::size_t g = 0; g < set.gains.size(); ++g) {
    const ScheduleModel& m = set.gains[g];
    const std::string k = detail + "::" + (several ? fmt::format("kG{}", g + 1) : "k");
    Put(out, "// {} [{}] for {} [{}]; see the top of this file.\n", CommentText(m.output_key),
        CommentText(m.output_unit), in_name, in_unit);
    Put(out, "inline {0} {1}({0} {2}) noexcept {{\n", real, functions[g], arg);
    Put(out, "  if ({}::IsNan({})) return {}NanOutput;\n", detail, arg, k);
    Put(out, "  const {} lower = {} < {}::kDomainMin ? {}::kDomainMin : {};\n", real, arg, detail,
        detail, arg);
    Put(out, "  const {0} x = {1}::kDomainMax < lower ? {1}::kDomainMax : lower;\n", real, detail);
    // The return statement at indentation `pad`: the form's value, clamped to the output range
    // when the model records one.
    const auto result = [&](const std::string& pad, const std::string& value) {
      if (!RecordsOutputRange(m)) return fmt::format("{}return {};\n", pad, value);
      return fmt::format("{0}return {1}::ClampOutput({2},\n{0}    {3}OutputMin, {3}OutputMax);\n",
                         pad, detail, value, k);
    };
    switch (m.form) {
      case ScheduleForm::kTs:
        Put(out, "  {} weighted = {};\n", real, literal(0.0));
        Put(out, "  {} total = {};\n", real, literal(0.0));
        Put(out, "  {} w = {};\n", real, literal(0.0));
        for (std::size_t i = 0; i < m.rules.size(); ++i) {
          const std::size_t r = i + 1;
          switch (m.rules[i].premise.shape) {
            case Shape::kLeftShoulder:
              Put(out, "  w = {0}::LeftShoulder(x, {1}Rule{2}B, {1}Rule{2}C);\n", detail, k, r);
              break;
            case Shape::kTriangle:
              Put(out, "  w = {0}::Triangle(x, {1}Rule{2}A, {1}Rule{2}B, {1}Rule{2}C);\n", detail,
                  k, r);
              break;
            case Shape::kRightShoulder:
              Put(out, "  w = {0}::RightShoulder(x, {1}Rule{2}A, {1}Rule{2}B);\n", detail, k, r);
              break;
          }
          Put(out, "  weighted += w * ({0}Rule{1}Slope * x + {0}Rule{1}Intercept);\n", k, r);
          Put(out, "  total += w;\n");
        }
        out += result("  ", "weighted / total");
        break;
      case ScheduleForm::kAnalytic:
        Put(out,
            "  const {2} y = {0}Kappa / ({1} * std::sqrt({0}ThrustConstant * {0}Gravity *\n"
            "                                        ({0}VehicleMass + {0}PayloadShare * x)));\n",
            k, literal(4.0), real);
        out += result("  ", "y");
        break;
      case ScheduleForm::kPoly: {
        const std::size_t n = m.coefficients.size();
        if (n > 1) {
          Put(out, "  const {0} u = ({1} * x - {2}::kDomainMin - {2}::kDomainMax) /\n", real,
              literal(2.0), detail);
          Put(out, "                  ({0}::kDomainMax - {0}::kDomainMin);\n", detail);
        }
        if (n == 1) Put(out, "  static_cast<void>(x);  // a constant schedule\n");
        Put(out, "  {} y = {}Coefficient{};\n", real, k, n - 1);
        for (std::size_t j = n - 1; j-- > 0;) Put(out, "  y = y * u + {}Coefficient{};\n", k, j);
        out += result("  ", "y");
        break;
      }
      case ScheduleForm::kLut: {
        const std::size_t n = m.coefficients.size();
        for (std::size_t j = 0; j + 1 < n; ++j) {
          const bool last = j + 2 == n;
          const std::string pad = last ? "  " : "    ";
          if (!last) Put(out, "  if (x <= {}Knot{}) {{\n", k, j + 1);
          Put(out, "{0}const {1} t = (x - {2}Knot{3}) / ({2}Knot{4} - {2}Knot{3});\n", pad, real, k,
              j, j + 1);
          out += result(pad,
                        fmt::format("{0}Value{1} + t * ({0}Value{2} - {0}Value{1})", k, j, j + 1));
          if (!last) Put(out, "  }}\n");
        }
        break;
      }
    }
    Put(out, "}}\n\n");
  }
  Put(out, "}}  // namespace generated\n}}  // namespace tandemtune\n\n");
  Put(out, "#endif  // {}\n", guard);
  return out;
}

std::string ExportFis(const ScheduleSet& set, const ExportOptions& options) {
  const ScheduleModel& first = set.gains.front();
  const std::vector<FuzzyGain> gains = FuzzyGains(set);
  const std::vector<std::vector<std::string>> names = TermNames(gains);
  std::size_t total = 0;
  for (const FuzzyGain& g : gains) total += g.rules.size();
  std::string out;
  // '%' comment lines before [System], read past by MATLAB, Octave and fuzzylite. The format has no
  // way to clamp the input: Octave's evalfis refuses a value outside Range, fuzzylite extrapolates;
  // clamp to Range before evaluating (docs/fit.md). Nor can it clamp an output or answer a NaN
  // input: the comments say what the caller must do, as the header does it.
  std::string outputs;
  for (const ScheduleModel& m : set.gains) {
    outputs += fmt::format("{}{} [{}]", outputs.empty() ? "" : ", ", CommentText(m.output_key),
                           CommentText(m.output_unit));
  }
  Put(out, "% {}: a gain schedule generated by tandemtune. Input {} [{}], output{} {}.\n",
      options.name, CommentText(first.input_key), CommentText(first.input_unit),
      set.gains.size() > 1 ? "s" : "", outputs);
  for (const ScheduleModel& m : set.gains) {
    if (m.form != ScheduleForm::kTs) {
      Put(out, "% {} is {}, written as the equivalent rules.\n", CommentText(m.output_key),
          FormDescription(m));
    }
  }
  for (const std::string& line : ProvenanceLines(first)) Put(out, "% {}\n", line);
  Put(out, "% Clamp the input to the Range of [Input1] before evaluating: this format cannot.\n");
  if (set.gains.size() == 1) {
    Put(out,
        "% Clamp the output to the Range of [Output1] after evaluating: this format cannot "
        "either.\n");
  } else {
    Put(out,
        "% Clamp each output to the Range of its [OutputN] after evaluating: this format cannot "
        "either.\n");
  }
  for (std::size_t g = 0; g < gains.size(); ++g) {
    const ScheduleModel& m = *gains[g].model;
    const auto [why, why_more] = NanReason(m, options);
    Put(out, "% A NaN input is the caller's to catch: return {} [{}] for {} ({}):\n",
        Number(options.NanOutputFor(m)), CommentText(m.output_unit), gains[g].output,
        CommentText(m.output_key));
    Put(out, "%   {}{}{}.\n", why, why_more.empty() ? "" : " ", why_more);
  }
  Put(out, "[System]\n");
  Put(out, "Name='{}'\n", options.name);
  Put(out, "Type='sugeno'\n");
  Put(out, "Version=2.0\n");
  Put(out, "NumInputs=1\n");
  Put(out, "NumOutputs={}\n", gains.size());
  Put(out, "NumRules={}\n", total);
  Put(out, "AndMethod='prod'\n");
  Put(out, "OrMethod='probor'\n");
  Put(out, "ImpMethod='prod'\n");
  Put(out, "AggMethod='sum'\n");
  Put(out, "DefuzzMethod='wtaver'\n");
  Put(out, "\n[Input1]\n");
  Put(out, "Name='{}'\n", InputName(first));
  Put(out, "Range=[{} {}]\n", Number(first.domain_min), Number(first.domain_max));
  Put(out, "NumMFs={}\n", total);
  std::size_t mf = 0;
  for (std::size_t g = 0; g < gains.size(); ++g) {
    for (std::size_t i = 0; i < gains[g].rules.size(); ++i) {
      const FuzzyTerm t = ToFuzzyTerm(gains[g].rules[i].premise);
      Put(out, "MF{}='{}':'{}',[{}]\n", ++mf, names[g][i], t.trapezoid ? "trapmf" : "trimf",
          Joined(t.vertices));
    }
  }
  for (std::size_t g = 0; g < gains.size(); ++g) {
    const FuzzyGain& fg = gains[g];
    const OutputRange range = FileOutputRange(*fg.model, fg.rules);
    Put(out, "\n[Output{}]\n", g + 1);
    Put(out, "Name='{}'\n", fg.output);
    Put(out, "Range=[{} {}]\n", Number(range.lo), Number(range.hi));
    Put(out, "NumMFs={}\n", fg.rules.size());
    for (std::size_t i = 0; i < fg.rules.size(); ++i) {
      Put(out, "MF{}='{}':'linear',[{}]\n", i + 1, names[g][i],
          Joined({fg.rules[i].slope, fg.rules[i].intercept}));
    }
  }
  // A rule names its input term and, for each output, its term there or 0 where it does not act.
  Put(out, "\n[Rules]\n");
  mf = 0;
  for (std::size_t g = 0; g < gains.size(); ++g) {
    for (std::size_t i = 0; i < gains[g].rules.size(); ++i) {
      std::string consequents;
      for (std::size_t o = 0; o < gains.size(); ++o) {
        consequents += fmt::format("{}{}", o == 0 ? "" : " ", o == g ? i + 1 : 0);
      }
      Put(out, "{}, {} (1) : 1\n", ++mf, consequents);
    }
  }
  return out;
}

std::string ExportFll(const ScheduleSet& set, const ExportOptions& options) {
  const ScheduleModel& first = set.gains.front();
  const std::vector<FuzzyGain> gains = FuzzyGains(set);
  const std::vector<std::vector<std::string>> names = TermNames(gains);
  std::string out;
  // '#' starts a comment in FLL: only in these first lines.
  for (const std::string& line : ProvenanceLines(first)) Put(out, "# {}\n", line);
  Put(out, "Engine: {}\n", options.name);
  if (set.gains.size() == 1 && first.form == ScheduleForm::kTs) {
    Put(out,
        "description: {},opt gain schedule, a first-order Takagi-Sugeno model generated by "
        "tandemtune ({} rules)\n",
        OneLine(Symbol(first.output_key)), first.rules.size());
  } else {
    std::string what;
    for (const ScheduleModel& m : set.gains) {
      what += fmt::format("{}{},opt ({})", what.empty() ? "" : "; ", OneLine(Symbol(m.output_key)),
                          FormDescription(m));
    }
    Put(out, "description: gain schedule{} generated by tandemtune: {}\n",
        set.gains.size() > 1 ? "s" : "", what);
  }
  Put(out, "InputVariable: {}\n", InputName(first));
  Put(out, "  description: {} [{}]\n", OneLine(DisplayName(first.input_key)),
      OneLine(first.input_unit));
  Put(out, "  enabled: true\n");
  Put(out, "  range: {} {}\n", Number(first.domain_min), Number(first.domain_max));
  Put(out, "  lock-range: true\n");  // clamps the input to the domain, like the header
  for (std::size_t g = 0; g < gains.size(); ++g) {
    for (std::size_t i = 0; i < gains[g].rules.size(); ++i) {
      const FuzzyTerm t = ToFuzzyTerm(gains[g].rules[i].premise);
      Put(out, "  term: {} {} {}\n", names[g][i], t.trapezoid ? "Trapezoid" : "Triangle",
          Joined(t.vertices));
    }
    if (gains[g].rules.empty()) {  // one rule that always fires inside the (locked) domain
      Put(out, "  term: {} Rectangle {} {}\n", names[g][0], Number(first.domain_min),
          Number(first.domain_max));
    }
  }
  for (std::size_t g = 0; g < gains.size(); ++g) {
    const FuzzyGain& fg = gains[g];
    const ScheduleModel& m = *fg.model;
    const OutputRange range = FileOutputRange(m, fg.rules);
    Put(out, "OutputVariable: {}\n", fg.output);
    Put(out, "  description: {},opt [{}]\n", OneLine(DisplayName(m.output_key)),
        OneLine(m.output_unit));
    Put(out, "  enabled: true\n");
    Put(out, "  range: {} {}\n", Number(range.lo), Number(range.hi));
    Put(out, "  lock-range: true\n");  // clamps the output to the range, like the header
    Put(out, "  aggregation: none\n");
    Put(out, "  defuzzifier: WeightedAverage TakagiSugeno\n");
    // What fuzzylite returns when no rule fires: for a NaN input (tested), never inside the
    // domain. The header's answer to a NaN input (the NaN policy), so no file carries a non-number.
    Put(out, "  default: {}\n", Number(options.NanOutputFor(m)));
    Put(out, "  lock-previous: false\n");
    for (std::size_t i = 0; i < fg.rules.size(); ++i) {
      Put(out, "  term: {} Linear {}\n", names[g][i],
          Joined({fg.rules[i].slope, fg.rules[i].intercept}));
    }
    if (fg.rules.empty()) Put(out, "  term: {} Function {}\n", names[g][0], fg.function);
  }
  Put(out, "RuleBlock: rules\n");
  Put(out, "  enabled: true\n");
  Put(out, "  conjunction: none\n");
  Put(out, "  disjunction: none\n");
  Put(out, "  implication: none\n");
  Put(out, "  activation: General\n");
  for (std::size_t g = 0; g < gains.size(); ++g) {
    for (const std::string& term : names[g]) {
      Put(out, "  rule: if {} is {} then {} is {}\n", InputName(first), term, gains[g].output,
          term);
    }
  }
  return out;
}

std::string ExportCppHeader(const ScheduleModel& model, const ExportOptions& options) {
  return ExportCppHeader(ScheduleSet{{model}}, options);
}
std::string ExportFis(const ScheduleModel& model, const ExportOptions& options) {
  return ExportFis(ScheduleSet{{model}}, options);
}
std::string ExportFll(const ScheduleModel& model, const ExportOptions& options) {
  return ExportFll(ScheduleSet{{model}}, options);
}

}  // namespace tandemtune
