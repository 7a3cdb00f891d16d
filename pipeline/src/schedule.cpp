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
  if (std::string p = FitTsModel(table.by, table.gains, request.options, &result.model);
      !p.empty()) {
    result.error = fmt::format("{}: {}", name, p);
    return result;
  }
  result.model.input_key = table.input->key;
  result.model.input_unit = table.input->unit;
  result.model.output_key = table.output->key;
  result.model.output_unit = table.output->unit;
  return result;
}

}  // namespace tandemtune
