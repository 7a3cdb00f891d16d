#include "tandemtune/ts_json.hpp"

#include <fmt/format.h>

#include <cmath>
#include <limits>
#include <nlohmann/json.hpp>

#include "tandemtune/text.hpp"

namespace tandemtune {
namespace {

using json = nlohmann::json;
using Shape = MembershipFunction::Shape;

const char* ShapeName(Shape s) {
  switch (s) {
    case Shape::kLeftShoulder:
      return "left_shoulder";
    case Shape::kTriangle:
      return "triangle";
    case Shape::kRightShoulder:
      return "right_shoulder";
  }
  return "?";
}

// NaN (e.g. a LOO RMSE that was not computed) is written as null.
json Number(double v) {
  return std::isfinite(v) ? json(v) : json(nullptr);
}

struct Reader {
  std::string error;

  const json* Field(const json& object, const std::string& path, const char* key) {
    if (!error.empty()) return nullptr;
    if (!object.is_object()) {
      error = fmt::format("{}: expected an object", path.empty() ? "model" : path);
      return nullptr;
    }
    const auto it = object.find(key);
    if (it == object.end()) {
      error = fmt::format("{}{}: missing", path.empty() ? "" : path + ".", key);
      return nullptr;
    }
    return &*it;
  }
  double Real(const json& object, const std::string& path, const char* key,
              bool allow_null = false) {
    const json* v = Field(object, path, key);
    if (v == nullptr) return 0.0;
    if (allow_null && v->is_null()) return std::numeric_limits<double>::quiet_NaN();
    if (!v->is_number()) {
      error = fmt::format("{}{}: expected a number", path.empty() ? "" : path + ".", key);
      return 0.0;
    }
    return v->get<double>();
  }
  int Integer(const json& object, const std::string& path, const char* key) {
    const json* v = Field(object, path, key);
    if (v == nullptr) return 0;
    if (!v->is_number_integer() || v->get<long long>() < -1000000000 ||
        v->get<long long>() > 1000000000) {
      error = fmt::format("{}{}: expected a whole number", path.empty() ? "" : path + ".", key);
      return 0;
    }
    return static_cast<int>(v->get<long long>());
  }
  std::string Text(const json& object, const std::string& path, const char* key) {
    const json* v = Field(object, path, key);
    if (v == nullptr) return {};
    if (!v->is_string()) {
      error = fmt::format("{}{}: expected a string", path.empty() ? "" : path + ".", key);
      return {};
    }
    return v->get<std::string>();
  }
};

}  // namespace

std::string ModelToJson(const TsModel& model) {
  json rules = json::array();
  for (const TsRule& r : model.rules) {
    rules.push_back({{"label", r.label},
                     {"premise",
                      {{"shape", ShapeName(r.premise.shape)},
                       {"a", r.premise.a},
                       {"b", r.premise.b},
                       {"c", r.premise.c}}},
                     {"slope", r.slope},
                     {"intercept", r.intercept}});
  }
  const TsFitReport& f = model.fit;
  const TsProvenance& p = model.provenance;
  const json doc = {{"format", kModelFormat},
                    {"version", kModelVersion},
                    {"input",
                     {{"key", model.input_key},
                      {"unit", model.input_unit},
                      {"domain", {model.domain_min, model.domain_max}}}},
                    {"output", {{"key", model.output_key}, {"unit", model.output_unit}}},
                    {"rules", rules},
                    {"fit",
                     {{"points", f.points},
                      {"rmse", Number(f.rmse)},
                      {"max_abs_error", Number(f.max_abs_error)},
                      {"loo_rmse", Number(f.loo_rmse)},
                      {"loo_method", f.loo_method},
                      {"iterations", f.iterations},
                      {"starts", f.starts},
                      {"termination", f.termination},
                      {"membership", f.membership}}},
                    {"provenance",
                     {{"tool", p.tool_version},
                      {"scenario", {{"file", p.scenario_file}, {"hash", p.scenario_hash}}},
                      {"metric", p.metric},
                      {"table", {{"file", p.table_file}, {"hash", p.table_hash}}}}}};
  // A path in the provenance need not be UTF-8: invalid bytes become U+FFFD, not an exception.
  return doc.dump(2, ' ', false, json::error_handler_t::replace) + "\n";
}

std::string ModelFromJson(std::string_view text, TsModel* model) {
  // A model file is small and shallow; refuse what is neither before parsing, so that no input can
  // exhaust the memory or the stack (nlohmann's destructor recurses over nesting).
  if (text.size() > (1u << 20)) return "file too large for a model (more than 1 MiB)";
  int depth = 0;
  bool in_string = false;
  for (std::size_t i = 0; i < text.size(); ++i) {
    const char c = text[i];
    if (in_string) {
      if (c == '\\')
        ++i;
      else if (c == '"')
        in_string = false;
    } else if (c == '"') {
      in_string = true;
    } else if (c == '[' || c == '{') {
      if (++depth > 16) return "nested too deeply for a model (more than 16 levels)";
    } else if (c == ']' || c == '}') {
      --depth;
    }
  }
  json doc;
  try {
    doc = json::parse(text.begin(), text.end());
  } catch (const json::parse_error& e) {
    return fmt::format("malformed JSON at byte {}", e.byte);
  } catch (
      const json::exception&) {  // e.g. a number beyond the range of a double (found by fuzzing)
    return "malformed JSON: a number is out of range";
  }
  Reader r;
  const std::string format = r.Text(doc, "", "format");
  if (r.error.empty() && format != kModelFormat) {
    return fmt::format("format: expected '{}', got '{}'", kModelFormat, Echo(format));
  }
  const int version = r.Integer(doc, "", "version");
  if (r.error.empty() && version != kModelVersion && version != 1) {
    return fmt::format("version: this tandemtune reads versions 1 to {}, the file has version {}",
                       kModelVersion, version);
  }
  TsModel m;
  if (const json* input = r.Field(doc, "", "input"); input != nullptr && version >= 2) {
    m.input_key = r.Text(*input, "input", "key");
    m.input_unit = r.Text(*input, "input", "unit");
  }
  if (const json* output = r.Field(doc, "", "output"); output != nullptr && version >= 2) {
    m.output_key = r.Text(*output, "output", "key");
    m.output_unit = r.Text(*output, "output", "unit");
  }
  if (const json* input = r.Field(doc, "", "input")) {
    const json* domain = r.Field(*input, "input", "domain");
    if (domain != nullptr) {
      if (!domain->is_array() || domain->size() != 2 || !(*domain)[0].is_number() ||
          !(*domain)[1].is_number()) {
        return "input.domain: expected [min, max]";
      }
      m.domain_min = (*domain)[0].get<double>();
      m.domain_max = (*domain)[1].get<double>();
    }
  }
  const json* rules = r.Field(doc, "", "rules");
  if (rules != nullptr && !rules->is_array()) return "rules: expected a list";
  if (rules != nullptr) {
    for (std::size_t i = 0; i < rules->size() && r.error.empty(); ++i) {
      const std::string path = fmt::format("rules[{}]", i);
      const json& item = (*rules)[i];
      TsRule rule;
      rule.label = r.Text(item, path, "label");
      if (const json* premise = r.Field(item, path, "premise")) {
        const std::string p = path + ".premise";
        const std::string shape = r.Text(*premise, p, "shape");
        if (shape == "left_shoulder") {
          rule.premise.shape = Shape::kLeftShoulder;
        } else if (shape == "triangle") {
          rule.premise.shape = Shape::kTriangle;
        } else if (shape == "right_shoulder") {
          rule.premise.shape = Shape::kRightShoulder;
        } else if (r.error.empty()) {
          r.error = fmt::format("{}.shape: expected left_shoulder, triangle or right_shoulder", p);
        }
        rule.premise.a = r.Real(*premise, p, "a");
        rule.premise.b = r.Real(*premise, p, "b");
        rule.premise.c = r.Real(*premise, p, "c");
      }
      rule.slope = r.Real(item, path, "slope");
      rule.intercept = r.Real(item, path, "intercept");
      m.rules.push_back(rule);
    }
  }
  if (const json* fit = r.Field(doc, "", "fit")) {
    TsFitReport& f = m.fit;
    f.points = r.Integer(*fit, "fit", "points");
    f.rmse = r.Real(*fit, "fit", "rmse", true);
    f.max_abs_error = r.Real(*fit, "fit", "max_abs_error", true);
    f.loo_rmse = r.Real(*fit, "fit", "loo_rmse", true);
    // Files written before the closed form existed always refitted.
    f.loo_method = fit->contains("loo_method") ? r.Text(*fit, "fit", "loo_method") : "refit";
    f.iterations = r.Integer(*fit, "fit", "iterations");
    f.starts = r.Integer(*fit, "fit", "starts");
    f.termination = r.Text(*fit, "fit", "termination");
    f.membership = r.Text(*fit, "fit", "membership");
    if (version == 1) m.provenance.table_file = r.Text(*fit, "fit", "source");
  }
  if (version >= 2) {
    if (const json* p = r.Field(doc, "", "provenance")) {
      TsProvenance& out = m.provenance;
      out.tool_version = r.Text(*p, "provenance", "tool");
      out.metric = r.Text(*p, "provenance", "metric");
      if (const json* s = r.Field(*p, "provenance", "scenario")) {
        out.scenario_file = r.Text(*s, "provenance.scenario", "file");
        out.scenario_hash = r.Text(*s, "provenance.scenario", "hash");
      }
      if (const json* t = r.Field(*p, "provenance", "table")) {
        out.table_file = r.Text(*t, "provenance.table", "file");
        out.table_hash = r.Text(*t, "provenance.table", "hash");
      }
    }
  }
  if (!r.error.empty()) return r.error;
  if (std::string problem = m.Check(); !problem.empty()) return problem;
  *model = std::move(m);
  return {};
}

}  // namespace tandemtune
