#include "tandemtune/engine/grid_request.hpp"

#include <fmt/format.h>

#include <algorithm>

#include "tandemtune/core/composition.hpp"
#include "tandemtune/core/text.hpp"
#include "tandemtune/engine/jobs.hpp"
#include "tandemtune/optimize/table.hpp"

namespace tandemtune {

std::string ParseAxisText(std::string_view name, const ParameterInfo& param, std::string_view text,
                          std::vector<double>* values, std::vector<std::string>* warnings) {
  std::string warning;
  const Status problem = ParseAxisValues(param, text, values, &warning);
  if (!problem.ok()) return fmt::format("{}: {}", name, problem.message());
  if (!warning.empty()) warnings->push_back(fmt::format("{}: {}", name, warning));
  return "";
}

std::string ParseKeyAxisText(std::string_view name, std::string_view text,
                             const ParameterInfo** param, std::vector<double>* values,
                             std::vector<std::string>* warnings) {
  const std::size_t eq = text.find('=');
  if (eq == std::string_view::npos || eq == 0) {
    return fmt::format("{}: expected key=values, got '{}'", name, Echo(text));
  }
  const std::string_view key = text.substr(0, eq);
  *param = FindParameter(key);
  if (*param == nullptr) return fmt::format("{} {}: unknown parameter", name, Echo(key));
  return ParseAxisText(fmt::format("{} {}", name, key), **param, text.substr(eq + 1), values,
                       warnings);
}

std::string ParseAxis(std::string_view name, const ParameterInfo& param, const AxisValues& given,
                      std::vector<double>* values, std::vector<std::string>* warnings) {
  if (!given.given_as_numbers) return ParseAxisText(name, param, given.text, values, warnings);
  *values = given.numbers;
  if (Status problem = CheckAxisValues(param, *values); !problem.ok()) {
    return fmt::format("{}: {}", name, problem.message());
  }
  return "";
}

std::string KeyedAxis::Key() const {
  return values ? key : text.substr(0, text.find('='));
}

std::string ParseKeyAxis(std::string_view name, const KeyedAxis& given, const ParameterInfo** param,
                         std::vector<double>* values, std::vector<std::string>* warnings) {
  if (!given.values) return ParseKeyAxisText(name, given.text, param, values, warnings);
  *param = FindParameter(given.key);
  if (*param == nullptr) return fmt::format("{} {}: unknown parameter", name, Echo(given.key));
  return ParseAxis(fmt::format("{} {}", name, given.key), **param, *given.values, values, warnings);
}

const char* DefaultMasses(Coupling coupling) {
  return HasBeam(coupling) ? kDefaultBeamMasses : kDefaultMasses;
}

namespace {

// The scheduling variable and the gain with their values, from by/masses and gain/pz.
std::string RequestedAxes(const Scenario& base, const GridRequest& r, SweepAxis* s, SweepAxis* g,
                          std::vector<std::string>* warnings) {
  const GridNames& n = r.names;
  if (r.by && r.masses) {
    return fmt::format("{} and {} both give the scheduling variable", n.by, n.masses);
  }
  if (!r.gain.empty() && r.pz) return fmt::format("{} and {} both give the gain", n.gain, n.pz);
  if (r.by) {
    if (std::string p = ParseKeyAxis(n.by, *r.by, &s->param, &s->values, warnings); !p.empty()) {
      return p;
    }
  } else {
    s->param = r.expect_by != nullptr ? r.expect_by : FindParameter("payload.mass");
    if (s->param->key != "payload.mass" && r.masses) {
      return fmt::format("{}: the scheduling variable is {}; use {}", n.masses, s->param->key,
                         n.by);
    }
    if (std::string p = ParseAxis(s->param->key == "payload.mass" ? n.masses : n.by, *s->param,
                                  r.masses.value_or(r.default_masses == kDefaultMasses
                                                        ? DefaultMasses(base.simulation.coupling)
                                                        : r.default_masses),
                                  &s->values, warnings);
        !p.empty()) {
      return p;
    }
  }
  if (!r.gain.empty()) {
    if (std::string p = ParseKeyAxis(n.gain, r.gain[0], &g->param, &g->values, warnings);
        !p.empty()) {
      return p;
    }
  } else {
    g->param = r.expect_gain != nullptr ? r.expect_gain : FindParameter("follower.p_z");
    if (g->param->key != "follower.p_z") {
      if (r.pz) return fmt::format("{}: the gain is {}; use {}", n.pz, g->param->key, n.gain);
      // Only P_Z has a default grid; the per-value optimum of any other gain is searched over
      // the grid the user gives (the table's, as a rule).
      return fmt::format(
          "{}: give the grid of {} to search the per-value optimum over, as {} {}=a:step:b (the "
          "table's)",
          n.gain, g->param->key, n.gain, g->param->key);
    }
    if (std::string p =
            ParseAxis(n.pz, *g->param, r.pz.value_or(kDefaultGains), &g->values, warnings);
        !p.empty()) {
      return p;
    }
  }
  if (r.expect_by != nullptr && s->param != r.expect_by) {
    return fmt::format("{} {}: the model schedules on {}", n.by, s->param->key, r.expect_by->key);
  }
  if (r.expect_gain != nullptr && g->param != r.expect_gain) {
    return fmt::format("{} {}: the model schedules {}", n.gain, g->param->key, r.expect_gain->key);
  }
  return "";
}

}  // namespace

namespace {

// A model of several gains: the request with one grid per gain, in the model's order.
std::string OrderModelGains(const GridRequest& r, GridRequest* ordered) {
  const GridNames& n = r.names;
  std::vector<const ParameterInfo*> expected = {r.expect_gain};
  expected.insert(expected.end(), r.expect_more_gains.begin(), r.expect_more_gains.end());
  std::vector<std::optional<KeyedAxis>> axes(expected.size());
  KeyedAxes given = r.gain;
  if (r.pz) given.emplace_back("follower.p_z", *r.pz);
  for (const KeyedAxis& axis : given) {
    const std::string key = axis.Key();
    const auto at = std::find_if(expected.begin(), expected.end(),
                                 [&](const ParameterInfo* p) { return p->key == key; });
    if (at == expected.end()) {
      return fmt::format("{} {}: the model does not schedule it", n.gain, Echo(key));
    }
    std::optional<KeyedAxis>& slot = axes[static_cast<std::size_t>(at - expected.begin())];
    if (slot) return fmt::format("{} {}: given twice", n.gain, key);
    slot = axis;
  }
  KeyedAxes ordered_gains;
  for (std::size_t i = 0; i < expected.size(); ++i) {
    // Only P_Z has a default grid, as for a model of one gain.
    if (!axes[i] && expected[i]->key == "follower.p_z") {
      axes[i] = KeyedAxis(fmt::format("follower.p_z={}", kDefaultGains));
    }
    if (!axes[i]) {
      return fmt::format(
          "{}: give the grid of {} to search the per-value optimum over, as {} {}=a:step:b (the "
          "table's); the model schedules {} gains",
          n.gain, expected[i]->key, n.gain, expected[i]->key, expected.size());
    }
    ordered_gains.push_back(std::move(*axes[i]));
  }
  *ordered = r;
  ordered->gain = std::move(ordered_gains);
  ordered->pz.reset();
  ordered->expect_gain = nullptr;
  ordered->expect_more_gains.clear();
  return "";
}

}  // namespace

std::string MakeRequestedGrid(const Scenario& base, const GridRequest& request, SweepGrid* grid,
                              std::vector<std::string>* warnings) {
  GridRequest ordered;
  if (!request.expect_more_gains.empty()) {
    if (std::string p = OrderModelGains(request, &ordered); !p.empty()) return p;
  }
  const GridRequest& r = request.expect_more_gains.empty() ? request : ordered;
  const GridNames& n = r.names;
  SweepAxis s, g;
  if (std::string p = RequestedAxes(base, r, &s, &g, warnings); !p.empty()) return p;
  const std::string gain_flag = !r.gain.empty() ? fmt::format("{} {}", n.gain, g.param->key) : n.pz;
  if (r.gain.size() > 1 && (!r.table || r.expect_gain != nullptr)) {
    return fmt::format("{}: only table takes several gains (sweep further parameters with {})",
                       n.gain, n.sweep);
  }
  std::string problem;
  if (r.table && r.gain.size() > 1) {  // docs/optimize.md: several gains, refined jointly
    std::vector<SweepAxis> all = {std::move(g)};
    for (std::size_t i = 1; i < r.gain.size(); ++i) {
      SweepAxis more;
      if (std::string p = ParseKeyAxis(n.gain, r.gain[i], &more.param, &more.values, warnings);
          !p.empty()) {
        return p;
      }
      all.push_back(std::move(more));
    }
    problem = MakeTableGrid(*s.param, std::move(s.values), all, grid, n.gain).message();
  } else if (r.table) {
    problem =
        MakeTableGrid(*s.param, std::move(s.values), *g.param, std::move(g.values), grid, gain_flag)
            .message();
  } else {
    if (s.param == g.param) return fmt::format("{}: the gain cannot also be {}", n.gain, n.by);
    problem = grid->AddAxis(std::move(s)).message();
    if (problem.empty()) problem = grid->AddAxis(std::move(g)).message();
  }
  if (!problem.empty()) return problem;
  for (const KeyedAxis& text : r.sweeps) {
    SweepAxis axis;
    if (std::string p = ParseKeyAxis(n.sweep, text, &axis.param, &axis.values, warnings);
        !p.empty()) {
      return p;
    }
    if (axis.param == grid->axes()[0].param || axis.param == grid->axes()[1].param) {
      return fmt::format("{} {}: use {}", n.sweep, axis.param->key,
                         axis.param == grid->axes()[0].param
                             ? fmt::format("{} or {}", n.masses, n.by)
                             : fmt::format("{} or {}", n.pz, n.gain));
    }
    problem = grid->AddAxis(std::move(axis)).message();
    if (!problem.empty()) return fmt::format("{} {}", n.sweep, problem);
  }
  if (r.memory_limit_bytes > 0) {
    problem = MemoryProblem("grid", JobMemoryBytes(grid->size()), r.memory_limit_bytes);
    if (!problem.empty()) return problem;
  }
  problem = grid->ValidatePoints(base).message();
  if (!problem.empty()) return fmt::format("grid: {}", problem);
  return "";
}

}  // namespace tandemtune
