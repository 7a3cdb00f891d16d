// The ANFIS-style fitter of the TS schedule on Ceres (docs/fit.md). Hybrid learning as
// variable projection: for given premises the consequents are the linear least-squares solution
// (Eigen), and the premises (the breakpoints) are moved by Ceres' Levenberg–Marquardt on the
// residuals of that solution. The breakpoints are parametrised so that they stay ordered and cover
// the domain; a grid-partition start plus deterministic restarts; single-threaded, so results are
// reproducible bit for bit.
#pragma once

#include <functional>
#include <span>
#include <string>
#include <string_view>

#include "tandemtune/fit/schedule_model.hpp"

namespace tandemtune {

/// kPartition: triangles whose feet are the neighbours' centres (a partition of unity);
/// kFree: each triangle's feet may also move inwards, by up to 45 % of the gap to the neighbour, so
/// neighbours still overlap and every point of the domain fires a rule.
enum class MembershipMode { kPartition, kFree };

/// How the leave-one-out RMSE is computed (docs/fit.md):
/// - kRefit: each point left out in turn, premises and consequents refitted on the rest (from the
///   grid partition and the full fit's premises), then predicted: one Ceres fit per point, so the
///   cost grows with the square of the points;
/// - kPress: the premises fixed at the full fit, the consequents' exact leave-one-out residuals in
///   closed form, r_k / (1 − h_kk) with h_kk the diagonal of the (regularised) hat matrix: linear
///   in the points;
/// - kAuto: kRefit up to `loo_refit_max_points` points, kPress above;
/// - kOff: not computed (NaN).
enum class LooMethod { kAuto, kRefit, kPress, kOff };

struct TsFitOptions {
  int rules = 6;  ///< 2–12, and 2·rules ≤ points
  MembershipMode membership = MembershipMode::kPartition;
  int restarts = 20;         ///< deterministic restarts besides the grid partition, 0–100
  int max_iterations = 200;  ///< Levenberg–Marquardt iterations per start
  /// λ of the smoothing term λ·N·Σ_i ((a_{i+1} − a_i)(c_{i+1} − c_i))², the slope jumps between
  /// neighbouring rules, which make the weighted average bulge between data points; 0 = off.
  double smoothing = 1e-6;
  LooMethod loo = LooMethod::kAuto;
  int loo_refit_max_points = 100;  ///< kAuto refits up to this many points
  TsProvenance provenance;  ///< copied into the model (its tool_version is set by the fitter)
  /// Called after each Ceres start and each leave-one-out fold with (done, total), never
  /// concurrently; for a progress display.
  std::function<void(std::size_t done, std::size_t total)> progress;

  /// Ok when valid for `points` data points, else invalid naming the field: "rules: must be from 2
  /// to 12 (got 1)" and the like. ValidateSmoothing's check is its last.
  Status Validate(std::size_t points) const;
  /// The options that need no data: the smoothing weight ("smoothing: must be >= 0 (got -1)").
  Status ValidateSmoothing() const;
};

/// Fits the model to (mass, gain) points, masses strictly ascending. The domain is [min, max] of
/// the masses. Ok, and sets *model; or invalid with a one-line error (bad points or options), or
/// failed when Ceres finds no solution. The output range *model holds
/// (ScheduleModel::output_min/max, as FitSchedule sets it from the table) is kept, so the fit
/// report's errors are those of the clamped schedule, as FitLinearForm's are.
Status FitTsModel(std::span<const double> masses, std::span<const double> gains,
                  const TsFitOptions& options, ScheduleModel* model);

const char* ToString(MembershipMode mode);
const char* ToString(LooMethod method);  ///< "auto", "refit", "press", "off"
/// The names back: ok, or invalid with "must be partition or free (got 'x')".
Status ParseMembershipMode(std::string_view text, MembershipMode* mode);
Status ParseLooMethod(std::string_view text, LooMethod* method);

/// Ceres logs through glog, which prints to stderr unless told otherwise; a program that owns its
/// terminal (the CLI, the Python module) calls this once at start-up. The fitter reports through
/// TsFitReport instead.
void SilenceSolverLogging();

/// The Ceres and Eigen versions the fitter was built with ("2.1.0", "3.4.0").
std::string CeresVersion();
std::string EigenVersion();

}  // namespace tandemtune
