// The three exporters of a TS gain schedule (docs/fit.md). Every number is printed with
// "{:.17g}", so it reads back to the same double; nothing depends on the time, the locale or an
// address, so the same model always gives the same bytes. The model is expected to pass
// TsModel::Check() (the fitter and the model reader only produce such models).
#include "tandemtune/exporters.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cctype>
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
std::string InputName(const TsModel& model) {
  std::string name;
  for (char c : model.input_key) name += std::isalnum(static_cast<unsigned char>(c)) ? c : '_';
  if (name.empty() || std::isdigit(static_cast<unsigned char>(name[0]))) name = "x_" + name;
  return name;
}
std::string OutputName(const TsModel& model) {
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
std::string ArgumentName(const TsModel& model) {
  std::string name = InputName(model);
  const std::string unit = UnitIdentifier(model.input_unit);
  if (!unit.empty() && unit != "_") name += "_" + unit;
  return name;
}

// Where the model came from, as comment lines (without the comment marker) for every exporter.
std::vector<std::string> ProvenanceLines(const TsModel& model) {
  const TsProvenance& p = model.provenance;
  const auto text = [](const std::string& v) {
    return v.empty() ? std::string("(not recorded)") : CommentText(v);
  };
  std::vector<std::string> lines;
  lines.push_back(fmt::format("Provenance: fitted by tandemtune {} to the table {} (hash {})",
                              text(p.tool_version), text(p.table_file), text(p.table_hash)));
  if (p.scenario_hash.empty()) {
    lines.push_back("            for a scenario not recorded (fit was given no --scenario)");
  } else {
    lines.push_back(fmt::format("            for the scenario {} (hash {}), tuning metric {}",
                                text(p.scenario_file), text(p.scenario_hash), text(p.metric)));
  }
  return lines;
}

// The term names used in the .fis and .fll files: the rule labels, except that a label fuzzylite
// would read as part of a rule (if, is, then, and, or, with, a hedge, a variable's name) or that
// repeats an earlier one gets '_' appended until it is neither. fuzzylite turns the .fis rules
// into "if payload_mass is <name> then pz_opt is <name>", so this matters for both formats.
std::vector<std::string> TermNames(const TsModel& model) {
  const std::vector<std::string> kReserved = {
      "if",  "is",     "then",     "and",  "or",        "with",           "any",
      "not", "seldom", "somewhat", "very", "extremely", InputName(model), OutputName(model)};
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
    return fmt::format("name: must be a C identifier of at most 64 characters (got '{}')",
                       Echo(name));
  }
  if (name[0] == '_' || name.find("__") != std::string::npos) {
    return fmt::format("name: names with a leading '_' or a '__' are reserved in C++ (got '{}')",
                       name);
  }
  for (const char* k : kKeywords) {
    if (name == k) return fmt::format("name: '{}' is a C++ keyword or a namespace it uses", name);
  }
  return {};
}

// The header writes the rules out one after the other, with one named scalar constant per
// parameter, rather than looping over constexpr arrays: an inline function that indexes an array
// with internal linkage odr-uses it, which is an ODR violation once two translation units include
// the header; reading a scalar constant's value is not an odr-use. The comparisons, subtractions,
// divisions and sums are those of MembershipFunction::Degree and TsModel::Evaluate, in the same
// order, so the double header returns the same doubles. Everything lives in a namespace named after
// the schedule, so two generated headers link and include in one program.
std::string ExportCppHeader(const TsModel& model, const ExportOptions& options) {
  const std::size_t n = model.rules.size();
  const bool single = options.single_precision;
  const char* real = single ? "float" : "double";
  // A literal of the header's type: a double as CppLiteral, a float as the float nearest to it.
  const auto literal = [single](double v) {
    if (!single) return CppLiteral(v);
    std::string f = fmt::format("{:.9g}", static_cast<float>(v));
    if (f.find_first_of(".eEn") == std::string::npos) f += ".0";
    return f + "f";
  };
  const std::string& name = options.name;
  std::string guard;
  for (char c : name) guard += static_cast<char>(std::toupper(static_cast<unsigned char>(c)));
  guard = "TANDEMTUNE_GENERATED_" + guard + (single ? "_FLOAT" : "") + "_HPP_";
  const std::string detail = name + "_detail";
  std::string out;
  const std::string lo = Number(model.domain_min), hi = Number(model.domain_max);
  const TsFitReport& fit = model.fit;
  const std::string in_name = CommentText(model.input_key),
                    out_name = CommentText(model.output_key);
  const std::string in_unit = CommentText(model.input_unit),
                    out_unit = CommentText(model.output_unit);

  Put(out, "// {}: a gain schedule generated by tandemtune (a first-order Takagi-Sugeno model).\n",
      name);
  Put(out, "// Generated file: regenerate it from the model rather than edit it.\n");
  Put(out, "//\n");
  Put(out, "//   {0} tandemtune::generated::{1}({0} {2}) noexcept\n", real, name,
      ArgumentName(model));
  Put(out, "//\n");
  Put(out, "// Input:  {} [{}], domain [{}, {}]. A value outside the domain is clamped to it:\n",
      in_name, in_unit, lo, hi);
  Put(out, "//         below {} (and -inf) gives {}({}), above {} (and +inf) gives {}({}).\n", lo,
      name, lo, hi, name, hi);
  Put(out, "// Output: {} [{}].\n", out_name, out_unit);
  Put(out, "// NaN:    a NaN input returns {} [{}], the output at the domain's upper end.\n",
      Number(model.NanOutput()), out_unit);
  Put(out, "//         NaN is recognised from its bits, so the test survives -ffast-math.\n");
  if (single) {
    Put(out,
        "// Single precision: every constant is the float nearest to the model's double and the\n"
        "//         arithmetic is float, so the output differs from the model's by float rounding\n"
        "//         (about 1e-7 relative), for flight computers without double-precision "
        "floats.\n");
  }
  Put(out,
      "// Rules:  {}, one input; triangular membership functions with shoulders at both ends,\n",
      n);
  Put(out,
      "//         consequents y_i = slope_i * x + intercept_i, output sum(w_i y_i) / sum(w_i).\n");
  if (fit.points > 0) {
    Put(out, "// Fit:    RMSE {} [{}], leave-one-out RMSE {}{}, max |error| {}\n", Number(fit.rmse),
        out_unit, Number(fit.loo_rmse),
        fit.loo_method.empty() ? std::string() : " (" + CommentText(fit.loo_method) + ")",
        Number(fit.max_abs_error));
    Put(out, "//         over {} points; membership functions: {}.\n", fit.points,
        fit.membership.empty() ? std::string("(not recorded)") : CommentText(fit.membership));
  } else {
    Put(out, "// Fit:    none recorded (the rules were not fitted by tandemtune).\n");
  }
  for (const std::string& line : ProvenanceLines(model)) Put(out, "// {}\n", line);
  Put(out, "//\n");
  Put(out,
      "// Self-contained C++11: only <cstdint> and <cstring>, no heap, no exceptions, constexpr\n");
  Put(out, "// parameters.\n");
  Put(out, "#ifndef {}\n", guard);
  Put(out, "#define {}\n\n", guard);
  Put(out, "#include <cstdint>\n#include <cstring>\n\n");
  Put(out, "namespace tandemtune {{\nnamespace generated {{\nnamespace {} {{\n\n", detail);
  Put(out, "constexpr {} kDomainMin = {};  // [{}]\n", real, literal(model.domain_min), in_unit);
  Put(out, "constexpr {} kDomainMax = {};  // [{}]\n", real, literal(model.domain_max), in_unit);
  Put(out, "constexpr {} kNanOutput = {};  // [{}]\n", real, literal(model.NanOutput()), out_unit);

  bool used[3] = {false, false, false};
  for (std::size_t i = 0; i < n; ++i) {
    const TsRule& r = model.rules[i];
    const MembershipFunction& m = r.premise;
    used[static_cast<int>(m.shape)] = true;
    Put(out, "\n// Rule {} ({}), {}.\n", i + 1, CommentText(r.label), ShapeName(m.shape));
    Put(out, "// y = slope * x + intercept [{}].\n", out_unit);
    if (m.shape != Shape::kLeftShoulder)
      Put(out, "constexpr {} kRule{}A = {};\n", real, i + 1, literal(m.a));
    Put(out, "constexpr {} kRule{}B = {};\n", real, i + 1, literal(m.b));
    if (m.shape != Shape::kRightShoulder)
      Put(out, "constexpr {} kRule{}C = {};\n", real, i + 1, literal(m.c));
    Put(out, "constexpr {} kRule{}Slope = {};\n", real, i + 1, literal(r.slope));
    Put(out, "constexpr {} kRule{}Intercept = {};\n", real, i + 1, literal(r.intercept));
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
  Put(out,
      "\n// Degrees of membership in [0, 1]; each division happens only strictly inside a side.\n");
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

  const std::string arg = ArgumentName(model);
  Put(out, "// {} [{}] for {} [{}]; see the top of this file.\n", out_name, out_unit, in_name,
      in_unit);
  Put(out, "inline {0} {1}({0} {2}) noexcept {{\n", real, name, arg);
  Put(out, "  if ({}::IsNan({})) return {}::kNanOutput;\n", detail, arg, detail);
  Put(out, "  const {} lower = {} < {}::kDomainMin ? {}::kDomainMin : {};\n", real, arg, detail,
      detail, arg);
  Put(out, "  const {0} x = {1}::kDomainMax < lower ? {1}::kDomainMax : lower;\n", real, detail);
  Put(out, "  {} weighted = {};\n", real, literal(0.0));
  Put(out, "  {} total = {};\n", real, literal(0.0));
  Put(out, "  {} w = {};\n", real, literal(0.0));
  for (std::size_t i = 0; i < n; ++i) {
    const std::size_t k = i + 1;
    switch (model.rules[i].premise.shape) {
      case Shape::kLeftShoulder:
        Put(out, "  w = {0}::LeftShoulder(x, {0}::kRule{1}B, {0}::kRule{1}C);\n", detail, k);
        break;
      case Shape::kTriangle:
        Put(out, "  w = {0}::Triangle(x, {0}::kRule{1}A, {0}::kRule{1}B, {0}::kRule{1}C);\n",
            detail, k);
        break;
      case Shape::kRightShoulder:
        Put(out, "  w = {0}::RightShoulder(x, {0}::kRule{1}A, {0}::kRule{1}B);\n", detail, k);
        break;
    }
    Put(out, "  weighted += w * ({0}::kRule{1}Slope * x + {0}::kRule{1}Intercept);\n", detail, k);
    Put(out, "  total += w;\n");
  }
  Put(out, "  return weighted / total;\n");
  Put(out, "}}\n\n");
  Put(out, "}}  // namespace generated\n}}  // namespace tandemtune\n\n");
  Put(out, "#endif  // {}\n", guard);
  return out;
}

std::string ExportFis(const TsModel& model, const ExportOptions& options) {
  const std::size_t n = model.rules.size();
  const std::vector<std::string> names = TermNames(model);
  const OutputRange range = ComputeOutputRange(model);
  std::string out;
  // '%' comment lines before [System], read past by MATLAB, Octave and fuzzylite. The format has no
  // way to clamp the input: Octave's evalfis refuses a value outside Range, fuzzylite extrapolates;
  // clamp to Range before evaluating (docs/fit.md).
  Put(out, "% {}: a gain schedule generated by tandemtune. Input {} [{}], output {} [{}].\n",
      options.name, CommentText(model.input_key), CommentText(model.input_unit),
      CommentText(model.output_key), CommentText(model.output_unit));
  for (const std::string& line : ProvenanceLines(model)) Put(out, "% {}\n", line);
  Put(out, "% Clamp the input to the Range of [Input1] before evaluating: this format cannot.\n");
  Put(out, "[System]\n");
  Put(out, "Name='{}'\n", options.name);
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
  Put(out, "Name='{}'\n", InputName(model));
  Put(out, "Range=[{} {}]\n", Number(model.domain_min), Number(model.domain_max));
  Put(out, "NumMFs={}\n", n);
  for (std::size_t i = 0; i < n; ++i) {
    const FuzzyTerm t = ToFuzzyTerm(model.rules[i].premise);
    Put(out, "MF{}='{}':'{}',[{}]\n", i + 1, names[i], t.trapezoid ? "trapmf" : "trimf",
        Joined(t.vertices));
  }
  Put(out, "\n[Output1]\n");
  Put(out, "Name='{}'\n", OutputName(model));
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

std::string ExportFll(const TsModel& model, const ExportOptions& options) {
  const std::size_t n = model.rules.size();
  const std::vector<std::string> names = TermNames(model);
  const OutputRange range = ComputeOutputRange(model);
  std::string out;
  // '#' starts a comment in FLL: only in these first lines.
  for (const std::string& line : ProvenanceLines(model)) Put(out, "# {}\n", line);
  Put(out, "Engine: {}\n", options.name);
  Put(out,
      "description: {},opt gain schedule, a first-order Takagi-Sugeno model generated by "
      "tandemtune ({} rules)\n",
      OneLine(Symbol(model.output_key)), n);
  Put(out, "InputVariable: {}\n", InputName(model));
  Put(out, "  description: {} [{}]\n", OneLine(DisplayName(model.input_key)),
      OneLine(model.input_unit));
  Put(out, "  enabled: true\n");
  Put(out, "  range: {} {}\n", Number(model.domain_min), Number(model.domain_max));
  Put(out, "  lock-range: true\n");  // clamps the input to the domain, like the header

  for (std::size_t i = 0; i < n; ++i) {
    const FuzzyTerm t = ToFuzzyTerm(model.rules[i].premise);
    Put(out, "  term: {} {} {}\n", names[i], t.trapezoid ? "Trapezoid" : "Triangle",
        Joined(t.vertices));
  }
  Put(out, "OutputVariable: {}\n", OutputName(model));
  Put(out, "  description: {},opt [{}]\n", OneLine(DisplayName(model.output_key)),
      OneLine(model.output_unit));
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
    Put(out, "  rule: if {} is {} then {} is {}\n", InputName(model), names[i], OutputName(model),
        names[i]);
  }
  return out;
}

}  // namespace tandemtune
