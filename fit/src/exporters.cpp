// What the three exporters of a gain schedule have in common, public (docs/fit.md): the names of
// the header's functions and literals, the export options' check, the NaN policy's text, the
// default name, what the .fis cannot carry. The exporters are one file per format:
// export_cpp.cpp, export_fis.cpp, export_fll.cpp, over exporter_parts.hpp. Every number is printed
// with "{:.17g}", so it reads back to the same double; nothing depends on the time, the locale or
// an address, so the same model always gives the same bytes. The model is expected to pass
// ScheduleModel::Check() (the fitter and the model reader only produce such models).
#include "tandemtune/fit/exporters.hpp"

#include "exporter_parts.hpp"

namespace tandemtune {

using namespace exporter_detail;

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

Status ExportOptions::Validate() const {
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
    return Status::InvalidField(
        "name",
        fmt::format("must be a C identifier of at most 64 characters (got '{}')", Echo(name)));
  }
  if (name[0] == '_' || name.find("__") != std::string::npos) {
    return Status::InvalidField(
        "name",
        fmt::format("names with a leading '_' or a '__' are reserved in C++ (got '{}')", name));
  }
  for (const char* k : kKeywords) {
    if (name == k) {
      return Status::InvalidField(
          "name", fmt::format("'{}' is a C++ keyword or a namespace it uses", name));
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

Status ParseNanOutputText(std::string_view text, NanOutputArg* arg) {
  const std::size_t eq = text.find('=');
  const std::string_view key =
      eq == std::string_view::npos ? std::string_view() : text.substr(0, eq);
  std::string_view digits = eq == std::string_view::npos ? text : text.substr(eq + 1);
  if (!digits.empty() && digits.front() == '+') digits.remove_prefix(1);
  double value = 0.0;
  const char* end = digits.data() + digits.size();
  const auto [ptr, ec] = std::from_chars(digits.data(), end, value);
  if (eq == 0 || digits.empty() || ec == std::errc::invalid_argument || ptr != end) {
    return Status::Invalid(
        fmt::format("expected VALUE or KEY=VALUE with VALUE a number (got '{}')", Echo(text)));
  }
  if (ec == std::errc::result_out_of_range) {
    return Status::Invalid(fmt::format("'{}' is out of the range of a double", Echo(text)));
  }
  // from_chars reads "nan" and "inf" too: SetNanOutputs refuses them as values that are not finite.
  *arg = {std::string(key), value};
  return {};
}

Status SetNanOutputs(const ScheduleSet& set, const std::vector<NanOutputArg>& args,
                     std::string_view name, ExportOptions* options) {
  std::vector<std::pair<std::string, double>> resolved;
  std::string gains;
  for (const ScheduleModel& m : set.gains) gains += (gains.empty() ? "" : ", ") + m.output_key;
  for (const NanOutputArg& a : args) {
    const ScheduleModel* gain = nullptr;
    if (a.key.empty()) {
      if (set.gains.size() != 1) {
        return Status::Invalid(
            fmt::format("{}: the model has {} gains ({}); name the gain each value is for", name,
                        set.gains.size(), gains));
      }
      gain = &set.gains.front();
    } else {
      for (const ScheduleModel& m : set.gains) {
        if (m.output_key == a.key) gain = &m;
      }
      if (gain == nullptr) {
        return Status::Invalid(fmt::format("{}: the model has no gain '{}' (its gains: {})", name,
                                           Echo(a.key), gains));
      }
    }
    const std::string& key = gain->output_key;
    for (const auto& [k, v] : resolved) {
      if (k == key) return Status::Invalid(fmt::format("{}: {} is given twice", name, key));
    }
    if (!std::isfinite(a.value)) {
      return Status::Invalid(
          fmt::format("{}: {} must be a finite number (got {})", name, key, a.value));
    }
    if (RecordsOutputRange(*gain) &&
        !(a.value >= gain->output_min && a.value <= gain->output_max)) {
      return Status::Invalid(fmt::format(
          "{}: {} = {} lies outside the gain range of the table it was fitted to, [{}, {}] {}",
          name, key, a.value, gain->output_min, gain->output_max, gain->output_unit));
    }
    resolved.emplace_back(key, a.value);
  }
  options->nan_output = std::move(resolved);
  return {};
}

std::string DefaultScheduleName(const ScheduleSet& set) {
  return set.gains.size() == 1 ? ShortName(set.gains[0].output_key) + "_schedule" : "gains";
}

Status FisUnsupported(const ScheduleSet& set) {
  for (const ScheduleModel& m : set.gains) {
    if (EquivalentRules(m).empty()) {
      return Status::Invalid(fmt::format(
          "the .fis format has only constant and linear rules, and the {} schedule of {} is none; "
          "export it as {} or {}",
          ToString(m.Spec()), m.output_key, Field("header"), Field("fll")));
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
}  // namespace tandemtune
