// `tandemtune run` as a request (docs/cli.md): the grids as the range texts a user gives, the rest
// typed; checked alone and together before anything is written, turned into the options of a run
// folder (run_folder.hpp) or of the study of laws and grips (study.hpp), with the files it writes
// and the lines a front end prints once it is done. Messages name the inputs by their fields.
//
//   tandemtune::RunRequest request;  // the article's grid into out/paper
//   request.out = "out/paper";
//   tandemtune::RunPlan plan = tandemtune::PlanRun(request);
//   tandemtune::IoPlan io;
//   if (plan.status.ok()) plan.status = tandemtune::PlanRunOutputs(request, &io);
#pragma once

#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "tandemtune/core/status.hpp"
#include "tandemtune/engine/file_io.hpp"
#include "tandemtune/engine/grid_request.hpp"
#include "tandemtune/studies/run_folder.hpp"
#include "tandemtune/studies/study.hpp"

namespace tandemtune {

struct RunRequest {
  Scenario scenario;
  std::string scenario_path;  ///< the file it was read from ("" when embedded)
  std::string out;            ///< the folder it writes
  /// The table's masses [kg]; kDefaultMasses stands for the coupling's DefaultMasses, and for a
  /// study's kDefaultBeamMasses.
  std::string masses = kDefaultMasses;
  std::string pz = kDefaultGains;  ///< the table's gains P_Z [rpm/N]
  std::vector<std::string> gain;   ///< further gains tuned jointly with P_Z: "key=range" each
  /// The validation masses [kg]; none: DefaultValidationRange over the table's.
  std::optional<std::string> validate_masses;
  std::string fixed_pz = "200";  ///< the fixed gain compared with [rpm/N]
  int rules = 6;
  bool keep_at_bound = false;
  bool fresh = false;
  std::vector<std::string> laws, grips;  ///< by name: the study of docs/physical.md when given

  bool study() const { return !laws.empty() || !grips.empty(); }
  /// Every input and their combinations, the memory of the grids and their points: invalid with
  /// the first problem, its field() the input it is about where it is one input's.
  Status Validate() const;
};

/// A request turned into the options of its run (PlanRun).
struct RunPlan {
  Status status;                      ///< RunRequest::Validate's
  std::vector<std::string> warnings;  ///< the grids' (a range that stops short of its end)
  bool study = false;
  /// The study's options; options.run the run folder's (the study's runs' base without one).
  StudyOptions options;
  /// The grids' texts with their defaults resolved, for the report's recipes.
  std::string masses, validate_masses;
};
RunPlan PlanRun(const RunRequest& request);

/// Every file the run writes into request.out, checked against the scenario it reads and against
/// each other before the folder is even created (the figure data's time series are named after
/// the model's domain: the run checks them when it knows it). Invalid when `out` is empty or names
/// something other than a folder.
Status PlanRunOutputs(const RunRequest& request, IoPlan* plan);

/// A plan run into the folder `out` (existing, writable): RunFolder, or RunStudy with `draw_study`
/// drawing the study's own figures.
struct RunOutcome {
  Status status;  ///< the run's (RunFolderSummary) or the study's (StudySummary)
  /// What a front end prints once it is done, ending in a newline: where each file is, and whether
  /// the schedule passed the acceptance.
  std::string report;
  bool accepted = true;  ///< the run's schedule passed the acceptance (a study's always)
};
RunOutcome RunPlanned(const RunPlan& plan, const std::string& out, const JobContext& context,
                      const RunFolderHooks& hooks,
                      const std::function<DrawnFigures(const std::string& dir)>& draw_study);

}  // namespace tandemtune
