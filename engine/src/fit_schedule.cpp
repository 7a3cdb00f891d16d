#include "tandemtune/engine/fit_schedule.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>

#include "tandemtune/core/internal/hash.hpp"
#include "tandemtune/core/scenario_yaml.hpp"
#include "tandemtune/core/text.hpp"
#include "tandemtune/engine/csv_tables.hpp"
#include "tandemtune/fit/form_fit.hpp"

namespace tandemtune {

Status FitScheduleRequest::Validate() const {
  return options.ValidateSmoothing();
}

FitScheduleResult FitSchedule(FitScheduleRequest request) {
  FitScheduleResult result;
  if (result.status = request.Validate(); !result.status.ok()) return result;
  const std::string name = Echo(request.table_file);
  AdaptationTable table;
  if (Status p = ParseAdaptationTable(request.table_text, &table); !p.ok()) {
    result.status = Status::Invalid(fmt::format("{}: {}", name, p.message()));
    return result;
  }
  for (const std::string& w : table.warnings) result.warnings.push_back(name + ": " + w);
  // Every row at_bound: no optimum to fit, and the way out is the gain grid, not the rules.
  if (!request.keep_at_bound && !table.by.empty() && table.at_bound.size() == table.by.size() &&
      std::all_of(table.at_bound.begin(), table.at_bound.end(), [](bool b) { return b; })) {
    const auto [lo, hi] = std::minmax_element(table.gains.begin(), table.gains.end());
    result.status = Status::Invalid(fmt::format(
        "{}: every row is at_bound: each optimum lies at or beyond an end of the gain range ({} "
        "{}), so the table holds bounds, not optima; widen the gain grid past that end, or fit the "
        "bounds with {}",
        name,
        *lo == *hi ? fmt::format("all {} at {}", table.by.size(), *lo)
                   : fmt::format("from {} to {}", *lo, *hi),
        table.output->unit, Field("keep_at_bound")));
    return result;
  }
  if (std::string w = HandleAtBoundRows(&table, request.keep_at_bound); !w.empty()) {
    result.warnings.push_back(name + ": " + w);
  }
  if (Status p = request.options.Validate(table.by.size());
      !p.ok() && request.form.form == ScheduleForm::kTs) {
    result.status = p;
    return result;
  }
  TsProvenance& provenance = request.options.provenance;
  provenance.table_file = request.table_file;
  provenance.table_hash = HashText(request.table_text);
  if (request.scenario != nullptr) {
    provenance.scenario_file = request.scenario_file;
    provenance.scenario_hash = ScenarioHash(*request.scenario);
    provenance.metric = ToString(request.scenario->tuning.metric);
    const Scenario& s = *request.scenario;
    provenance.coupling = ToString(s.simulation.coupling);
    provenance.law = ToString(s.follower.law);
    provenance.grip = s.simulation.coupling == Coupling::kPhysical ? ToString(s.grip.kind) : "";
    provenance.objective = ObjectiveLabel(s.tuning);
  }
  const FormSpec& form = request.form;
  std::vector<const ParameterInfo*> outputs = {table.output};
  std::vector<const std::vector<double>*> columns = {&table.gains};
  for (std::size_t k = 0; k < table.more_outputs.size(); ++k) {
    outputs.push_back(table.more_outputs[k]);
    columns.push_back(&table.more_gains[k]);
  }
  // (M35) holds for the follower's vertical gain over the payload mass, with the scenario's
  // constants.
  AnalyticLaw law;
  if (form.form == ScheduleForm::kAnalytic) {
    if (table.input->key != "payload.mass" || outputs.size() != 1 ||
        outputs[0]->key != "follower.p_z") {
      result.status = Status::Invalid(fmt::format(
          "{} analytic: the law is one of follower.p_z over payload.mass; {} schedules {} "
          "over {}",
          Field("form"), name,
          outputs.size() == 1 ? outputs[0]->key : fmt::format("{} gains", outputs.size()),
          table.input->key));
      return result;
    }
    if (request.scenario == nullptr) {
      result.status = Status::Invalid(fmt::format(
          "{} analytic: needs the scenario the table was tuned for ({} or {}): the law takes its "
          "kF, g and vehicle mass",
          Field("form"), Field("scenario"), Field("set")));
      return result;
    }
    law.thrust_constant = request.scenario->vehicle.thrust_constant;
    law.gravity = request.scenario->gravity;
    law.vehicle_mass = request.scenario->vehicle.mass;
    law.payload_share = 0.5;  // the follower carries half the beam's weight at hover
  }
  for (std::size_t k = 0; k < outputs.size(); ++k) {
    ScheduleModel m;
    m.provenance = provenance;
    // The table's gain range: no output of the schedule leaves what some row of it needed.
    const auto [lo, hi] = std::minmax_element(columns[k]->begin(), columns[k]->end());
    m.output_min = *lo;
    m.output_max = *hi;
    Status problem;
    if (form.form == ScheduleForm::kTs) {
      bool begun = false;
      TsFitOptions options = request.options;
      if (request.progress != nullptr) {
        const std::string label =
            outputs.size() == 1 ? std::string("fit") : "fit " + ShortName(outputs[k]->key);
        options.progress = [&, label, last = std::size_t{0}](std::size_t done,
                                                             std::size_t total) mutable {
          if (!begun) request.progress->Begin(label, total, 0, "Ceres starts");
          begun = true;
          for (; last < done; ++last) request.progress->Advance();
        };
      }
      problem = FitTsModel(table.by, *columns[k], options, &m);
      if (begun) request.progress->End();
    } else {
      problem = FitLinearForm(table.by, *columns[k], form, law, &m);
    }
    if (!problem.ok()) {
      result.status =
          Status::Invalid(outputs.size() == 1 ? fmt::format("{}: {}", name, problem.message())
                                              : fmt::format("{}: {}: {}", name, outputs[k]->key,
                                                            problem.message()));
      return result;
    }
    m.input_key = table.input->key;
    m.input_unit = table.input->unit;
    m.output_key = outputs[k]->key;
    m.output_unit = outputs[k]->unit;
    result.set.gains.push_back(std::move(m));
  }
  return result;
}

std::string FitReport(const ScheduleModel& model, std::string_view table_name) {
  const TsFitReport& f = model.fit;
  const std::string of = model.output_key == "follower.p_z" && model.input_key == "payload.mass"
                             ? std::string()
                             : fmt::format(" of {} on {}", model.output_key, model.input_key);
  if (model.form != ScheduleForm::kTs) {
    const std::string what =
        model.form == ScheduleForm::kAnalytic
            ? fmt::format("analytic, kappa = {:.6f}", model.law.kappa)
            : fmt::format("{}, {} parameters", ToString(model.Spec()), model.Parameters());
    return fmt::format(
        "fit: {}{} on {} points of {}, domain [{}, {}] {}\n"
        "training RMSE   {:.4f} {}\n"
        "max |error|     {:.4f} {}\n"
        "LOO RMSE        {:.4f} {} ({})\n"
        "solver          {}\n",
        what, of, f.points, table_name, model.domain_min, model.domain_max, model.input_unit,
        f.rmse, model.output_unit, f.max_abs_error, model.output_unit, f.loo_rmse,
        model.output_unit,
        f.loo_method == "press" ? "closed form" : "not computed: a point alone sets a parameter",
        f.termination);
  }
  return fmt::format(
      "fit: {} rules ({}){} on {} points of {}, domain [{}, {}] {}\n"
      "training RMSE   {:.4f} {}\n"
      "max |error|     {:.4f} {}\n"
      "LOO RMSE        {:.4f} {} ({})\n"
      "Ceres           {} iterations, {} (best of {} starts)\n",
      model.rules.size(), f.membership, of, f.points, table_name, model.domain_min,
      model.domain_max, model.input_unit, f.rmse, model.output_unit, f.max_abs_error,
      model.output_unit, f.loo_rmse, model.output_unit,
      f.loo_method == "press" ? "closed form, premises fixed"
                              : (f.loo_method == "refit" ? "premises refitted" : "not computed"),
      f.iterations, f.termination, f.starts);
}

std::string DesignPointWarning(const ScheduleModel& model, const Scenario& scenario) {
  const TsProvenance& fitted_for = model.provenance;
  if (fitted_for.scenario_hash.empty() || fitted_for.scenario_hash == ScenarioHash(scenario)) {
    return {};
  }
  return fmt::format(
      "{}: differs from the scenario the model was fitted for ({}, hash {}); this validates the "
      "schedule off its design point",
      Field("scenario"), Echo(fitted_for.scenario_file), fitted_for.scenario_hash);
}

Status ParseFixedGain(const ScheduleModel& model, const std::optional<std::string>& text,
                      double* fixed) {
  const ParameterInfo* gain = FindParameter(model.output_key);
  if (gain == nullptr || FindParameter(model.input_key) == nullptr) {
    return Status::Invalid(fmt::format("the model schedules {} on {}, which are no scenario keys",
                                       Echo(model.output_key), Echo(model.input_key)));
  }
  if (!text && gain->key != "follower.p_z") {
    return Status::InvalidField("fixed",
                                fmt::format("give the fixed {} to compare with", gain->key));
  }
  if (Status p = ParseValue(*gain, text.value_or("200"), fixed); !p.ok()) {
    return Status::InvalidField("fixed", p.message());
  }
  return {};
}

GainSchedule FlownSchedule(const ScheduleSet& set) {
  GainSchedule flown;
  for (const ScheduleModel& g : set.gains) {
    flown.gains.push_back({FindParameter(g.output_key), [&g](double m) { return g.Evaluate(m); }});
  }
  return flown;
}

}  // namespace tandemtune
