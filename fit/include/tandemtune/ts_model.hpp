// The first-order Takagi–Sugeno gain schedule (issue 4, SPEC §6): one input (the payload mass mP),
// n rules with triangular membership functions and shoulders at both ends, consequents
// y_i = a_i·mP + b_i, weighted-average output y = Σ w_i y_i / Σ w_i, input clamped to the domain.
#pragma once

#include <string>
#include <vector>

namespace tandemtune {

/// A membership function of the input. Every one is described by three breakpoints a ≤ b ≤ c:
/// - kLeftShoulder: 1 for x ≤ b, falling linearly to 0 at c (a is unused and equals b);
/// - kTriangle: 0 at a, rising to 1 at b, falling to 0 at c;
/// - kRightShoulder: 0 at a, rising to 1 at b, 1 for x ≥ b (c is unused and equals b).
struct MembershipFunction {
  enum class Shape { kLeftShoulder, kTriangle, kRightShoulder };
  Shape shape = Shape::kTriangle;
  double a = 0.0, b = 0.0, c = 0.0;  ///< [kg]

  /// The degree of membership in [0, 1].
  double Degree(double x) const;
  bool operator==(const MembershipFunction&) const = default;
};

/// One rule: IF mP is `premise` THEN P_Z = slope·mP + intercept.
struct TsRule {
  std::string label;  ///< [A-Za-z_][A-Za-z0-9_]*, e.g. "R1"
  MembershipFunction premise;
  double slope = 0.0;      ///< a_i [rpm/N per kg]
  double intercept = 0.0;  ///< b_i [rpm/N]
  bool operator==(const TsRule&) const = default;
};

/// Where the model's data came from and how well it fits it (SPEC §6).
struct TsFitReport {
  int points = 0;
  double rmse = 0.0;           ///< training RMSE [rpm/N]
  double max_abs_error = 0.0;  ///< [rpm/N]
  double loo_rmse = 0.0;       ///< leave-one-out RMSE [rpm/N]; NaN when not computed
  std::string loo_method;      ///< how: "refit" or "press" (ts_fit.hpp), "off"
  int iterations = 0;          ///< Ceres iterations of the chosen start
  int starts = 0;              ///< starts tried
  std::string termination;     ///< Ceres termination of the chosen start ("CONVERGENCE", …)
  std::string membership;      ///< "partition" or "free"
  std::string source;          ///< the table the model was fitted to
  bool operator==(const TsFitReport&) const = default;
};

struct TsModel {
  double domain_min = 0.0;  ///< input domain [kg]; the input is clamped to it
  double domain_max = 0.0;
  std::vector<TsRule> rules;
  TsFitReport fit;

  /// P_Z,opt(mP) [rpm/N]. The input is clamped to the domain; NaN gives NanOutput().
  double Evaluate(double payload_mass) const;
  /// The documented value for a NaN input: the output at domain_max, the heaviest payload and the
  /// gentlest gain of the schedule.
  double NanOutput() const;
  /// "" when the model is well formed (at least 2 rules, ordered breakpoints inside the domain that
  /// leave no point of the domain without a firing rule, finite numbers, valid labels), else why
  /// not.
  std::string Check() const;
  bool operator==(const TsModel&) const = default;
};

}  // namespace tandemtune
