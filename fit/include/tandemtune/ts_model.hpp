// The first-order Takagi–Sugeno gain schedule (docs/fit.md): one input (the payload mass mP),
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

/// Where the model's data came from and how well it fits it (docs/fit.md).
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
  bool operator==(const TsFitReport&) const = default;
};

/// Where a model came from, so that a reader can tell whether it belongs to a scenario and a table
/// (the exporters copy it into the generated files).
struct TsProvenance {
  std::string tool_version;   ///< the tandemtune that fitted it
  std::string scenario_file;  ///< the scenario file fit was given; "" when none was
  std::string scenario_hash;  ///< ScenarioHash of that effective scenario; "" when none was given
  std::string metric;      ///< its tuning.metric ("peak_abs", …); "" when no scenario was given
  std::string table_file;  ///< the adaptation table fitted
  std::string table_hash;  ///< HashText of the table file's bytes; "" when not read from a file
  bool operator==(const TsProvenance&) const = default;
};

struct TsModel {
  /// What the schedule maps: the scheduling variable (a scenario key, its unit) to the gain.
  std::string input_key = "payload.mass";
  std::string input_unit = "kg";
  std::string output_key = "follower.p_z";
  std::string output_unit = "rpm/N";
  double domain_min = 0.0;  ///< input domain [input_unit]; the input is clamped to it
  double domain_max = 0.0;
  std::vector<TsRule> rules;
  TsFitReport fit;
  TsProvenance provenance;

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
