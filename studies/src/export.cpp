#include "tandemtune/studies/export.hpp"

#include <fmt/format.h>

#include "tandemtune/core/text.hpp"
#include "tandemtune/engine/acceptance.hpp"
#include "tandemtune/studies/controller_export.hpp"

namespace tandemtune {

Status ExportJob::Validate() const {
  if (!header && !fis && !fll && !controller) {
    return Status::Invalid(fmt::format("export: give at least one of {}, {}, {}, {}",
                                       Field("header"), Field("fis"), Field("fll"),
                                       Field("controller")));
  }
  if (name) {
    ExportOptions options;
    options.name = *name;
    if (Status p = options.Validate(); !p.ok()) return p;
  }
  return {};
}

ExportJobResult RunExportJob(const ExportJob& job) {
  ExportJobResult out;
  if (out.status = job.Validate(); !out.status.ok()) return out;
  const auto refuse = [&out](Status status) {
    out.status = std::move(status);
    return std::move(out);
  };
  ScheduleSet set = job.model;
  if (job.acceptance_file) {  // the outcome of this model's validation, checked to be this model's
    AcceptanceSummary verdict;
    if (std::string p = ParseAcceptanceSummary(job.acceptance_text, &verdict); !p.empty()) {
      return refuse(Status::InvalidField("acceptance",
                                         fmt::format("{}: {}", EchoPath(*job.acceptance_file), p)));
    }
    if (verdict.model_hash != ModelHash(set)) {
      return refuse(Status::InvalidField(
          "acceptance", fmt::format("{} is the validation of another model (its hash {}, {}'s {})",
                                    EchoPath(*job.acceptance_file), Echo(verdict.model_hash),
                                    EchoPath(job.model_file), ModelHash(set))));
    }
    // Every gain carries the same provenance (ScheduleSet::Check).
    for (ScheduleModel& g : set.gains) {
      g.provenance.acceptance =
          AcceptanceHeadline(verdict, g.input_key == "payload.mass" ? "masses" : "values");
    }
  }
  ExportOptions options;
  options.single_precision = job.single_precision;
  options.name = job.name.value_or(DefaultScheduleName(set));
  if (Status p = SetNanOutputs(set, job.nan_outputs, Field("nan_output"), &options); !p.ok()) {
    return refuse(p);
  }
  if (job.fis) {
    if (Status p = FisUnsupported(set); !p.ok()) {
      return refuse(Status::InvalidField("fis", p.message()));
    }
  }
  if (job.controller) {
    ControllerExportOptions law;
    law.rate_hz = job.rate_hz;
    law.single_precision = job.single_precision;
    if (job.name) law.name = *job.name;
    std::string text;
    if (const ControllerExportProblem p = ExportController(job.scenario, set, law, &text)) {
      // The request's fields: the controller's rate, its name, the model, else the scenario.
      return refuse(Status::InvalidField(
          p.field == "rate_hz" || p.field == "name" || p.field == "model" ? p.field : "scenario",
          p.message));
    }
    if (job.rate_hz < RecommendedControllerRate(job.scenario)) {
      out.warnings.push_back(
          fmt::format("{} {} Hz leaves the law's fastest filter fewer than two samples per time "
                      "constant; {:.4g} Hz or more keeps its discretisation close to the "
                      "continuous law (docs/controller.md)",
                      Field("rate_hz"), job.rate_hz, RecommendedControllerRate(job.scenario)));
    }
    out.files.emplace_back("controller", std::move(text));
  }
  if (job.header) out.files.emplace_back("header", ExportCppHeader(set, options));
  if (job.fis) out.files.emplace_back("fis", ExportFis(set, options));
  if (job.fll) out.files.emplace_back("fll", ExportFll(set, options));
  return out;
}

}  // namespace tandemtune
