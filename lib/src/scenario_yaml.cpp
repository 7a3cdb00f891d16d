#include "tandemtune/core/scenario_yaml.hpp"

#include <fmt/format.h>
#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <map>
#include <set>
#include <span>
#include <string_view>
#include <utility>
#include <vector>

#include "tandemtune/core/internal/hash.hpp"
#include "tandemtune/core/scenario_schema.hpp"
#include "tandemtune/core/text.hpp"

namespace tandemtune {
namespace {

bool IsGroup(std::string_view path) {
  for (const ParameterInfo& p : ScenarioParameters()) {
    if (p.key.size() > path.size() && p.key.starts_with(path) && p.key[path.size()] == '.') {
      return true;
    }
  }
  return false;
}

// The one text-valued key: the CSV a logged manoeuvre flies (docs/model.md §3). A new path is
// read again by the front end (LoadManoeuvreLog): its samples are dropped here.
constexpr std::string_view kManoeuvreLogKey = "manoeuvre.log";

Status SetManoeuvreLog(std::string_view value, Scenario* scenario) {
  for (const char c : value) {
    if (static_cast<unsigned char>(c) < 0x20) {
      return Status::Invalid(fmt::format("{}: a path without control characters (got '{}')",
                                         kManoeuvreLogKey, Echo(value)));
    }
  }
  if (value.size() > 4096) {
    return Status::Invalid(fmt::format("{}: a path of at most 4096 characters (got {})",
                                       kManoeuvreLogKey, value.size()));
  }
  if (scenario->manoeuvre.log != value) scenario->manoeuvre.log_data.reset();
  scenario->manoeuvre.log = std::string(value);
  return {};
}

std::string At(const YAML::Node& node) {
  const YAML::Mark mark = node.Mark();
  return mark.is_null() ? std::string() : fmt::format("line {}: ", mark.line + 1);
}

// Walks one mapping level; `prefix` is the dotted path of the mapping ("" at the top).
Status ApplyMapping(const YAML::Node& map, const std::string& prefix, Scenario* scenario,
                    std::set<std::string>* seen) {
  for (const auto& entry : map) {
    const YAML::Node& key_node = entry.first;
    const YAML::Node& value = entry.second;
    if (!key_node.IsScalar()) return Status::Invalid(At(key_node) + "a key must be a plain name");
    const std::string path = prefix.empty() ? key_node.Scalar() : prefix + "." + key_node.Scalar();
    if (!seen->insert(path).second) {
      return Status::Invalid(fmt::format("{}{}: given twice", At(key_node), EchoPath(path)));
    }
    if (path == kManoeuvreLogKey) {
      if (!value.IsScalar()) {
        return Status::Invalid(fmt::format("{}{}: expected a path", At(value), path));
      }
      if (Status problem = SetManoeuvreLog(value.Scalar(), scenario); !problem.ok()) {
        return problem.WithContext(At(value));
      }
      continue;
    }
    const ParameterInfo* param = FindParameter(path);
    if (param == nullptr) {
      if (!IsGroup(path))
        return Status::Invalid(fmt::format("{}{}: unknown key", At(key_node), EchoPath(path)));
      if (!value.IsMap()) {
        return Status::Invalid(
            fmt::format("{}{}: expected a mapping of its parameters", At(key_node), path));
      }
      if (Status problem = ApplyMapping(value, path, scenario, seen); !problem.ok()) {
        return problem;
      }
      continue;
    }
    if (value.IsNull())
      return Status::Invalid(fmt::format("{}{}: missing value", At(key_node), path));
    if (!value.IsScalar()) {
      return Status::Invalid(fmt::format("{}{}: expected a single value, got a {}", At(value), path,
                                         value.IsMap() ? "mapping" : "sequence"));
    }
    double parsed = 0.0;
    if (Status problem = ParseValue(*param, value.Scalar(), &parsed); !problem.ok()) {
      return problem.WithContext(At(value) + path);
    }
    param->set(*scenario, parsed);
  }
  return {};
}

}  // namespace

// A scenario is small and at most a few levels deep; refuse what is neither before yaml-cpp parses
// it (its parser recurses over nesting): more than 1 MiB, flow collections nested deeper than 16,
// or block nesting deeper than 64 columns of indentation or sequence dashes.
static Status CheckShape(std::string_view text) {
  if (text.size() > (1u << 20))
    return Status::Invalid("file too large for a scenario (more than 1 MiB)");
  int depth = 0;
  std::size_t line = 1, column = 0;
  bool leading = true, comment = false;
  char quote = 0;
  for (char c : text) {
    if (c == '\n') {
      ++line;
      column = 0;
      leading = true;
      comment = false;
      quote = 0;
      continue;
    }
    if (comment) continue;
    if (leading && (c == ' ' || c == '-' || c == '\t')) {
      if (++column > 64)
        return Status::Invalid(fmt::format("line {}: nested too deeply for a scenario", line));
      continue;
    }
    leading = false;
    if (quote != 0) {
      if (c == quote) quote = 0;
    } else if (c == '\'' || c == '"') {
      quote = c;
    } else if (c == '#') {
      comment = true;
    } else if (c == '[' || c == '{') {
      if (++depth > 16)
        return Status::Invalid(fmt::format("line {}: nested too deeply for a scenario", line));
    } else if (c == ']' || c == '}') {
      --depth;
    }
  }
  return {};
}

// A scenario is one YAML document: a "---" after the first document's content, or content after a
// "..." end marker, starts another, which yaml-cpp's Load would silently ignore. (Counted on the
// text: yaml-cpp's LoadAll does not return on some malformed inputs, found by fuzzing.)
static Status CheckOneDocument(std::string_view text) {
  bool content = false, ended = false;
  std::size_t line = 0;
  for (std::size_t start = 0; start <= text.size();) {
    std::size_t end = text.find('\n', start);
    if (end == std::string_view::npos) end = text.size();
    const std::string_view l = text.substr(start, end - start);
    ++line;
    const auto marker = [&](std::string_view m) {
      return l.starts_with(m) && (l.size() == 3 || l[3] == ' ' || l[3] == '\t' || l[3] == '\r');
    };
    const std::size_t first = l.find_first_not_of(" \t\r");
    const bool blank = first == std::string_view::npos || l[first] == '#';
    if (marker("---")) {
      if (content || ended) {
        return Status::Invalid(fmt::format(
            "line {}: a scenario is one YAML document, this file has more (---)", line));
      }
      content = l.find_first_not_of(" \t\r", 3) != std::string_view::npos &&
                l[l.find_first_not_of(" \t\r", 3)] != '#';
    } else if (marker("...")) {
      ended = true;
    } else if (!blank && !(l.starts_with("%") && !content)) {
      if (ended) {
        return Status::Invalid(fmt::format(
            "line {}: a scenario is one YAML document, this file has more (...)", line));
      }
      content = true;
    }
    start = end + 1;
  }
  return {};
}

Status ApplyScenarioYaml(std::string_view text, Scenario* scenario) {
  if (Status problem = CheckShape(text); !problem.ok()) return problem;
  if (Status problem = CheckOneDocument(text); !problem.ok()) return problem;
  YAML::Node root;
  try {
    root = YAML::Load(std::string(text));
  } catch (const YAML::Exception& e) {
    return Status::Invalid(fmt::format("line {}: malformed YAML: {}", e.mark.line + 1, e.msg));
  }
  if (root.IsNull()) return Validate(*scenario);  // an empty file changes nothing
  if (!root.IsMap()) return Status::Invalid(At(root) + "expected a mapping of scenario parameters");
  Scenario updated = *scenario;
  std::set<std::string> seen;
  Status problem;
  try {
    problem = ApplyMapping(root, "", &updated, &seen);
  } catch (const YAML::Exception& e) {
    problem = Status::Invalid(fmt::format("line {}: malformed YAML: {}", e.mark.line + 1, e.msg));
  }
  if (problem.ok()) problem = Validate(updated);
  if (problem.ok()) *scenario = updated;
  return problem;
}

Status ApplyOverride(std::string_view key, std::string_view value, Scenario* scenario) {
  if (key == kManoeuvreLogKey) return SetManoeuvreLog(value, scenario);
  const ParameterInfo* param = FindParameter(key);
  if (param == nullptr) return Status::Invalid(fmt::format("{}: unknown parameter", Echo(key)));
  double parsed = 0.0;
  if (Status problem = ParseValue(*param, value, &parsed); !problem.ok()) {
    return problem.WithContext(key);
  }
  param->set(*scenario, parsed);
  return {};
}

std::string ManoeuvreLogDigest(const ManoeuvreLog& log) {
  std::uint64_t h = Fnv1a("manoeuvre log");
  const auto add = [&](const std::vector<double>& v) {
    h = Fnv1a(std::string_view(reinterpret_cast<const char*>(v.data()), v.size() * sizeof(double)),
              h ^ v.size());
  };
  add(log.t);
  for (const auto& p : log.pos) add(p);
  for (const auto& v : log.vel) add(v);
  return fmt::format("{:016x}", h);
}

std::string ScenarioHash(const Scenario& scenario) {
  return HashText(ScenarioToYaml(scenario));
}

std::vector<std::string> DifferingKeys(const Scenario& a, const Scenario& b) {
  std::vector<std::string> keys;
  for (const ParameterInfo& p : ScenarioParameters()) {
    if (p.get(a) != p.get(b)) keys.emplace_back(p.key);
  }
  return keys;
}

namespace {

std::vector<std::string_view> KeyParts(std::string_view key) {
  std::vector<std::string_view> parts;
  for (std::size_t start = 0;;) {
    const std::size_t dot = key.find('.', start);
    parts.push_back(key.substr(start, dot - start));
    if (dot == std::string_view::npos) return parts;
    start = dot + 1;
  }
}

// The parameters with every mapping's keys together: each key sorts by where each of its mappings
// first appears, then by its own place. The library's table is written that way already; a
// setting a part adds later (follower.<law>.<setting>) joins its mapping instead of opening it
// twice, which YAML refuses.
std::vector<const ParameterInfo*> GroupedByMapping(std::span<const ParameterInfo> table) {
  std::map<std::string_view, std::size_t> first;  // a mapping's key prefix → its first row
  std::vector<std::pair<std::vector<std::size_t>, const ParameterInfo*>> rows;
  for (std::size_t i = 0; i < table.size(); ++i) {
    const std::string_view key = table[i].key;
    std::vector<std::size_t> order;
    for (std::size_t dot = key.find('.'); dot != std::string_view::npos;
         dot = key.find('.', dot + 1)) {
      order.push_back(first.emplace(key.substr(0, dot), i).first->second);
    }
    order.push_back(i);
    rows.emplace_back(std::move(order), &table[i]);
  }
  std::sort(rows.begin(), rows.end(),
            [](const auto& a, const auto& b) { return a.first < b.first; });
  std::vector<const ParameterInfo*> out;
  for (const auto& row : rows) out.push_back(row.second);
  return out;
}

}  // namespace

std::string ScenarioToYaml(const Scenario& scenario) {
  std::string out =
      "# tandemtune scenario. Every key is optional; the schema with units and valid ranges is\n"
      "# docs/scenario.md (or `tandemtune scenario --schema`).\n";
  std::vector<std::string_view> open;  // the mapping levels written so far
  for (const ParameterInfo* row : GroupedByMapping(ScenarioParameters())) {
    const ParameterInfo& p = *row;
    const std::vector<std::string_view> parts = KeyParts(p.key);
    std::size_t common = 0;
    while (common < open.size() && common + 1 < parts.size() && open[common] == parts[common]) {
      ++common;
    }
    open.resize(common);
    for (std::size_t level = common; level + 1 < parts.size(); ++level) {
      out += fmt::format("{:{}}{}:\n", "", 2 * level, parts[level]);
      open.push_back(parts[level]);
    }
    const std::string unit = p.unit.empty() || p.unit == "-" ? "" : fmt::format("[{}] ", p.unit);
    out += fmt::format("{:{}}{}: {}  # {}{}\n", "", 2 * (parts.size() - 1), parts.back(),
                       FormatValue(p, p.get(scenario)), unit, p.description);
    const ManoeuvreParams& m = scenario.manoeuvre;
    if (p.key == "manoeuvre.log_start" && !m.log.empty()) {
      // Single-quoted (a quote doubled); the samples' digest makes the hash the log's.
      std::string quoted;
      for (const char c : m.log) quoted += c == '\'' ? std::string("''") : std::string(1, c);
      out += fmt::format("  log: '{}'  # the CSV kind logged flies{}\n", quoted,
                         m.log_data ? fmt::format(" ({} samples, digest {})", m.log_data->t.size(),
                                                  ManoeuvreLogDigest(*m.log_data))
                                    : std::string());
    }
  }
  return out;
}

}  // namespace tandemtune
