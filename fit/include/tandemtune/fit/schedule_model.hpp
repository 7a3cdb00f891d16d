// A gain schedule (docs/fit.md): one gain as a function of one scheduling variable (the payload
// mass mP), its input clamped to the domain and its output to the gain range of the table it was
// fitted to, in one of four forms:
// - ts: the first-order Takagi–Sugeno model, n rules with triangular membership functions and
//   shoulders at both ends, consequents y_i = a_i·mP + b_i, output y = Σ w_i y_i / Σ w_i;
// - analytic: the acceleration-matching law (M35) scaled by a dimensionless κ,
//   y = κ / (4 √(kF g (m_Q + s·mP)));
// - poly: a polynomial Σ c_j u^j in u = (2 mP − lo − hi) / (hi − lo) ∈ [−1, 1];
// - lut: the piecewise-linear interpolation of values at N evenly spaced knots over the domain.
// A ScheduleSet holds one such schedule per gain, over the same input and domain.
#pragma once

#include <limits>
#include <string>
#include <string_view>
#include <vector>

#include "tandemtune/core/status.hpp"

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
  /// What the schedule was tuned on (docs/model.md §12), from the scenario; "" when none was given:
  /// simulation.coupling ("paper", "physical"), follower.law, grip.kind (physical only, else ""),
  /// and the objective as ObjectiveLabel names it ("nominal", "quantile 0.95").
  std::string coupling, law, grip, objective;
  /// The acceptance outcome of the schedule's validation (AcceptanceHeadline: "passed at all 48
  /// masses inside the schedule's domain", "FAILED at 3 of 49 …"); "" when it was not validated.
  std::string acceptance;
  bool operator==(const TsProvenance&) const = default;
};

enum class ScheduleForm { kTs, kAnalytic, kPoly, kLut };

/// A form and its size: ts (n from the fitter's --rules), poly:N (degree N), lut:N (N knots).
struct FormSpec {
  ScheduleForm form = ScheduleForm::kTs;
  int n = 0;  ///< the degree of poly, the knots of lut; unused for ts and analytic
  bool operator==(const FormSpec&) const = default;
};
/// "ts", "analytic", "poly:2", "lut:3".
std::string ToString(const FormSpec& spec);
/// Ok, or invalid with why the text is no form: "must be ts, analytic, poly:N or lut:N (got 'x')",
/// "lut:0 has zero parameters; a lookup table needs at least 2 knots".
Status ParseFormSpec(std::string_view text, FormSpec* spec);
inline constexpr int kMaxPolyDegree = 8;
inline constexpr int kMaxLutKnots = 64;

/// The constants of the analytic form (M35) [SI units], copied from the scenario it was fitted
/// for: y = kappa / (4 √(thrust_constant · gravity · (vehicle_mass + payload_share · x))).
struct AnalyticLaw {
  double kappa = 1.0;            ///< the dimensionless gain κ = P_Z · 4 √(kF g m); 1 is (M35)
  double thrust_constant = 0.0;  ///< kF [N/rpm²]
  double gravity = 0.0;          ///< g [m/s²]
  double vehicle_mass = 0.0;     ///< m_Q [kg]
  double payload_share = 0.5;    ///< the follower's share of the payload's weight
  bool operator==(const AnalyticLaw&) const = default;
};

struct ScheduleModel {
  /// What the schedule maps: the scheduling variable (a scenario key, its unit) to the gain.
  std::string input_key = "payload.mass";
  std::string input_unit = "kg";
  std::string output_key = "follower.p_z";
  std::string output_unit = "rpm/N";
  double domain_min = 0.0;  ///< input domain [input_unit]; the input is clamped to it
  double domain_max = 0.0;
  /// The output range [output_unit]: the gains of the table the schedule was fitted to, from its
  /// smallest to its largest; every output is clamped to it (±infinity: not recorded, no clamp,
  /// as in a model file written before it was). Either both ends are finite or neither is.
  double output_min = -std::numeric_limits<double>::infinity();
  double output_max = std::numeric_limits<double>::infinity();
  ScheduleForm form = ScheduleForm::kTs;
  std::vector<TsRule> rules;  ///< ts only
  /// poly: c_0 … c_N of the normalised input u; lut: the values at the N knots Knot(0 … N−1);
  /// empty for ts and analytic [output_unit].
  std::vector<double> coefficients;
  AnalyticLaw law;  ///< analytic only
  TsFitReport fit;
  TsProvenance provenance;

  /// P_Z,opt(mP) [rpm/N]. The input is clamped to the domain and the output to
  /// [output_min, output_max]; NaN gives NanOutput().
  double Evaluate(double payload_mass) const;
  /// The form and its size.
  FormSpec Spec() const;
  /// The free parameters of the form: 2 per rule, N + 1, N, or 1 (κ).
  int Parameters() const;
  /// The lut's knot j of N: lo + (hi − lo)·j/(N − 1), with both ends exact.
  double Knot(std::size_t j) const;
  /// The answer to a NaN input (docs/fit.md, the NaN policy): the output, clamped, at domain_min,
  /// the gain the schedule gives the lightest payload it was fitted to. The exporters return it
  /// too unless ExportOptions::nan_output gives another.
  double NanOutput() const;
  /// Ok when the model is well formed (at least 2 rules, ordered breakpoints inside the domain that
  /// leave no point of the domain without a firing rule, finite numbers, valid labels, an output
  /// range that is either not recorded or a finite interval), else invalid with why not.
  Status Check() const;
  bool operator==(const ScheduleModel&) const = default;

 private:
  Status CheckForm() const;  ///< Check() of the forms other than ts
  /// The form's value at x, which lies inside the domain, before the output is clamped.
  double Unclamped(double x) const;
};

/// One schedule per gain, all over the same input and domain with the same provenance (docs/fit.md:
/// separate premises, each gain fitted on its own). What `fit` writes and `export` reads.
struct ScheduleSet {
  std::vector<ScheduleModel> gains;
  /// Ok when every gain passes Check(), there is at least one, the inputs, domains and provenance
  /// agree and no gain's key repeats; else invalid with why not.
  Status Check() const;
  bool operator==(const ScheduleSet&) const = default;
};

}  // namespace tandemtune
