// Calibration (docs/calibration.md): the scenario's unknown parameters fitted to measured data by
// nonlinear least squares over the closed-loop simulator. Targets are sweep tables (a metric
// against a gain at a mass), adaptation tables (the optimum gain per mass, which nests the
// refinement) and time series (a flight log of named signals). Ceres' Levenberg–Marquardt works on
// the parameters mapped to [0, 1] (linearly, or logarithmically for log-scaled ones), with central
// differences of a fixed step there, from a deterministic multi-start design; the result carries
// the residuals, the covariance (Ceres Covariance), the Jacobian's singular values and a profile of
// the cost along each parameter.
#pragma once

#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "tandemtune/core/scenario.hpp"
#include "tandemtune/core/status.hpp"
#include "tandemtune/engine/csv_tables.hpp"
#include "tandemtune/engine/jobs.hpp"
#include "tandemtune/engine/scenario_inputs.hpp"

namespace tandemtune {

/// `--param KEY=LO:HI[:log]`: a numeric scenario key, its bounds, and whether it moves on a log
/// scale (then 0 < LO).
struct CalibrationParam {
  const ParameterInfo* param = nullptr;
  double lower = 0.0, upper = 0.0;
  bool log = false;
};
/// Parses "KEY=LO:HI" or "KEY=LO:HI:log"; ok, or invalid with one line ("follower.p_q: no such
/// parameter").
Status ParseCalibrationParam(std::string_view text, CalibrationParam* out);

enum class TargetKind { kSweep, kTable, kTimeSeries };
const char* ToString(TargetKind kind);  ///< "sweep", "table", "timeseries"

/// One target: what it measures, its points, its weight. Residual k is
/// √weight · (simulated − measured) / scale, scale 0.01 m for lengths (so residuals read in cm),
/// 1 for gains [their unit], 0.1 N for forces, 0.01 rad for angles, 1 otherwise.
struct CalibrationTarget {
  TargetKind kind = TargetKind::kSweep;
  std::string file;
  double weight = 1.0;
  // kSweep: the metric (the scenario's tuning.metric) at (mass, gain) [m]; kTable: the optimum gain
  // at each mass; kTimeSeries: signal values at times t.
  std::vector<double> mass, gain, value;
  const ParameterInfo* gain_param = nullptr;  ///< the swept or tuned gain (follower.p_z)
  std::vector<double> t;                      ///< kTimeSeries [s]
  std::vector<std::string> signals;           ///< kTimeSeries: the columns, as simulate names them
  std::vector<std::vector<double>> series;    ///< kTimeSeries: series[signal][i] at t[i]
  std::vector<double> signal_scale;           ///< kTimeSeries: per signal, its unit's scale
  std::vector<std::string> signal_units;      ///< kTimeSeries: per signal ("m", "N", …)
  double scale = 0.01;                        ///< kSweep, kTable
  std::size_t Residuals() const;
};

/// Parses a target file of `kind`: the columns `sweep` or `table` writes, the article's
/// `pz_rpm_per_N,err_cm` (at the scenario's mass) or `mass_kg,pz_opt_rpm_per_N`, or a time series
/// (t_s and any of simulate's columns) covering the scenario's horizon; with
/// manoeuvre.log_start > 0, its times are the log's, and the window [log_start, log_start + T] is
/// kept, shifted to the run's [0, T]. Ok, or invalid with one
/// line naming the file and what is wrong.
Status ParseCalibrationTarget(TargetKind kind, const std::string& file, std::string_view text,
                              double weight, const Scenario& scenario, CalibrationTarget* out);

/// A target's weight [-]: the weights count relative to the largest (a single target's weight does
/// not change the estimate), inside [kMinTargetWeight, kMaxTargetWeight].
inline constexpr double kMinTargetWeight = 1e-6;
inline constexpr double kMaxTargetWeight = 1e6;
/// Ok, or invalid with what is wrong with a weight, without its name: "must be a number in [1e-06,
/// 1e+06] (got 0)".
Status CheckCalibrationWeight(double weight);

/// `KIND=FILE[@WEIGHT]` (KIND sweep, table or timeseries): a target's kind, its file and its
/// weight (default 1). Ok, or invalid naming the field `target`.
struct TargetSpec {
  TargetKind kind = TargetKind::kSweep;
  std::string file;
  double weight = 1.0;
};
Status ParseTargetSpec(std::string_view text, TargetSpec* out);
/// A target's kind by its name (ToString's): ok, or invalid "must be sweep, table or timeseries
/// (got 'x')".
Status ParseTargetKind(std::string_view text, TargetKind* kind);
/// A weight given for a target of `kind`: ok, or invalid naming the field `target` ("target sweep:
/// the weight must be a number in [1e-06, 1e+06] (got 0)").
Status CheckTargetWeight(TargetKind kind, double weight);

/// `--window T0:T1` [s of the flight log]: the run flies the log's [T0, T1] as its [0, T1 − T0],
/// as two overrides of the input `window` for LoadScenario (scenario_inputs.hpp):
/// manoeuvre.log_start = T0 (a logged manoeuvre from there, and every time-series target read from
/// there) and simulation.horizon = T1 − T0. Ok, or invalid naming the field `window` ("window: T0
/// must be >= 0 and below T1 (got 5 and 2)").
Status ParseCalibrationWindow(std::string_view text, std::vector<ScenarioOverride>* out);

/// `--noise SIGNAL=SIGMA`: the standard deviation of a time-series signal's measurement noise
/// [the signal's unit], given instead of estimated (docs/calibration.md, "The noise model").
struct SignalNoise {
  std::string signal;
  double sigma = 0.0;
};
/// Parses "SIGNAL=SIGMA" with SIGMA a finite number > 0: ok, or invalid with one line naming the
/// field `noise` ("noise: err_z_m: SIGMA must be > 0 (got 0)").
Status ParseSignalNoise(std::string_view text, SignalNoise* out);

/// The largest measured value a target may hold, in its unit [m, N, rad, the gain's unit, …]:
/// larger ones are no measurement of this system, and their squares would overflow the cost.
inline constexpr double kMaxMeasuredMagnitude = 1e6;

struct CalibrationOptions {
  std::vector<CalibrationParam> params;
  std::vector<CalibrationTarget> targets;
  int starts = 4;                   ///< the scenario's values, then a Halton design over the box
  int max_iterations = 50;          ///< Levenberg–Marquardt iterations per start
  double step = 1e-3;               ///< central-difference step in the [0, 1] coordinates
  std::vector<double> table_gains;  ///< kTable: the grid of the nested optimum
  RefineOptions refine;             ///< kTable: its refinement
  int profile_points = 11;          ///< per parameter, across its bounds
  /// The noise σ of the time-series signals given (`--noise`); every other signal's σ is
  /// estimated: the fit is repeated with each σ set to its signal's RMS residual until no σ moves
  /// by more than kNoiseTolerance, at most noise_rounds fits in all.
  std::vector<SignalNoise> noise;
  int noise_rounds = 8;

  /// The search's settings: "starts: must be 1 to 64 (got 0)" and the like, naming the field
  /// (starts, max_iterations, step).
  Status ValidateSearch() const;
  /// Everything Calibrate checks before any evaluation: the search, at least one parameter and one
  /// target, each parameter once, the targets' weights, a table target's grid (`table_gains`),
  /// each given noise σ once and for a signal some time-series target holds.
  Status Validate() const;
};

/// An evaluation at the estimate that gave no value: its residual is a fixed penalty in the search,
/// and it is left out of the RMS, the residual variance and the standard errors.
struct CalibrationFailure {
  std::size_t target = 0;  ///< index into CalibrationOptions::targets
  std::size_t point = 0;   ///< the point of a sweep or table target; 0 for a time series (its run)
  std::string why;         ///< "its run ends diverged", "no optimum (failed)", …
};

/// The relative change of every estimated σ below which the noise model has converged [-].
inline constexpr double kNoiseTolerance = 1e-3;

/// One time-series signal at the estimate (docs/calibration.md, "The noise model"): its σ, its
/// RMS residual, and the residuals' autocorrelation with the Ljung–Box test of whiteness.
struct SignalFit {
  std::size_t target = 0;  ///< index into CalibrationOptions::targets
  std::string signal, unit;
  double sigma = 0.0;      ///< the σ the residuals are divided by [unit]
  bool estimated = false;  ///< σ estimated by the fit, not given
  double rms = 0.0;        ///< RMS of (simulated − measured) [unit]; NaN when the run failed
  /// ρ_k, k = 0 … kAutocorrelationLags (ρ_0 = 1) of the residuals about their mean [-].
  std::vector<double> autocorrelation;
  int lags = 0;            ///< L, the lags the test sums: min(20, n/4)
  double ljung_box = 0.0;  ///< Q = n (n + 2) Σ_{k≤L} ρ_k² / (n − k) [-]
  double critical = 0.0;   ///< χ²_L's 95 % quantile (Wilson–Hilferty) [-]
  bool white = false;      ///< Q below it: the residuals look like white noise
};
/// The lags of SignalFit::autocorrelation (fewer for a short log: at most n − 1).
inline constexpr std::size_t kAutocorrelationLags = 50;

struct CalibrationResult {
  Status status;  ///< ok; invalid (CalibrationOptions::Validate, no finite cost); interrupted
  Scenario calibrated;
  std::vector<double> start, estimate;  ///< the best start and the estimate [their units]
  /// From the covariance: with only time-series targets, of the residuals divided by their
  /// signals' σ (the likelihood's); with sweep or table targets, scaled by the residual variance.
  /// NaN when `uncertainty` says why there are none.
  std::vector<double> standard_error;
  std::string uncertainty;                   ///< "" or why the data give no standard errors
  std::vector<CalibrationFailure> failures;  ///< at the estimate
  std::vector<std::vector<double>> correlation;
  std::vector<double> singular_values;  ///< of the Jacobian w.r.t. ln x (x ≠ 0) or x
  std::vector<std::vector<double>> singular_vectors;  ///< right singular vectors, columns
  std::vector<std::string> identifiability;           ///< one line per finding
  double cost = 0.0;                                  ///< ½ Σ r² at the estimate
  double initial_cost = 0.0;                          ///< ½ Σ r² at the scenario's values
  std::vector<double> residuals;                      ///< at the estimate, all targets in order
  std::vector<double> per_target_rms;  ///< RMS of each target's (simulated − measured) [unit]
  std::vector<SignalFit> signals;      ///< every time-series target's signals, in order
  int noise_fits = 0;                  ///< fits of the noise model's iteration (1: none needed)
  std::vector<std::vector<double>> simulated;  ///< per target, the simulated values at its points
  std::vector<std::vector<double>> profile_x, profile_cost;  ///< per parameter
  int evaluations = 0, iterations = 0;
  std::vector<double> start_costs;  ///< the final cost from each start
  std::string termination;
};

/// Runs the calibration of `base` (options checked as Validate does); never throws.
CalibrationResult Calibrate(const Scenario& base, const CalibrationOptions& options,
                            const JobContext& context);

/// residuals.csv: target, file, point, time or mass, gain or signal, measured, simulated, residual.
std::string ResidualsCsv(const CalibrationOptions& options, const CalibrationResult& result);
/// The same as columns: ResidualsCsv is its Text().
CsvTable ResidualsTable(const CalibrationOptions& options, const CalibrationResult& result);
/// autocorrelation.csv: target, file, signal, lag, autocorrelation (SignalFit's).
CsvTable AutocorrelationTable(const CalibrationOptions& options, const CalibrationResult& result);
/// profile.csv: param, value, cost.
std::string ProfileCsv(const CalibrationOptions& options, const CalibrationResult& result);
/// The same as columns: ProfileCsv is its Text().
CsvTable ProfileTable(const CalibrationOptions& options, const CalibrationResult& result);
/// report.md: the parameters with standard errors (or why there are none), correlations,
/// identifiability, every failed evaluation, residuals per target and the profile, with the figures
/// `figures` names (may be empty; `figures_problem` says why none were drawn).
std::string CalibrationReport(const Scenario& base, const CalibrationOptions& options,
                              const CalibrationResult& result,
                              const std::vector<std::string>& figures,
                              const std::string& figures_problem = "");

/// `calibrate` as one call: the calibration, and what its folder and terminal show.
struct CalibrationJob {
  Scenario scenario;  ///< the base: its values are the first start
  CalibrationOptions
      options;         ///< the parameters, the targets (parsed by the front end), the search
  JobContext context;  ///< threads, stop, distributor, progress (one step per start)
  Status Validate() const { return options.Validate(); }
};

struct CalibrationJobResult {
  Status status;  ///< as the calibration's
  CalibrationResult calibration;
  /// calibrated.yaml, residuals.csv, profile.csv: (name, text). report.md is CalibrationReport's,
  /// once the figures are drawn.
  std::vector<std::pair<std::string, std::string>> files;
  /// Each parameter's estimate and standard error, why there are none, each target's RMS, the
  /// identifiability findings.
  std::vector<std::string> console;
  std::vector<std::string> warnings;  ///< the evaluations that failed at the estimate
};

CalibrationJobResult RunCalibrationJob(const CalibrationJob& job);

}  // namespace tandemtune
