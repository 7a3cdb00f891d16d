// The study of docs/physical.md: the pipeline of `tandemtune run` (run_folder.hpp) for each
// follower law and grip of the physical coupling, side by side. One subfolder per (law, grip) with
// the whole run in it (sweep, table where the law has stable runs, fit, validation, figures,
// report.md) and its linearisation at hover (analyze.csv); then study.md and the study's figures at
// the top, comparing them: which combination carries the beam, at which gain, and why.
#pragma once

#include <functional>
#include <string>
#include <vector>

#include "tandemtune/studies/run_folder.hpp"

namespace tandemtune {

struct StudyOptions {
  RunFolderOptions
      run;  ///< the grid, fit and validation of every (law, grip); run.scenario the base
  std::vector<FollowerLawKind> laws;
  std::vector<GripKind> grips;
  /// The masses of the study table's optimum columns [kg], each on the table grid; empty: chosen
  /// from the grid (StudyReportMasses).
  std::vector<double> report_masses;
  double tolerance = 1e-4;  ///< analyze's neutral-mode tolerance [1/s]
};

struct StudyCase {
  std::string name;  ///< "far_end_pin": its subfolder
  FollowerLawKind law;
  GripKind grip;
  RunFolderSummary run;  ///< run.status says where a law's pipeline stopped (no stable run, …)
  std::size_t ok_runs = 0, grid_runs = 0;  ///< of the sweep
  /// How the sweep's other runs ended: "12 tilted, 3 diverged" ("" when every run is ok).
  std::string endings;
  std::size_t stable_points = 0;     ///< of the linearisation at hover
  std::size_t untrusted_points = 0;  ///< ... whose linearisation cannot be judged
  double worst_real = 0.0;           ///< its right-most real part over the grid [1/s]
  std::vector<TableRow> optimum;     ///< at report_masses (status kFailed if absent)
};

struct StudySummary {
  /// Invalid: a refused input or checkpoint (a case's own failure stays in its case);
  /// Interrupted: how far it got.
  Status status;
  std::vector<StudyCase> cases;
  DrawnFigures figures;
};

/// The study's report masses: the given ones, or the grid's masses nearest a fifth, a half and
/// all of its heaviest, each once, ascending (1, 2.5 and 5 kg on 0.25:0.25:5; 0.8, 2 and 4 kg on
/// 0.4:0.4:4). The middle one is the waveforms'.
std::vector<double> StudyReportMasses(const StudyOptions& options);

/// Invalid with what is wrong with the options (a report mass off the grid, no law, no grip, …).
Status ValidateStudy(const StudyOptions& options);

/// Every file of the study's top folder (besides its figures and the cases' subfolders).
std::vector<std::string> StudyFiles();

/// A case's verdict (docs/model.md §12): "carries the beam" only when its schedule passes the
/// acceptance at every validation mass inside its domain (its error, its runs ending ok, no growth,
/// stable at hover where the linearisation can be judged); else why not, in a few words.
std::string CaseVerdict(const StudyCase& c);

/// Runs the study into `dir` (existing, writable). hooks.draw draws a case's folder; draw_study the
/// study's own figures (plot.json of the top folder), may be empty.
StudySummary RunStudy(const StudyOptions& options, const std::string& dir,
                      const JobContext& context, const RunFolderHooks& hooks,
                      const std::function<DrawnFigures(const std::string& dir)>& draw_study);

}  // namespace tandemtune
