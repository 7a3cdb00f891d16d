// The ANFIS-style fitter of the TS schedule on Ceres (issue 4, SPEC §6). Hybrid learning as
// variable projection: for given premises the consequents are the linear least-squares solution
// (Eigen), and the premises (the breakpoints) are moved by Ceres' Levenberg–Marquardt on the
// residuals of that solution. The breakpoints are parametrised so that they stay ordered and cover
// the domain; a grid-partition start plus deterministic restarts; single-threaded, so results are
// reproducible bit for bit.
#pragma once

#include <span>
#include <string>

#include "tandemtune/ts_model.hpp"

namespace tandemtune {

/// kPartition: triangles whose feet are the neighbours' centres (a partition of unity);
/// kFree: each triangle's feet may also move inwards, by up to 45 % of the gap to the neighbour, so
/// neighbours still overlap and every point of the domain fires a rule.
enum class MembershipMode { kPartition, kFree };

struct TsFitOptions {
  int rules = 6;  ///< 2–12, and 2·rules ≤ points
  MembershipMode membership = MembershipMode::kPartition;
  int restarts = 20;         ///< deterministic restarts besides the grid partition, 0–100
  int max_iterations = 200;  ///< Levenberg–Marquardt iterations per start
  /// λ of the smoothing term λ·N·Σ_i ((a_{i+1} − a_i)(c_{i+1} − c_i))², the slope jumps between
  /// neighbouring rules, which make the weighted average bulge between data points; 0 = off.
  double smoothing = 1e-6;
  bool leave_one_out = true;  ///< compute the leave-one-out RMSE (one refit per point)
  std::string source;         ///< recorded in the model's fit report

  /// "" when valid for `points` data points, else "--rules: ..." style one line (without the dash).
  std::string Validate(std::size_t points) const;
};

/// Fits the model to (mass, gain) points, masses strictly ascending. The domain is [min, max] of
/// the masses. Returns "" and sets *model, or a one-line error.
std::string FitTsModel(std::span<const double> masses, std::span<const double> gains,
                       const TsFitOptions& options, TsModel* model);

const char* ToString(MembershipMode mode);

/// Ceres logs through glog, which prints to stderr unless told otherwise; a program that owns its
/// terminal (the CLI, the Python module) calls this once at start-up. The fitter reports through
/// TsFitReport instead.
void SilenceSolverLogging();

/// The Ceres and Eigen versions the fitter was built with ("2.1.0", "3.4.0").
std::string CeresVersion();
std::string EigenVersion();

}  // namespace tandemtune
