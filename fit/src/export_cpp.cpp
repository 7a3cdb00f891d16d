// The self-contained C++ header of a schedule (docs/fit.md).
#include "exporter_parts.hpp"
#include "tandemtune/fit/exporters.hpp"

namespace tandemtune {

using namespace exporter_detail;

namespace {

// One gain of the header as its form writes it: where it writes, the model, the prefix of its
// constants, the arithmetic, the names the header uses.
struct CppGain {
  std::string& out;
  const ScheduleModel& m;
  std::string k;  ///< the prefix of its constants ("kG2", or with the namespace in a function)
  const char* real;
  bool single;
  const std::string& detail;  ///< the namespace of the constants and the helpers
  const std::string& lo;      ///< the domain's ends, as the comments print them
  const std::string& hi;
  const std::string& in_unit;
  const std::string& out_unit;

  std::string Literal(double v) const { return CppLiteral(v, single); }
  void Constant(const std::string& what, double v) const {
    Put(out, "constexpr {} {}{} = {};\n", real, k, what, Literal(v));
  }
  /// The return statement at indentation `pad`: the form's value, clamped to the output range
  /// when the model records one.
  std::string Result(const std::string& pad, const std::string& value) const {
    if (!RecordsOutputRange(m)) return fmt::format("{}return {};\n", pad, value);
    return fmt::format("{0}return {1}::ClampOutput({2},\n{0}    {3}OutputMin, {3}OutputMax);\n",
                       pad, detail, value, k);
  }
};

// What the header writes per form (docs/fit.md): its lines in the leading comment, its constants
// (marking the membership shapes it uses), and the body of its function from the clamped input x
// to its value. A new form is one more of these and its line in CppFormOf.
class CppForm {
 public:
  virtual ~CppForm() = default;
  virtual void Describe(const CppGain& g) const = 0;
  virtual void Constants(const CppGain& g, bool used[3]) const = 0;
  virtual void Body(const CppGain& g) const = 0;
};

// The TS rules: their membership functions and linear consequents.
class TsForm final : public CppForm {
 public:
  void Describe(const CppGain& g) const override {
    Put(g.out,
        "// Rules:  {}, one input; triangular membership functions with shoulders at both "
        "ends,\n",
        g.m.rules.size());
    Put(g.out,
        "//         consequents y_i = slope_i * x + intercept_i, output sum(w_i y_i) / "
        "sum(w_i).\n");
  }
  void Constants(const CppGain& g, bool used[3]) const override {
    for (std::size_t i = 0; i < g.m.rules.size(); ++i) {
      const TsRule& r = g.m.rules[i];
      const MembershipFunction& mf = r.premise;
      used[static_cast<int>(mf.shape)] = true;
      Put(g.out, "\n// Rule {} ({}), {}.\n", i + 1, CommentText(r.label), ShapeName(mf.shape));
      Put(g.out, "// y = slope * x + intercept [{}].\n", g.out_unit);
      if (mf.shape != Shape::kLeftShoulder) g.Constant(fmt::format("Rule{}A", i + 1), mf.a);
      g.Constant(fmt::format("Rule{}B", i + 1), mf.b);
      if (mf.shape != Shape::kRightShoulder) g.Constant(fmt::format("Rule{}C", i + 1), mf.c);
      g.Constant(fmt::format("Rule{}Slope", i + 1), r.slope);
      g.Constant(fmt::format("Rule{}Intercept", i + 1), r.intercept);
    }
  }
  void Body(const CppGain& g) const override {
    Put(g.out, "  {} weighted = {};\n", g.real, g.Literal(0.0));
    Put(g.out, "  {} total = {};\n", g.real, g.Literal(0.0));
    Put(g.out, "  {} w = {};\n", g.real, g.Literal(0.0));
    for (std::size_t i = 0; i < g.m.rules.size(); ++i) {
      const std::size_t r = i + 1;
      switch (g.m.rules[i].premise.shape) {
        case Shape::kLeftShoulder:
          Put(g.out, "  w = {0}::LeftShoulder(x, {1}Rule{2}B, {1}Rule{2}C);\n", g.detail, g.k, r);
          break;
        case Shape::kTriangle:
          Put(g.out, "  w = {0}::Triangle(x, {1}Rule{2}A, {1}Rule{2}B, {1}Rule{2}C);\n", g.detail,
              g.k, r);
          break;
        case Shape::kRightShoulder:
          Put(g.out, "  w = {0}::RightShoulder(x, {1}Rule{2}A, {1}Rule{2}B);\n", g.detail, g.k, r);
          break;
      }
      Put(g.out, "  weighted += w * ({0}Rule{1}Slope * x + {0}Rule{1}Intercept);\n", g.k, r);
      Put(g.out, "  total += w;\n");
    }
    g.out += g.Result("  ", "weighted / total");
  }
};

// The analytic law (M35) with its constants.
class AnalyticForm final : public CppForm {
 public:
  void Describe(const CppGain& g) const override {
    Put(g.out, "// Form:   y = kappa / (4 sqrt(kF g (mQ + share x))), kappa = {}, the\n",
        Number(g.m.law.kappa));
    Put(g.out, "//         dimensionless gain (1 is the acceleration-matching law itself).\n");
  }
  void Constants(const CppGain& g, bool* /*used: no membership functions*/) const override {
    Put(g.out,
        "\n// The law's constants: kappa [-], kF [N/rpm^2], g [m/s^2], mQ [kg], share [-].\n");
    g.Constant("Kappa", g.m.law.kappa);
    g.Constant("ThrustConstant", g.m.law.thrust_constant);
    g.Constant("Gravity", g.m.law.gravity);
    g.Constant("VehicleMass", g.m.law.vehicle_mass);
    g.Constant("PayloadShare", g.m.law.payload_share);
  }
  void Body(const CppGain& g) const override {
    Put(g.out,
        "  const {2} y = {0}Kappa / ({1} * std::sqrt({0}ThrustConstant * {0}Gravity *\n"
        "                                        ({0}VehicleMass + {0}PayloadShare * x)));\n",
        g.k, g.Literal(4.0), g.real);
    g.out += g.Result("  ", "y");
  }
};

// A polynomial of the normalised input, evaluated by Horner's rule.
class PolyForm final : public CppForm {
 public:
  void Describe(const CppGain& g) const override {
    Put(g.out, "// Form:   y = sum_j c_j u^j, u = (2 x - {} - {}) / ({} - {}), degree {}.\n", g.lo,
        g.hi, g.hi, g.lo, g.m.coefficients.size() - 1);
  }
  void Constants(const CppGain& g, bool* /*used: no membership functions*/) const override {
    Put(g.out, "\n// The coefficients c_0 ... c_{} [{}].\n", g.m.coefficients.size() - 1,
        g.out_unit);
    for (std::size_t j = 0; j < g.m.coefficients.size(); ++j) {
      g.Constant(fmt::format("Coefficient{}", j), g.m.coefficients[j]);
    }
  }
  void Body(const CppGain& g) const override {
    const std::size_t n = g.m.coefficients.size();
    if (n > 1) {
      Put(g.out, "  const {0} u = ({1} * x - {2}::kDomainMin - {2}::kDomainMax) /\n", g.real,
          g.Literal(2.0), g.detail);
      Put(g.out, "                  ({0}::kDomainMax - {0}::kDomainMin);\n", g.detail);
    }
    if (n == 1) Put(g.out, "  static_cast<void>(x);  // a constant schedule\n");
    Put(g.out, "  {} y = {}Coefficient{};\n", g.real, g.k, n - 1);
    for (std::size_t j = n - 1; j-- > 0;) Put(g.out, "  y = y * u + {}Coefficient{};\n", g.k, j);
    g.out += g.Result("  ", "y");
  }
};

// A lookup table of evenly spaced knots, linear between them.
class LutForm final : public CppForm {
 public:
  void Describe(const CppGain& g) const override {
    Put(g.out,
        "// Form:   values at {} knots evenly spaced over the domain, linear between them.\n",
        g.m.coefficients.size());
  }
  void Constants(const CppGain& g, bool* /*used: no membership functions*/) const override {
    Put(g.out, "\n// The knots [{}] and the values there [{}].\n", g.in_unit, g.out_unit);
    for (std::size_t j = 0; j < g.m.coefficients.size(); ++j) {
      g.Constant(fmt::format("Knot{}", j), g.m.Knot(j));
      g.Constant(fmt::format("Value{}", j), g.m.coefficients[j]);
    }
  }
  void Body(const CppGain& g) const override {
    const std::size_t n = g.m.coefficients.size();
    for (std::size_t j = 0; j + 1 < n; ++j) {
      const bool last = j + 2 == n;
      const std::string pad = last ? "  " : "    ";
      if (!last) Put(g.out, "  if (x <= {}Knot{}) {{\n", g.k, j + 1);
      Put(g.out, "{0}const {1} t = (x - {2}Knot{3}) / ({2}Knot{4} - {2}Knot{3});\n", pad, g.real,
          g.k, j, j + 1);
      g.out += g.Result(
          pad, fmt::format("{0}Value{1} + t * ({0}Value{2} - {0}Value{1})", g.k, j, j + 1));
      if (!last) Put(g.out, "  }}\n");
    }
  }
};

const CppForm& CppFormOf(ScheduleForm form) {
  static const TsForm kTs;
  static const AnalyticForm kAnalytic;
  static const PolyForm kPoly;
  static const LutForm kLut;
  switch (form) {
    case ScheduleForm::kTs:
      return kTs;
    case ScheduleForm::kAnalytic:
      return kAnalytic;
    case ScheduleForm::kPoly:
      return kPoly;
    case ScheduleForm::kLut:
      break;
  }
  return kLut;
}

}  // namespace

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
    CppFormOf(m.form).Describe({out, m, "", real, single, detail, lo, hi, in_unit, out_unit});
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
    CppFormOf(m.form).Constants({out, m, k, real, single, detail, lo, hi, in_unit, out_unit}, used);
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
    CppFormOf(m.form).Body(
        {out, m, k, real, single, detail, lo, hi, in_unit, CommentText(m.output_unit)});
    Put(out, "}}\n\n");
  }
  Put(out, "}}  // namespace generated\n}}  // namespace tandemtune\n\n");
  Put(out, "#endif  // {}\n", guard);
  return out;
}

std::string ExportCppHeader(const ScheduleModel& model, const ExportOptions& options) {
  return ExportCppHeader(ScheduleSet{{model}}, options);
}

}  // namespace tandemtune
