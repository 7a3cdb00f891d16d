#include "tandemtune/studies/run_request.hpp"

#include <fmt/format.h>

#include <filesystem>

#include "tandemtune/core/scenario_schema.hpp"
#include "tandemtune/core/text.hpp"
#include "tandemtune/engine/jobs.hpp"
#include "tandemtune/studies/report.hpp"

namespace tandemtune {
namespace {

// The values of the axis `field` of `key`, its warnings kept.
Status Axis(std::string_view field, std::string_view key, const std::string& text,
            std::vector<double>* values, RunPlan* plan) {
  return ParseAxisText(Field(field), *FindParameter(key), text, values, &plan->warnings)
      .WithField(field);
}

// Each name a choice of the schema key it stands for.
template <typename Enum>
Status Choices(std::string_view field, std::string_view key, const std::vector<std::string>& names,
               std::vector<Enum>* out) {
  for (const std::string& name : names) {
    double v = 0.0;
    if (Status p = ParseValue(*FindParameter(key), name, &v); !p.ok()) {
      return Status::InvalidField(field, p.message());
    }
    out->push_back(static_cast<Enum>(static_cast<int>(v)));
  }
  return {};
}

// " <gain> key=range" for each further gain.
std::string MoreGains(const RunRequest& r) {
  std::string out;
  for (const std::string& g : r.gain) out += fmt::format(" {} {}", Field("gain"), ShellQuote(g));
  return out;
}

// The report's recipes: the commands of the run as given, its grids' defaults resolved, in fields
// the report's spellings spell as the front end's flags.
RunRecipe Recipe(const RunRequest& r, const RunPlan& p) {
  const auto flag = [](std::string_view field, const std::string& value) {
    return fmt::format("{} {}", Field(field), ShellQuote(value));
  };
  const std::string scenario = flag("scenario", "scenario.yaml"), masses = flag("masses", p.masses),
                    pz = flag("pz", r.pz), fixed = flag("fixed_pz", r.fixed_pz),
                    validate = flag("validate_masses", p.validate_masses),
                    rules = fmt::format("{} {}", Field("rules"), r.rules),
                    bound = r.keep_at_bound ? " " + Field("keep_at_bound") : "";
  // A table of several gains gives each one's grid with <gain>, P_Z's too.
  const std::string grid =
      r.gain.empty()
          ? fmt::format("{} {}", masses, pz)
          : fmt::format("{} {}{}", masses, flag("gain", "follower.p_z=" + r.pz), MoreGains(r));
  return {
      fmt::format("tandemtune run {} {} {} {}{} {} {} {}{}", scenario, flag("out", "reproduced"),
                  masses, pz, MoreGains(r), validate, fixed, rules, bound),
      {fmt::format("tandemtune table {} {} {} {}", scenario, grid, flag("sweep_out", "sweep.csv"),
                   flag("out", "table.csv")),
       fmt::format("tandemtune fit {} {} {}{} {}", flag("table", "table.csv"), scenario, rules,
                   bound, flag("out", "model.json")),
       fmt::format("tandemtune validate {} {} {} {}{} {} {}", flag("model", "model.json"), scenario,
                   flag("masses", p.validate_masses), pz, MoreGains(r), fixed,
                   flag("out", "validate.csv")),
       fmt::format("tandemtune export {} {} {} {} {}", flag("model", "model.json"),
                   flag("acceptance", "validate.csv.summary.json"),
                   flag("header", "pz_schedule.hpp"), flag("fis", "schedule.fis"),
                   flag("fll", "schedule.fll")),
       fmt::format("tandemtune plot {} {} {} {}", flag("dir", "."), flag("model", "model.json"),
                   scenario, fixed)},
      fmt::format("tandemtune run {} force,far_end,position {} pin,rigid", Field("laws"),
                  Field("grips"))};
}

}  // namespace

RunPlan PlanRun(const RunRequest& request) {
  RunPlan plan;
  plan.study = request.study();
  RunFolderOptions& run = plan.options.run;
  run.scenario = request.scenario;
  run.scenario_path = request.scenario_path;
  // A beam of its own refuses m_P < 0.1 kg: its default grid starts at 0.25 kg, as the study's.
  plan.masses = request.masses;
  if (plan.masses == kDefaultMasses) {
    plan.masses = plan.study ? kDefaultBeamMasses : DefaultMasses(run.scenario.simulation.coupling);
  }
  const auto finish = [&](Status status) {
    plan.status = std::move(status);
    return plan;
  };
  if (Status s = Axis("masses", "payload.mass", plan.masses, &run.masses, &plan); !s.ok()) {
    return finish(s);
  }
  if (Status s = Axis("pz", "follower.p_z", request.pz, &run.gains, &plan); !s.ok())
    return finish(s);
  for (const std::string& text : request.gain) {  // tuned jointly with P_Z
    SweepAxis axis;
    if (Status s = ParseKeyAxisText(Field("gain"), text, &axis.param, &axis.values, &plan.warnings);
        !s.ok()) {
      return finish(s.WithField("gain"));
    }
    const std::string_view key = axis.param->key;
    if (key == "follower.p_z" || key == "payload.mass") {
      return finish(Status::Invalid(fmt::format("{} {}: give it with {}", Field("gain"), key,
                                                Field(key == "follower.p_z" ? "pz" : "masses")))
                        .WithField("gain"));
    }
    run.more_gains.push_back(std::move(axis));
  }
  // Validation over the table's own mass range unless told otherwise.
  plan.validate_masses = request.validate_masses.value_or(
      DefaultValidationRange(run.masses.front(), run.masses.back()));
  if (Status s = Axis("validate_masses", "payload.mass", plan.validate_masses, &run.validate_masses,
                      &plan);
      !s.ok()) {
    return finish(s);
  }
  std::size_t gain_points = run.gains.size();
  for (const SweepAxis& a : run.more_gains) gain_points *= a.values.size();
  if (Status p = CheckMemory(
          "grid", JobMemoryBytes((run.masses.size() + run.validate_masses.size()) * gain_points),
          kMemoryLimitBytes);
      !p.ok()) {
    return finish(p);
  }
  if (plan.study && !run.more_gains.empty()) {
    return finish(Status::InvalidField("gain", "not with " + Field("laws")));
  }
  run.fit.rules = request.rules;
  if (Status p = ParseValue(*FindParameter("follower.p_z"), request.fixed_pz, &run.fixed);
      !p.ok()) {
    return finish(Status::InvalidField("fixed_pz", p.message()));
  }
  run.keep_at_bound = request.keep_at_bound;
  run.fresh = request.fresh;
  run.recipe = Recipe(request, plan);
  if (!plan.study) return finish(run.Validate());
  if (request.laws.empty())
    return finish(Status::InvalidField("grips", "goes with " + Field("laws")));
  StudyOptions& study = plan.options;
  if (Status s = Choices("laws", "follower.law", request.laws, &study.laws); !s.ok()) {
    return finish(s);
  }
  const std::vector<std::string> grips =
      request.grips.empty() ? std::vector<std::string>{"pin", "rigid"} : request.grips;
  if (Status s = Choices("grips", "grip.kind", grips, &study.grips); !s.ok()) return finish(s);
  return finish(ValidateStudy(study));
}

Status RunRequest::Validate() const {
  return PlanRun(*this).status;
}

Status PlanRunOutputs(const RunRequest& request, IoPlan* plan) {
  if (!request.scenario_path.empty()) plan->AddInput(Field("scenario"), request.scenario_path);
  const bool study = request.study();
  if (Status s = PlanOutputFolder(request.out, study ? StudyFiles() : RunFolderFiles(), plan);
      !s.ok()) {
    return s;
  }
  std::error_code ec;
  if (std::filesystem::is_directory(request.out, ec)) {
    if (study) {
      AddFigureOutputs(*plan, Field("out"), request.out, kStudyFigureNames);
    } else {
      AddFigureOutputs(*plan, Field("out"), request.out);
    }
  }
  return {};
}

RunOutcome RunPlanned(const RunPlan& plan, const std::string& out, const JobContext& context,
                      const RunFolderHooks& hooks,
                      const std::function<DrawnFigures(const std::string& dir)>& draw_study) {
  RunOutcome o;
  if (plan.study) {
    const StudySummary s = RunStudy(plan.options, out, context, hooks, draw_study);
    o.status = s.status;
    o.report = fmt::format("done: {} cases; {}/study.md compares them, {} figures\n",
                           s.cases.size(), EchoPath(out), s.figures.figures.size());
    return o;
  }
  const RunFolderSummary r = RunFolder(plan.options.run, out, context, hooks);
  o.status = r.status;
  o.accepted = r.validation.acceptance.passed;
  o.report = fmt::format(
      "done in {:.1f} s. In {}:\n"
      "  report.md                          the report: tables, fit, figures, how to reproduce\n"
      "  sweep.csv, table.csv               the grid and the adaptation table\n"
      "  model.json                         the fitted schedule\n"
      "  pz_schedule.hpp, schedule.fis/.fll the schedule as C++ header, MATLAB/Octave, "
      "fuzzylite{}\n"
      "  validate.csv                       schedule vs fixed gain vs optimum, and its "
      "acceptance\n"
      "  figures/                           {} figures, PNG and SVG\n"
      "  scenario.yaml, timeseries_*.csv, schedule_curve.csv, membership.csv, plot.json\n",
      r.wall_s, EchoPath(out),
      o.accepted ? " (it passed the acceptance)" : ": it FAILED the acceptance, not one to fly",
      r.figures.figures.size());
  return o;
}

}  // namespace tandemtune
