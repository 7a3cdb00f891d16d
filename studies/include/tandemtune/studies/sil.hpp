// Software in the loop (docs/controller.md): the follower controller exported as flight code
// (controller_export.hpp), compiled by the system's C++ compiler into a shared object, loaded, and
// flown by the simulator in place of the continuous law (SimulateSampled, sampled.hpp), beside
// the continuous law itself at the same masses and Monte Carlo samples.
#pragma once

#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "tandemtune/core/sampled.hpp"
#include "tandemtune/core/scenario.hpp"
#include "tandemtune/core/status.hpp"
#include "tandemtune/core/stop.hpp"
#include "tandemtune/engine/jobs.hpp"
#include "tandemtune/fit/schedule_model.hpp"
#include "tandemtune/studies/figures.hpp"

namespace tandemtune {

/// A generated controller header compiled and loaded: each Make() is one controller object of it.
class CompiledController {
 public:
  ~CompiledController();
  CompiledController(const CompiledController&) = delete;
  CompiledController& operator=(const CompiledController&) = delete;

  /// Compiles `header` (a file written by ExportController) with a small C-linkage wrapper into a
  /// shared object in `build_dir` (an existing folder the caller owns and removes) by running
  /// `compiler` (a program on PATH or a path) without a shell, and loads it. Ok, or invalid with
  /// the problem in one line: for a header that does not compile, the compiler's first error line.
  static Status Compile(const std::string& header, const std::string& compiler,
                        const std::string& build_dir, std::unique_ptr<CompiledController>* out);

  /// The compiler's command line, as a shell would take it.
  const std::string& command() const { return command_; }
  /// What the header says of itself: its law (follower.law's name), its rate [Hz], its class
  /// name, and whether its arithmetic is float.
  const std::string& law() const { return law_; }
  double rate_hz() const { return rate_hz_; }
  const std::string& name() const { return name_; }
  bool single_precision() const { return single_; }
  /// Whether the code flies the pre-flight routine (docs/model.md §13) before the climb.
  bool has_routine() const { return routine_; }
  /// The generated header's status flags of a controller's last step (its Status enum).
  static constexpr unsigned kNonFiniteInput = 2u, kMassOutsideDomain = 4u;

  /// The vertical gains the code flies at a payload [kg]: P_Z [rpm/N], D_Z [rpm s/N].
  void Gains(double payload, double* p_z, double* d_z) const;

  /// A new controller object of the header's class, reset.
  std::unique_ptr<SampledController> Make() const;

  /// The wrapper's functions (sil.cpp).
  struct Api;

 private:
  CompiledController() = default;
  void* handle_ = nullptr;
  std::unique_ptr<Api> api_;
  std::string command_, law_, name_;
  double rate_hz_ = 0.0;
  bool single_ = false;
  bool routine_ = false;
};

/// One SIL comparison: the scenario (its law the controller's), the schedule the continuous law
/// flies (or none: the gains the code itself flies, CompiledController::Gains), the masses, the
/// compiled controller.
struct SilRequest {
  Scenario scenario;
  const ScheduleSet* set = nullptr;
  std::vector<double> masses;  ///< [kg]
  const CompiledController* controller = nullptr;
  double max_step = 1e-3;  ///< the plant's longest RK4 step in the sampled run [s]
  int threads = 1;
  bool series = true;  ///< keep the nominal runs' Err_z series per mass
  StopToken stop;
};

/// Per mass: the nominal runs of the continuous law and of the generated code, their peak |Err_z|,
/// and with Monte Carlo the samples' quantiles of the same (a sample that is not ok counts as
/// +inf, docs/robust.md).
struct SilRow {
  double mass = 0.0;
  RunStatus continuous_status = RunStatus::kFailed, sil_status = RunStatus::kFailed;
  double err_continuous = 0.0, err_sil = 0.0;  ///< peak |Err_z| [m]; NaN unless ok
  int samples = 0;                             ///< Monte Carlo samples (0 without)
  double continuous_p50 = 0.0, continuous_p95 = 0.0, continuous_worst = 0.0;  ///< [m]
  double sil_p50 = 0.0, sil_p95 = 0.0, sil_worst = 0.0;                       ///< [m]
  unsigned status_flags = 0;  ///< the OR of the controller's status over the nominal run's steps
  std::vector<double> time, err_z_continuous, err_z_sil;  ///< the nominal series [s], [m]
};

struct SilResult {
  std::vector<SilRow> rows;
};

/// Ok; invalid, naming the request's field ("masses", "controller", "scenario"); or interrupted
/// (no result).
Status RunSil(const SilRequest& request, SilResult* result);

/// sil.csv: mass_kg, the two statuses, err_continuous_m, err_sil_m, their difference, and with
/// Monte Carlo the quantiles (docs/controller.md).
std::string SilCsv(const SilResult& result);
/// The nominal series of every mass: t_s, mass_kg, err_z_continuous_m, err_z_sil_m.
std::string SilSeriesCsv(const SilResult& result);

}  // namespace tandemtune

namespace tandemtune {

/// The rate-cost study (docs/controller.md, "What the rate costs"): per rate and precision, the
/// generated code at that rate against the continuous law at every mass (nominal runs).
struct RateCostRow {
  double rate_hz = 0.0;
  bool single_precision = false;
  SilRow row;
};
/// rates.csv: rate_hz, precision, mass_kg, the statuses, err_continuous_m, err_sil_m,
/// difference_m, relative_difference.
std::string RateCostCsv(const std::vector<RateCostRow>& rows);

/// What report.md of a `sil` folder says beside its tables.
struct SilReportInfo {
  std::string header;         ///< the controller header flown (as the user gave it), or ""
  std::string provenance;     ///< its first line
  std::string command;        ///< the compiler's command line (the first one, with rates)
  std::string scenario_hash;  ///< of the scenario flown
  std::string law;
  double rate_hz = 0.0;  ///< 0 for the rate study
  bool single_precision = false;
  double max_step = 0.0;  ///< [s]
  std::vector<std::string> figures;
  std::string figures_problem;
};
std::string SilReport(const SilReportInfo& info, const SilResult* sil,
                      const std::vector<RateCostRow>* rates);

/// Rates [Hz] separated by commas, each a number > 0; the problem names the field `rates`.
Status ParseRateList(std::string_view text, std::vector<double>* rates);

/// `sil` as one call (docs/controller.md): a controller header compiled and flown against the
/// continuous law at each mass; or, with rates instead, the model's law exported at each rate in
/// double and float, each compiled and flown (what the rate costs). The compiler works in a
/// private folder of $TMPDIR (else /tmp), removed before the call returns.
struct SilJob {
  Scenario scenario;                      ///< its law is the controller's
  std::optional<std::string> controller;  ///< the header to compile and fly, as the user named it
  std::vector<double> rates;              ///< instead of a header: the rates [Hz] to export at
  /// The schedule the continuous law flies (needed with rates); without one, the continuous law
  /// flies the gains the header's code flies.
  std::optional<ScheduleSet> model;
  std::vector<double> masses;  ///< [kg]
  std::string compiler;        ///< a program on PATH or a path; "": $CXX, else c++
  double max_step = 1e-3;      ///< the plant's longest RK4 step between two samples [s]
  JobContext context;          ///< threads and stop
  /// Told each line of what is done ("250 Hz float done" for each rate and precision).
  std::function<void(const std::string&)> on_progress;

  /// One of a controller and rates, rates with a model, the step, the masses; naming the field.
  Status Validate() const;
};

struct SilJobResult {
  Status status;                   ///< ok, invalid (a header that does not compile), interrupted
  std::optional<SilResult> sil;    ///< the header's flight
  std::vector<RateCostRow> rates;  ///< the rate study's
  SilReportInfo info;              ///< what the report says beside its tables, but its figures
  /// sil.csv and sil_series.csv, or rates.csv: (name, text).
  std::vector<std::pair<std::string, std::string>> files;
  std::vector<std::string> console;  ///< the header's flight per mass, a table with its heading
  bool code_ok = true;               ///< every nominal run of the header's code ended ok

  /// report.md, with the figures drawn (or why none were).
  std::string Report(const DrawnFigures& figures) const;
};

SilJobResult RunSilJob(const SilJob& job);

}  // namespace tandemtune
