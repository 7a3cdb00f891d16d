#include "tandemtune/engine/grid_request.hpp"

#include <fmt/format.h>

#include <algorithm>

#include "tandemtune/core/composition.hpp"
#include "tandemtune/core/text.hpp"
#include "tandemtune/engine/jobs.hpp"
#include "tandemtune/optimize/table.hpp"

namespace tandemtune {

Status ParseAxisText(std::string_view name, const ParameterInfo& param, std::string_view text,
                     std::vector<double>* values, std::vector<std::string>* warnings) {
  std::string warning;
  const Status problem = ParseAxisValues(param, text, values, &warning);
  if (!problem.ok()) return Status::Invalid(fmt::format("{}: {}", name, problem.message()));
  if (!warning.empty()) warnings->push_back(fmt::format("{}: {}", name, warning));
  return {};
}

Status ParseKeyAxisText(std::string_view name, std::string_view text, const ParameterInfo** param,
                        std::vector<double>* values, std::vector<std::string>* warnings) {
  const std::size_t eq = text.find('=');
  if (eq == std::string_view::npos || eq == 0) {
    return Status::Invalid(fmt::format("{}: expected key=values, got '{}'", name, Echo(text)));
  }
  const std::string_view key = text.substr(0, eq);
  *param = FindParameter(key);
  if (*param == nullptr) {
    return Status::Invalid(fmt::format("{} {}: unknown parameter", name, Echo(key)));
  }
  return ParseAxisText(fmt::format("{} {}", name, key), **param, text.substr(eq + 1), values,
                       warnings);
}

Status ParseAxis(std::string_view name, const ParameterInfo& param, const AxisValues& given,
                 std::vector<double>* values, std::vector<std::string>* warnings) {
  if (!given.given_as_numbers) return ParseAxisText(name, param, given.text, values, warnings);
  *values = given.numbers;
  if (Status problem = CheckAxisValues(param, *values); !problem.ok()) {
    return Status::Invalid(fmt::format("{}: {}", name, problem.message()));
  }
  return {};
}

std::string KeyedAxis::Key() const {
  return values ? key : text.substr(0, text.find('='));
}

Status ParseKeyAxis(std::string_view name, const KeyedAxis& given, const ParameterInfo** param,
                    std::vector<double>* values, std::vector<std::string>* warnings) {
  if (!given.values) return ParseKeyAxisText(name, given.text, param, values, warnings);
  *param = FindParameter(given.key);
  if (*param == nullptr) {
    return Status::Invalid(fmt::format("{} {}: unknown parameter", name, Echo(given.key)));
  }
  return ParseAxis(fmt::format("{} {}", name, given.key), **param, *given.values, values, warnings);
}

const char* DefaultMasses(Coupling coupling) {
  return HasBeam(coupling) ? kDefaultBeamMasses : kDefaultMasses;
}

namespace {

// One line about the input `field` (by, masses, gain, pz, sweep), named by its field.
Status About(std::string_view field, std::string message) {
  return Status::Invalid(std::move(message)).WithField(field);
}

// The scheduling variable and the gain with their values, from by/masses and gain/pz.
Status RequestedAxes(const Scenario& base, const GridRequest& r, SweepAxis* s, SweepAxis* g,
                     std::vector<std::string>* warnings) {
  const std::string by = Field("by"), masses = Field("masses"), gain = Field("gain"),
                    pz = Field("pz");
  if (r.by && r.masses) {
    return About("by", fmt::format("{} and {} both give the scheduling variable", by, masses));
  }
  if (!r.gain.empty() && r.pz) {
    return About("gain", fmt::format("{} and {} both give the gain", gain, pz));
  }
  if (r.by) {
    if (Status p = ParseKeyAxis(by, *r.by, &s->param, &s->values, warnings); !p.ok()) {
      return p.WithField("by");
    }
  } else {
    s->param = r.expect_by != nullptr ? r.expect_by : FindParameter("payload.mass");
    if (s->param->key != "payload.mass" && r.masses) {
      return Status::InvalidField(
          "masses", fmt::format("the scheduling variable is {}; use {}", s->param->key, by));
    }
    const bool on_mass = s->param->key == "payload.mass";
    if (Status p = ParseAxis(on_mass ? masses : by, *s->param,
                             r.masses.value_or(r.default_masses == kDefaultMasses
                                                   ? DefaultMasses(base.simulation.coupling)
                                                   : r.default_masses),
                             &s->values, warnings);
        !p.ok()) {
      return p.WithField(on_mass ? "masses" : "by");
    }
  }
  if (!r.gain.empty()) {
    if (Status p = ParseKeyAxis(gain, r.gain[0], &g->param, &g->values, warnings); !p.ok()) {
      return p.WithField("gain");
    }
  } else {
    g->param = r.expect_gain != nullptr ? r.expect_gain : FindParameter("follower.p_z");
    if (g->param->key != "follower.p_z") {
      if (r.pz) {
        return Status::InvalidField("pz",
                                    fmt::format("the gain is {}; use {}", g->param->key, gain));
      }
      // Only P_Z has a default grid; the per-value optimum of any other gain is searched over
      // the grid the user gives (the table's, as a rule).
      return Status::InvalidField(
          "gain", fmt::format("give the grid of {} to search the per-value optimum over, as {} "
                              "{}=a:step:b (the table's)",
                              g->param->key, gain, g->param->key));
    }
    if (Status p = ParseAxis(pz, *g->param, r.pz.value_or(kDefaultGains), &g->values, warnings);
        !p.ok()) {
      return p.WithField("pz");
    }
  }
  if (r.expect_by != nullptr && s->param != r.expect_by) {
    return About(
        "by", fmt::format("{} {}: the model schedules on {}", by, s->param->key, r.expect_by->key));
  }
  if (r.expect_gain != nullptr && g->param != r.expect_gain) {
    return About("gain", fmt::format("{} {}: the model schedules {}", gain, g->param->key,
                                     r.expect_gain->key));
  }
  return {};
}

// A model of several gains: the request with one grid per gain, in the model's order.
Status OrderModelGains(const GridRequest& r, GridRequest* ordered) {
  const std::string gain = Field("gain");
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
      return About("gain", fmt::format("{} {}: the model does not schedule it", gain, Echo(key)));
    }
    std::optional<KeyedAxis>& slot = axes[static_cast<std::size_t>(at - expected.begin())];
    if (slot) return About("gain", fmt::format("{} {}: given twice", gain, key));
    slot = axis;
  }
  KeyedAxes ordered_gains;
  for (std::size_t i = 0; i < expected.size(); ++i) {
    // Only P_Z has a default grid, as for a model of one gain.
    if (!axes[i] && expected[i]->key == "follower.p_z") {
      axes[i] = KeyedAxis(fmt::format("follower.p_z={}", kDefaultGains));
    }
    if (!axes[i]) {
      return Status::InvalidField(
          "gain", fmt::format("give the grid of {} to search the per-value optimum over, as {} "
                              "{}=a:step:b (the table's); the model schedules {} gains",
                              expected[i]->key, gain, expected[i]->key, expected.size()));
    }
    ordered_gains.push_back(std::move(*axes[i]));
  }
  *ordered = r;
  ordered->gain = std::move(ordered_gains);
  ordered->pz.reset();
  ordered->expect_gain = nullptr;
  ordered->expect_more_gains.clear();
  return {};
}

}  // namespace

Status MakeRequestedGrid(const Scenario& base, const GridRequest& request, SweepGrid* grid,
                         std::vector<std::string>* warnings) {
  GridRequest ordered;
  if (!request.expect_more_gains.empty()) {
    if (Status p = OrderModelGains(request, &ordered); !p.ok()) return p;
  }
  const GridRequest& r = request.expect_more_gains.empty() ? request : ordered;
  const std::string gain = Field("gain"), sweep = Field("sweep");
  SweepAxis s, g;
  if (Status p = RequestedAxes(base, r, &s, &g, warnings); !p.ok()) return p;
  const std::string gain_flag =
      !r.gain.empty() ? fmt::format("{} {}", gain, g.param->key) : Field("pz");
  if (r.gain.size() > 1 && (!r.table || r.expect_gain != nullptr)) {
    return About(
        "gain", fmt::format("{}: only table takes several gains (sweep further parameters with {})",
                            gain, sweep));
  }
  std::string problem;
  if (r.table && r.gain.size() > 1) {  // docs/optimize.md: several gains, refined jointly
    std::vector<SweepAxis> all = {std::move(g)};
    for (std::size_t i = 1; i < r.gain.size(); ++i) {
      SweepAxis more;
      if (Status p = ParseKeyAxis(gain, r.gain[i], &more.param, &more.values, warnings); !p.ok()) {
        return p.WithField("gain");
      }
      all.push_back(std::move(more));
    }
    problem = MakeTableGrid(*s.param, std::move(s.values), all, grid, gain).message();
  } else if (r.table) {
    problem =
        MakeTableGrid(*s.param, std::move(s.values), *g.param, std::move(g.values), grid, gain_flag)
            .message();
  } else {
    if (s.param == g.param) {
      return About("gain", fmt::format("{}: the gain cannot also be {}", gain, Field("by")));
    }
    problem = grid->AddAxis(std::move(s)).message();
    if (problem.empty()) problem = grid->AddAxis(std::move(g)).message();
  }
  if (!problem.empty()) return Status::Invalid(problem);
  for (const KeyedAxis& text : r.sweeps) {
    SweepAxis axis;
    if (Status p = ParseKeyAxis(sweep, text, &axis.param, &axis.values, warnings); !p.ok()) {
      return p.WithField("sweep");
    }
    if (axis.param == grid->axes()[0].param || axis.param == grid->axes()[1].param) {
      return About("sweep", fmt::format("{} {}: use {}", sweep, axis.param->key,
                                        axis.param == grid->axes()[0].param
                                            ? fmt::format("{} or {}", Field("masses"), Field("by"))
                                            : fmt::format("{} or {}", Field("pz"), gain)));
    }
    problem = grid->AddAxis(std::move(axis)).message();
    if (!problem.empty()) return About("sweep", fmt::format("{} {}", sweep, problem));
  }
  if (r.memory_limit_bytes > 0) {
    if (Status p = CheckMemory("grid", JobMemoryBytes(grid->size()), r.memory_limit_bytes);
        !p.ok()) {
      return p;
    }
  }
  problem = grid->ValidatePoints(base).message();
  if (!problem.empty()) return Status::Invalid(fmt::format("grid: {}", problem));
  return {};
}

}  // namespace tandemtune
