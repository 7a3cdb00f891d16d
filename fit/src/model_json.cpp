#include "tandemtune/fit/model_json.hpp"

#include <fmt/format.h>

#include <cmath>
#include <limits>
#include <nlohmann/json.hpp>
#include <utility>

#include "tandemtune/core/text.hpp"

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
json JsonNumber(double v) {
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

json RulesJson(const ScheduleModel& model) {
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
  return rules;
}

json FitJson(const TsFitReport& f) {
  return {{"points", f.points},
          {"rmse", JsonNumber(f.rmse)},
          {"max_abs_error", JsonNumber(f.max_abs_error)},
          {"loo_rmse", JsonNumber(f.loo_rmse)},
          {"loo_method", f.loo_method},
          {"iterations", f.iterations},
          {"starts", f.starts},
          {"termination", f.termination},
          {"membership", f.membership}};
}

json ProvenanceJson(const TsProvenance& p) {
  return {{"tool", p.tool_version},
          {"scenario", {{"file", p.scenario_file}, {"hash", p.scenario_hash}}},
          {"metric", p.metric},
          {"table", {{"file", p.table_file}, {"hash", p.table_hash}}},
          {"coupling", p.coupling},
          {"law", p.law},
          {"grip", p.grip},
          {"objective", p.objective},
          {"acceptance", p.acceptance}};
}

// A gain's key and unit, and its output range when recorded (finite; ScheduleModel::Check allows
// no other recorded range), as "range": [min, max] beside them.
json OutputJson(const ScheduleModel& model) {
  json o = {{"key", model.output_key}, {"unit", model.output_unit}};
  if (std::isfinite(model.output_min) && std::isfinite(model.output_max)) {
    o["range"] = {model.output_min, model.output_max};
  }
  return o;
}

json InputJson(const ScheduleModel& model) {
  return {{"key", model.input_key},
          {"unit", model.input_unit},
          {"domain", {model.domain_min, model.domain_max}}};
}

const char* FormName(ScheduleForm form) {
  switch (form) {
    case ScheduleForm::kTs:
      return "ts";
    case ScheduleForm::kAnalytic:
      return "analytic";
    case ScheduleForm::kPoly:
      return "poly";
    case ScheduleForm::kLut:
      return "lut";
  }
  return "?";
}

// A model file is small and shallow; refuse what is neither before parsing, so that no input can
// exhaust the memory or the stack (nlohmann's destructor recurses over nesting).
Status Parse(std::string_view text, json* doc) {
  if (text.size() > (1u << 20))
    return Status::Invalid("file too large for a model (more than 1 MiB)");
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
      if (++depth > 16)
        return Status::Invalid("nested too deeply for a model (more than 16 levels)");
    } else if (c == ']' || c == '}') {
      --depth;
    }
  }
  try {
    *doc = json::parse(text.begin(), text.end());
  } catch (const json::parse_error& e) {
    return Status::Invalid(fmt::format("malformed JSON at byte {}", e.byte));
  } catch (
      const json::exception&) {  // e.g. a number beyond the range of a double (found by fuzzing)
    return Status::Invalid("malformed JSON: a number is out of range");
  }
  return {};
}

void ReadRules(Reader& r, const json& holder, const std::string& prefix, ScheduleModel* m) {
  const std::string rules_path = prefix.empty() ? "rules" : prefix + ".rules";
  const json* rules = r.Field(holder, prefix, "rules");
  if (rules != nullptr && !rules->is_array()) {
    r.error = rules_path + ": expected a list";
    return;
  }
  if (rules == nullptr) return;
  for (std::size_t i = 0; i < rules->size() && r.error.empty(); ++i) {
    const std::string path = fmt::format("{}[{}]", rules_path, i);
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
    m->rules.push_back(rule);
  }
}

void ReadFit(Reader& r, const json& fit, const std::string& path, TsFitReport* out) {
  TsFitReport& f = *out;
  f.points = r.Integer(fit, path, "points");
  f.rmse = r.Real(fit, path, "rmse", true);
  f.max_abs_error = r.Real(fit, path, "max_abs_error", true);
  f.loo_rmse = r.Real(fit, path, "loo_rmse", true);
  // Files written before the closed form existed always refitted.
  f.loo_method =
      fit.is_object() && fit.contains("loo_method") ? r.Text(fit, path, "loo_method") : "refit";
  f.iterations = r.Integer(fit, path, "iterations");
  f.starts = r.Integer(fit, path, "starts");
  f.termination = r.Text(fit, path, "termination");
  f.membership = r.Text(fit, path, "membership");
}

void ReadProvenance(Reader& r, const json& p, TsProvenance* out) {
  out->tool_version = r.Text(p, "provenance", "tool");
  out->metric = r.Text(p, "provenance", "metric");
  // What the schedule was tuned on and its acceptance outcome: absent from files written before
  // they were recorded.
  for (const auto& [key, field] :
       {std::pair{"coupling", &out->coupling}, std::pair{"law", &out->law},
        std::pair{"grip", &out->grip}, std::pair{"objective", &out->objective},
        std::pair{"acceptance", &out->acceptance}}) {
    if (p.is_object() && p.contains(key)) *field = r.Text(p, "provenance", key);
  }
  if (const json* s = r.Field(p, "provenance", "scenario")) {
    out->scenario_file = r.Text(*s, "provenance.scenario", "file");
    out->scenario_hash = r.Text(*s, "provenance.scenario", "hash");
  }
  if (const json* t = r.Field(p, "provenance", "table")) {
    out->table_file = r.Text(*t, "provenance.table", "file");
    out->table_hash = r.Text(*t, "provenance.table", "hash");
  }
}

// The input of a file: key and unit (version 2 and later) and the domain.
Status ReadInput(Reader& r, const json& doc, int version, ScheduleModel* m) {
  const json* input = r.Field(doc, "", "input");
  if (input == nullptr) return {};
  if (version >= 2) {
    m->input_key = r.Text(*input, "input", "key");
    m->input_unit = r.Text(*input, "input", "unit");
  }
  const json* domain = r.Field(*input, "input", "domain");
  if (domain != nullptr) {
    if (!domain->is_array() || domain->size() != 2 || !(*domain)[0].is_number() ||
        !(*domain)[1].is_number()) {
      return Status::Invalid("input.domain: expected [min, max]");
    }
    m->domain_min = (*domain)[0].get<double>();
    m->domain_max = (*domain)[1].get<double>();
  }
  return {};
}

// The output range of the gain `object` describes ("output" or "outputs[i]"): absent in files
// written before it was recorded (then ±infinity, no clamp), else two finite numbers, min <= max.
void ReadOutputRange(Reader& r, const json& object, const std::string& path, ScheduleModel* m) {
  if (!r.error.empty() || !object.is_object() || !object.contains("range")) return;
  const json& range = *object.find("range");
  if (!range.is_array() || range.size() != 2 || !range[0].is_number() || !range[1].is_number()) {
    r.error = fmt::format("{}.range: expected [min, max], two finite numbers", path);
    return;
  }
  const double lo = range[0].get<double>(), hi = range[1].get<double>();
  if (!std::isfinite(lo) || !std::isfinite(hi)) {
    r.error = fmt::format("{}.range: expected [min, max], two finite numbers", path);
    return;
  }
  if (lo > hi) {
    r.error = fmt::format("{}.range: min must not lie above max (got [{}, {}])", path, lo, hi);
    return;
  }
  m->output_min = lo;
  m->output_max = hi;
}

// One gain of a version 3 file, outputs[i].
void ReadOutput(Reader& r, const json& item, const std::string& path, ScheduleModel* m) {
  m->output_key = r.Text(item, path, "key");
  m->output_unit = r.Text(item, path, "unit");
  ReadOutputRange(r, item, path, m);
  const std::string form = r.Text(item, path, "form");
  if (!r.error.empty()) return;
  if (form == "ts") {
    m->form = ScheduleForm::kTs;
    ReadRules(r, item, path, m);
  } else if (form == "analytic") {
    m->form = ScheduleForm::kAnalytic;
    if (const json* law = r.Field(item, path, "law")) {
      const std::string p = path + ".law";
      m->law.kappa = r.Real(*law, p, "kappa");
      m->law.thrust_constant = r.Real(*law, p, "thrust_constant");
      m->law.gravity = r.Real(*law, p, "gravity");
      m->law.vehicle_mass = r.Real(*law, p, "vehicle_mass");
      m->law.payload_share = r.Real(*law, p, "payload_share");
    }
  } else if (form == "poly" || form == "lut") {
    m->form = form == "poly" ? ScheduleForm::kPoly : ScheduleForm::kLut;
    const char* key = form == "poly" ? "coefficients" : "values";
    const json* values = r.Field(item, path, key);
    if (values == nullptr) return;
    if (!values->is_array() || values->size() > 64) {
      r.error = fmt::format("{}.{}: expected a list of at most 64 numbers", path, key);
      return;
    }
    for (std::size_t j = 0; j < values->size(); ++j) {
      if (!(*values)[j].is_number()) {
        r.error = fmt::format("{}.{}[{}]: expected a number", path, key, j);
        return;
      }
      m->coefficients.push_back((*values)[j].get<double>());
    }
  } else {
    r.error =
        fmt::format("{}.form: expected ts, analytic, poly or lut (got '{}')", path, Echo(form));
    return;
  }
  if (const json* fit = r.Field(item, path, "fit")) ReadFit(r, *fit, path + ".fit", &m->fit);
}

}  // namespace

std::string ModelToJson(const ScheduleModel& model) {
  if (model.form != ScheduleForm::kTs) return SetToJson(ScheduleSet{{model}});
  const json doc = {{"format", kModelFormat},
                    {"version", 2},
                    {"input", InputJson(model)},
                    {"output", OutputJson(model)},
                    {"rules", RulesJson(model)},
                    {"fit", FitJson(model.fit)},
                    {"provenance", ProvenanceJson(model.provenance)}};
  // A path in the provenance need not be UTF-8: invalid bytes become U+FFFD, not an exception.
  return doc.dump(2, ' ', false, json::error_handler_t::replace) + "\n";
}

std::string SetToJson(const ScheduleSet& set) {
  if (set.gains.size() == 1 && set.gains[0].form == ScheduleForm::kTs) {
    return ModelToJson(set.gains[0]);  // version 2, read by every tandemtune since it
  }
  json outputs = json::array();
  for (const ScheduleModel& g : set.gains) {
    json o = OutputJson(g);
    o["form"] = FormName(g.form);
    switch (g.form) {
      case ScheduleForm::kTs:
        o["rules"] = RulesJson(g);
        break;
      case ScheduleForm::kAnalytic:
        o["law"] = {{"kappa", g.law.kappa},
                    {"thrust_constant", g.law.thrust_constant},
                    {"gravity", g.law.gravity},
                    {"vehicle_mass", g.law.vehicle_mass},
                    {"payload_share", g.law.payload_share}};
        break;
      case ScheduleForm::kPoly:
        o["coefficients"] = g.coefficients;
        break;
      case ScheduleForm::kLut:
        o["values"] = g.coefficients;
        break;
    }
    o["fit"] = FitJson(g.fit);
    outputs.push_back(std::move(o));
  }
  const ScheduleModel& first = set.gains.front();
  const json doc = {{"format", kScheduleFormat},
                    {"version", kModelVersion},
                    {"input", InputJson(first)},
                    {"outputs", outputs},
                    {"provenance", ProvenanceJson(first.provenance)}};
  return doc.dump(2, ' ', false, json::error_handler_t::replace) + "\n";
}

Status SetFromJson(std::string_view text, ScheduleSet* set) {
  json doc;
  if (Status p = Parse(text, &doc); !p.ok()) return p;
  Reader r;
  const std::string format = r.Text(doc, "", "format");
  if (r.error.empty() && format != kModelFormat && format != kScheduleFormat) {
    return Status::Invalid(fmt::format("format: expected '{}' or '{}', got '{}'", kScheduleFormat,
                                       kModelFormat, Echo(format)));
  }
  const int version = r.Integer(doc, "", "version");
  if (r.error.empty() && (version < 1 || version > kModelVersion)) {
    return Status::Invalid(
        fmt::format("version: this tandemtune reads versions 1 to {}, the file has version {}",
                    kModelVersion, version));
  }
  if (!r.error.empty()) return Status::Invalid(r.error);
  ScheduleModel m;
  if (Status p = ReadInput(r, doc, version, &m); !p.ok()) return p;
  if (version >= 2) {
    if (const json* p = r.Field(doc, "", "provenance")) ReadProvenance(r, *p, &m.provenance);
  }
  ScheduleSet out;
  if (version <= 2) {
    if (const json* output = r.Field(doc, "", "output"); output != nullptr && version >= 2) {
      m.output_key = r.Text(*output, "output", "key");
      m.output_unit = r.Text(*output, "output", "unit");
      ReadOutputRange(r, *output, "output", &m);
    }
    ReadRules(r, doc, "", &m);
    if (const json* fit = r.Field(doc, "", "fit")) {
      ReadFit(r, *fit, "fit", &m.fit);
      if (version == 1) m.provenance.table_file = r.Text(*fit, "fit", "source");
    }
    out.gains.push_back(std::move(m));
  } else {
    const json* outputs = r.Field(doc, "", "outputs");
    if (outputs != nullptr && (!outputs->is_array() || outputs->empty() || outputs->size() > 16)) {
      return Status::Invalid("outputs: expected a list of 1 to 16 gains");
    }
    for (std::size_t i = 0; outputs != nullptr && i < outputs->size() && r.error.empty(); ++i) {
      ScheduleModel g = m;
      ReadOutput(r, (*outputs)[i], fmt::format("outputs[{}]", i), &g);
      out.gains.push_back(std::move(g));
    }
  }
  if (!r.error.empty()) return Status::Invalid(r.error);
  if (Status problem = out.Check(); !problem.ok()) return problem;
  *set = std::move(out);
  return {};
}

Status ModelFromJson(std::string_view text, ScheduleModel* model) {
  ScheduleSet set;
  if (Status p = SetFromJson(text, &set); !p.ok()) return p;
  if (set.gains.size() != 1) {
    return Status::Invalid(fmt::format(
        "the file holds {} gains where one is expected (SetFromJson reads it)", set.gains.size()));
  }
  *model = std::move(set.gains.front());
  return {};
}

}  // namespace tandemtune
