#include "tandemtune/schedule.hpp"

#include <fmt/format.h>

#include "tandemtune/hash.hpp"
#include "tandemtune/scenario_yaml.hpp"
#include "tandemtune/tables.hpp"
#include "tandemtune/text.hpp"

namespace tandemtune {

FitScheduleResult FitSchedule(FitScheduleRequest request) {
  FitScheduleResult result;
  const std::string name = Echo(request.table_file);
  AdaptationTable table;
  if (std::string p = ParseAdaptationTable(request.table_text, &table); !p.empty()) {
    result.error = fmt::format("{}: {}", name, p);
    return result;
  }
  for (const std::string& w : table.warnings) result.warnings.push_back(name + ": " + w);
  if (std::string w = HandleAtBoundRows(&table, request.keep_at_bound); !w.empty()) {
    result.warnings.push_back(name + ": " + w);
  }
  if (std::string p = request.options.Validate(table.by.size()); !p.empty()) {
    result.error = "--" + p;
    return result;
  }
  TsProvenance& provenance = request.options.provenance;
  provenance.table_file = request.table_file;
  provenance.table_hash = HashText(request.table_text);
  if (request.scenario != nullptr) {
    provenance.scenario_file = request.scenario_file;
    provenance.scenario_hash = ScenarioHash(*request.scenario);
    provenance.metric = ToString(request.scenario->tuning.metric);
  }
  bool begun = false;
  if (request.progress != nullptr) {
    request.options.progress = [&, last = std::size_t{0}](std::size_t done,
                                                          std::size_t total) mutable {
      if (!begun) request.progress->Begin("fit", total, 0, "Ceres starts");
      begun = true;
      for (; last < done; ++last) request.progress->Advance();
    };
  }
  const std::string problem = FitTsModel(table.by, table.gains, request.options, &result.model);
  if (begun) request.progress->End();
  if (!problem.empty()) {
    result.error = fmt::format("{}: {}", name, problem);
    return result;
  }
  result.model.input_key = table.input->key;
  result.model.input_unit = table.input->unit;
  result.model.output_key = table.output->key;
  result.model.output_unit = table.output->unit;
  return result;
}

std::string FitReport(const TsModel& model, std::string_view table_name) {
  const TsFitReport& f = model.fit;
  return fmt::format(
      "fit: {} rules ({}){} on {} points of {}, domain [{}, {}] {}\n"
      "training RMSE   {:.4f} {}\n"
      "max |error|     {:.4f} {}\n"
      "LOO RMSE        {:.4f} {} ({})\n"
      "Ceres           {} iterations, {} (best of {} starts)\n",
      model.rules.size(), f.membership,
      model.output_key == "follower.p_z" && model.input_key == "payload.mass"
          ? std::string()
          : fmt::format(" of {} on {}", model.output_key, model.input_key),
      f.points, table_name, model.domain_min, model.domain_max, model.input_unit, f.rmse,
      model.output_unit, f.max_abs_error, model.output_unit, f.loo_rmse, model.output_unit,
      f.loo_method == "press" ? "closed form, premises fixed"
                              : (f.loo_method == "refit" ? "premises refitted" : "not computed"),
      f.iterations, f.termination, f.starts);
}

std::string DesignPointWarning(const TsModel& model, const Scenario& scenario,
                               std::string_view flag) {
  const TsProvenance& fitted_for = model.provenance;
  if (fitted_for.scenario_hash.empty() || fitted_for.scenario_hash == ScenarioHash(scenario)) {
    return {};
  }
  return fmt::format(
      "{}: differs from the scenario the model was fitted for ({}, hash {}); this validates the "
      "schedule off its design point",
      flag, Echo(fitted_for.scenario_file), fitted_for.scenario_hash);
}

}  // namespace tandemtune
