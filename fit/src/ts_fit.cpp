#include "tandemtune/fit/ts_fit.hpp"

#include <ceres/ceres.h>
#include <fmt/format.h>
#include <glog/logging.h>

#include <Eigen/Dense>
#include <cmath>
#include <cstdint>
#include <limits>
#include <vector>

#include "tandemtune/core/text.hpp"
#include "tandemtune/core/version.hpp"

namespace tandemtune {
namespace {

using Shape = MembershipFunction::Shape;

// The largest share of a gap by which a free triangle's foot may move inwards.
constexpr double kMaxFootShift = 0.45;
// Every gap between centres keeps at least this share of (domain width / gaps).
constexpr double kMinGapShare = 0.02;

// The premise parameters: n − 2 gap logits (the first gap's logit is fixed at 0), then for the free
// mode 2 (n − 1) foot shifts in [0, kMaxFootShift].
struct Layout {
  int rules;
  MembershipMode mode;
  int logits() const { return rules - 2; }
  int shifts() const { return mode == MembershipMode::kFree ? 2 * (rules - 1) : 0; }
  int size() const { return logits() + shifts(); }
};

// Builds the rules' premises from the parameters (docs/fit.md: ordered, covering the domain).
void Premises(const Layout& layout, double lo, double hi, const double* p,
              std::vector<TsRule>* rules) {
  const int n = layout.rules;
  const int gaps = n - 1;
  std::vector<double> logit(static_cast<std::size_t>(gaps), 0.0);
  for (int j = 1; j < gaps; ++j) logit[static_cast<std::size_t>(j)] = p[j - 1];
  double top = logit[0];
  for (double z : logit) top = std::max(top, z);
  double total = 0.0;
  std::vector<double> share(static_cast<std::size_t>(gaps));
  for (int j = 0; j < gaps; ++j)
    total += share[static_cast<std::size_t>(j)] =
        std::exp(logit[static_cast<std::size_t>(j)] - top);
  std::vector<double> centre(static_cast<std::size_t>(n));
  centre[0] = lo;
  for (int j = 0; j < gaps; ++j) {
    const double s =
        kMinGapShare / gaps + (1.0 - kMinGapShare) * share[static_cast<std::size_t>(j)] / total;
    centre[static_cast<std::size_t>(j + 1)] = centre[static_cast<std::size_t>(j)] + s * (hi - lo);
  }
  centre[static_cast<std::size_t>(n - 1)] = hi;  // exactly, whatever the rounding
  rules->resize(static_cast<std::size_t>(n));
  const double* shift = p + layout.logits();
  for (int i = 0; i < n; ++i) {
    TsRule& r = (*rules)[static_cast<std::size_t>(i)];
    r.label = fmt::format("R{}", i + 1);
    MembershipFunction& m = r.premise;
    const double b = centre[static_cast<std::size_t>(i)];
    m.b = b;
    m.shape =
        i == 0 ? Shape::kLeftShoulder : (i == n - 1 ? Shape::kRightShoulder : Shape::kTriangle);
    // Feet at the neighbours' centres, moved inwards by the free mode's shifts.
    double a = b, c = b;
    if (i > 0) {
      const double gap = b - centre[static_cast<std::size_t>(i - 1)];
      a = centre[static_cast<std::size_t>(i - 1)] +
          (layout.shifts() ? shift[2 * (i - 1)] : 0.0) * gap;
    }
    if (i < n - 1) {
      const double gap = centre[static_cast<std::size_t>(i + 1)] - b;
      c = centre[static_cast<std::size_t>(i + 1)] -
          (layout.shifts() ? shift[2 * i + 1] : 0.0) * gap;
    }
    m.a = a;
    m.c = c;
  }
}

// The normal equations of the consequents for given premises: y ≈ Σ w̄_i (a_i x + b_i), w̄
// normalised, as (AᵀA + R) θ = Aᵀ y, where R is a ridge of 1e-10 of the mean diagonal (it keeps
// rules without data well-posed) plus the smoothing term
// λ·N·Σ_i ((a_{i+1} − a_i)·(b_{i+1} − b_i))², the slope jumps between neighbouring rules times the
// gap between their centres [rpm/N]; these jumps make the weighted average bulge between data
// points.
struct NormalSystem {
  Eigen::MatrixXd design;  ///< A, points × 2 rules
  Eigen::MatrixXd normal;  ///< AᵀA + R
};

NormalSystem BuildNormalSystem(const std::vector<TsRule>& rules, std::span<const double> x,
                               double smoothing) {
  const auto n = static_cast<Eigen::Index>(rules.size());
  const auto points = static_cast<Eigen::Index>(x.size());
  NormalSystem system;
  Eigen::MatrixXd& a = system.design;
  a.resize(points, 2 * n);
  for (Eigen::Index k = 0; k < points; ++k) {
    double total = 0.0;
    for (Eigen::Index i = 0; i < n; ++i)
      total += rules[static_cast<std::size_t>(i)].premise.Degree(x[static_cast<std::size_t>(k)]);
    for (Eigen::Index i = 0; i < n; ++i) {
      const double w =
          rules[static_cast<std::size_t>(i)].premise.Degree(x[static_cast<std::size_t>(k)]) / total;
      a(k, 2 * i) = w * x[static_cast<std::size_t>(k)];
      a(k, 2 * i + 1) = w;
    }
  }
  Eigen::MatrixXd& normal = system.normal;
  normal = a.transpose() * a;
  const double ridge = 1e-10 * normal.diagonal().mean();
  normal.diagonal().array() += ridge;
  for (Eigen::Index i = 0; i + 1 < n; ++i) {
    const double gap = rules[static_cast<std::size_t>(i + 1)].premise.b -
                       rules[static_cast<std::size_t>(i)].premise.b;
    const double w = smoothing * static_cast<double>(points) * gap * gap;
    normal(2 * i, 2 * i) += w;
    normal(2 * i + 2, 2 * i + 2) += w;
    normal(2 * i, 2 * i + 2) -= w;
    normal(2 * i + 2, 2 * i) -= w;
  }
  return system;
}

// Consequents by linear least squares for given premises (BuildNormalSystem).
Eigen::VectorXd Consequents(const std::vector<TsRule>& rules, std::span<const double> x,
                            std::span<const double> y, double smoothing, Eigen::MatrixXd* design) {
  NormalSystem system = BuildNormalSystem(rules, x, smoothing);
  const auto points = static_cast<Eigen::Index>(x.size());
  const Eigen::VectorXd rhs =
      system.design.transpose() * Eigen::Map<const Eigen::VectorXd>(y.data(), points);
  *design = std::move(system.design);
  return system.normal.ldlt().solve(rhs);
}

// The exact leave-one-out residuals of the consequents with the premises fixed (PRESS): for the
// linear smoother ŷ = H y, H = A (AᵀA + R)⁻¹ Aᵀ, leaving point k out and refitting with the same R
// gives the residual r_k / (1 − h_kk). Linear in the points. NaN where h_kk reaches 1 (a point
// that alone determines its consequents).
std::vector<double> PressResiduals(const ScheduleModel& model, std::span<const double> x,
                                   std::span<const double> y, double smoothing) {
  const NormalSystem system = BuildNormalSystem(model.rules, x, smoothing);
  const Eigen::LDLT<Eigen::MatrixXd> factor = system.normal.ldlt();
  std::vector<double> residuals(x.size());
  for (std::size_t k = 0; k < x.size(); ++k) {
    const Eigen::VectorXd row = system.design.row(static_cast<Eigen::Index>(k)).transpose();
    const double leverage = row.dot(factor.solve(row));
    const double r = model.Evaluate(x[k]) - y[k];
    residuals[k] =
        leverage < 1.0 - 1e-12 ? r / (1.0 - leverage) : std::numeric_limits<double>::quiet_NaN();
  }
  return residuals;
}

// The residuals of the variable-projection problem, for Ceres (numeric derivatives: the premises
// enter through piecewise-linear membership functions). Never throws; non-finite → failure.
struct ProjectedResiduals {
  Layout layout;
  double lo, hi;
  std::span<const double> x, y;
  double smoothing;

  int count() const { return static_cast<int>(x.size()) + layout.rules - 1; }

  bool operator()(double const* const* parameters, double* residuals) const {
    std::vector<TsRule> rules;
    Premises(layout, lo, hi, parameters[0], &rules);
    Eigen::MatrixXd design;
    const Eigen::VectorXd theta = Consequents(rules, x, y, smoothing, &design);
    const Eigen::VectorXd fitted = design * theta;
    for (std::size_t k = 0; k < x.size(); ++k) {
      residuals[k] = fitted[static_cast<Eigen::Index>(k)] - y[k];
      if (!std::isfinite(residuals[k])) return false;
    }
    // The smoothing term of Consequents(), as residuals, so the premises see the same objective.
    const double scale = std::sqrt(smoothing * static_cast<double>(x.size()));
    for (int i = 0; i + 1 < layout.rules; ++i) {
      const auto j = static_cast<std::size_t>(i);
      const double gap = rules[j + 1].premise.b - rules[j].premise.b;
      residuals[x.size() + j] = scale * gap * (theta[2 * i + 2] - theta[2 * i]);
    }
    return true;
  }
};

struct StartResult {
  std::vector<double> parameters;
  double cost = HUGE_VAL;
  int iterations = 0;
  std::string termination;
};

StartResult Solve(const Layout& layout, double lo, double hi, std::span<const double> x,
                  std::span<const double> y, double smoothing, std::vector<double> start,
                  int max_iterations) {
  StartResult result;
  result.parameters = std::move(start);
  if (layout.size() == 0) {  // two rules in partition mode: nothing to move
    ProjectedResiduals f{layout, lo, hi, x, y, smoothing};
    std::vector<double> r(static_cast<std::size_t>(f.count()));
    const double* none = nullptr;
    f(&none, r.data());
    result.cost = 0.0;
    for (double v : r) result.cost += 0.5 * v * v;
    result.termination = "CONVERGENCE";
    return result;
  }
  ceres::Problem problem;
  auto* cost = new ceres::DynamicNumericDiffCostFunction<ProjectedResiduals, ceres::CENTRAL>(
      new ProjectedResiduals{layout, lo, hi, x, y, smoothing});
  cost->AddParameterBlock(layout.size());
  cost->SetNumResiduals(static_cast<int>(x.size()) + layout.rules - 1);
  problem.AddResidualBlock(cost, nullptr, result.parameters.data());
  for (int i = layout.logits(); i < layout.size(); ++i) {
    problem.SetParameterLowerBound(result.parameters.data(), i, 0.0);
    problem.SetParameterUpperBound(result.parameters.data(), i, kMaxFootShift);
  }
  for (int i = 0; i < layout.logits(); ++i) {  // keeps exp() of the logits finite
    problem.SetParameterLowerBound(result.parameters.data(), i, -30.0);
    problem.SetParameterUpperBound(result.parameters.data(), i, 30.0);
  }
  ceres::Solver::Options options;
  options.minimizer_type = ceres::TRUST_REGION;
  options.trust_region_strategy_type = ceres::LEVENBERG_MARQUARDT;
  options.linear_solver_type = ceres::DENSE_QR;
  options.num_threads = 1;  // docs/reliability.md: reproducible results
  options.max_num_iterations = max_iterations;
  options.function_tolerance = 1e-14;
  options.gradient_tolerance = 1e-14;
  options.parameter_tolerance = 1e-12;
  options.logging_type = ceres::SILENT;
  options.minimizer_progress_to_stdout = false;
  ceres::Solver::Summary summary;
  ceres::Solve(options, &problem, &summary);
  result.cost = summary.final_cost;
  result.iterations = static_cast<int>(summary.iterations.size()) - 1;
  result.termination = ceres::TerminationTypeToString(summary.termination_type);
  if (!std::isfinite(result.cost) || summary.termination_type == ceres::FAILURE)
    result.cost = HUGE_VAL;
  return result;
}

// splitmix64: a fixed, portable pseudo-random sequence for the restarts.
double NextUniform(std::uint64_t* state) {
  std::uint64_t z = (*state += 0x9E3779B97F4A7C15ull);
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
  z ^= z >> 31;
  return static_cast<double>(z >> 11) * 0x1.0p-53;
}

ScheduleModel Assemble(const Layout& layout, double lo, double hi, const std::vector<double>& p,
                       std::span<const double> x, std::span<const double> y, double smoothing) {
  ScheduleModel model;
  model.domain_min = lo;
  model.domain_max = hi;
  Premises(layout, lo, hi, p.data(), &model.rules);
  Eigen::MatrixXd design;
  const Eigen::VectorXd theta = Consequents(model.rules, x, y, smoothing, &design);
  for (std::size_t i = 0; i < model.rules.size(); ++i) {
    model.rules[i].slope = theta[static_cast<Eigen::Index>(2 * i)];
    model.rules[i].intercept = theta[static_cast<Eigen::Index>(2 * i + 1)];
  }
  return model;
}

struct BestFit {
  ScheduleModel model;
  std::vector<double> parameters;
  StartResult start;
  int starts = 0;
};

// The grid partition, then the given extra starts, then `restarts` perturbed partitions.
// `on_start` is called after each start.
BestFit FitOnce(const Layout& layout, double lo, double hi, std::span<const double> x,
                std::span<const double> y, const TsFitOptions& options,
                const std::vector<std::vector<double>>& extra_starts,
                const std::function<void()>& on_start = {}) {
  std::vector<std::vector<double>> starts;
  starts.emplace_back(static_cast<std::size_t>(layout.size()), 0.0);
  for (const auto& s : extra_starts) starts.push_back(s);
  std::uint64_t seed = 20220418;  // fixed: the same restarts every time
  for (int r = 0; r < options.restarts; ++r) {
    std::vector<double> s(static_cast<std::size_t>(layout.size()), 0.0);
    for (int i = 0; i < layout.logits(); ++i)
      s[static_cast<std::size_t>(i)] = 1.6 * (NextUniform(&seed) - 0.5);
    for (int i = layout.logits(); i < layout.size(); ++i) {
      s[static_cast<std::size_t>(i)] = 0.2 * kMaxFootShift * NextUniform(&seed);
    }
    starts.push_back(std::move(s));
  }
  BestFit best;
  for (const auto& s : starts) {
    StartResult r = Solve(layout, lo, hi, x, y, options.smoothing, s, options.max_iterations);
    ++best.starts;
    if (on_start) on_start();
    if (r.cost < best.start.cost) {
      best.start = std::move(r);
    }
  }
  best.parameters = best.start.parameters;
  if (best.parameters.empty() && layout.size() > 0) return best;  // no start succeeded
  best.model = Assemble(layout, lo, hi, best.parameters, x, y, options.smoothing);
  return best;
}

}  // namespace

std::string CeresVersion() {
  return CERES_VERSION_STRING;
}
std::string EigenVersion() {
  return fmt::format("{}.{}.{}", EIGEN_WORLD_VERSION, EIGEN_MAJOR_VERSION, EIGEN_MINOR_VERSION);
}

void SilenceSolverLogging() {
  if (!google::IsGoogleLoggingInitialized()) google::InitGoogleLogging("tandemtune");
  FLAGS_logtostderr = false;
  FLAGS_alsologtostderr = false;
  FLAGS_stderrthreshold = google::GLOG_FATAL;
  FLAGS_minloglevel = google::GLOG_FATAL;
}

const char* ToString(MembershipMode mode) {
  return mode == MembershipMode::kFree ? "free" : "partition";
}

const char* ToString(LooMethod method) {
  switch (method) {
    case LooMethod::kAuto:
      return "auto";
    case LooMethod::kRefit:
      return "refit";
    case LooMethod::kPress:
      return "press";
    case LooMethod::kOff:
      return "off";
  }
  return "?";
}

Status ParseMembershipMode(std::string_view text, MembershipMode* mode) {
  for (MembershipMode m : {MembershipMode::kPartition, MembershipMode::kFree}) {
    if (text == ToString(m)) {
      *mode = m;
      return {};
    }
  }
  return Status::Invalid(fmt::format("must be partition or free (got '{}')", Echo(text)));
}

Status ParseLooMethod(std::string_view text, LooMethod* method) {
  for (LooMethod m : {LooMethod::kAuto, LooMethod::kRefit, LooMethod::kPress, LooMethod::kOff}) {
    if (text == ToString(m)) {
      *method = m;
      return {};
    }
  }
  return Status::Invalid(fmt::format("must be auto, refit, press or off (got '{}')", Echo(text)));
}

Status TsFitOptions::Validate(std::size_t points) const {
  if (rules < 2 || rules > 12) {
    return Status::InvalidField("rules", fmt::format("must be from 2 to 12 (got {})", rules));
  }
  if (static_cast<std::size_t>(2 * rules) > points) {
    return Status::InvalidField(
        "rules", fmt::format("{} rules need at least {} points (2 per rule), the table has {}",
                             rules, 2 * rules, points));
  }
  if (restarts < 0 || restarts > 100) {
    return Status::InvalidField("restarts",
                                fmt::format("must be from 0 to 100 (got {})", restarts));
  }
  if (max_iterations < 1) {
    return Status::InvalidField("max_iterations",
                                fmt::format("must be >= 1 (got {})", max_iterations));
  }
  return ValidateSmoothing();
}

Status TsFitOptions::ValidateSmoothing() const {
  if (!(smoothing >= 0) || !std::isfinite(smoothing)) {
    return Status::InvalidField("smoothing", fmt::format("must be >= 0 (got {})", smoothing));
  }
  return {};
}

Status FitTsModel(std::span<const double> masses, std::span<const double> gains,
                  const TsFitOptions& options, ScheduleModel* model) {
  if (masses.size() != gains.size()) return Status::Invalid("masses and gains differ in number");
  if (masses.size() < 3)
    return Status::Invalid(fmt::format("needs at least 3 points (has {})", masses.size()));
  for (std::size_t k = 0; k < masses.size(); ++k) {
    if (!std::isfinite(masses[k]) || !std::isfinite(gains[k])) {
      return Status::Invalid(fmt::format("point {}: not a finite number", k + 1));
    }
    if (k > 0 && !(masses[k] > masses[k - 1])) {
      return Status::Invalid(fmt::format("point {}: masses must be strictly ascending", k + 1));
    }
  }
  if (Status problem = options.Validate(masses.size()); !problem.ok()) return problem;

  const Layout layout{options.rules, options.membership};
  const double lo = masses.front(), hi = masses.back();
  LooMethod loo = options.loo;
  if (loo == LooMethod::kAuto) {
    loo = masses.size() <= static_cast<std::size_t>(options.loo_refit_max_points)
              ? LooMethod::kRefit
              : LooMethod::kPress;
  }
  // Progress: the starts of the full fit, then (refit) the two starts of every fold.
  const std::size_t total = static_cast<std::size_t>(1 + options.restarts) +
                            (loo == LooMethod::kRefit ? 2 * masses.size() : 0);
  std::size_t done = 0;
  const std::function<void()> tick = [&] {
    if (options.progress) options.progress(++done, total);
  };
  BestFit best = FitOnce(layout, lo, hi, masses, gains, options, {}, tick);
  if (!std::isfinite(best.start.cost)) {
    return Status::Failed(
        fmt::format("the fit failed: Ceres found no solution from any of {} starts", best.starts));
  }
  ScheduleModel& m = best.model;
  m.output_min = model->output_min;
  m.output_max = model->output_max;

  double sum_sq = 0.0, worst = 0.0;
  for (std::size_t k = 0; k < masses.size(); ++k) {
    const double e = m.Evaluate(masses[k]) - gains[k];
    sum_sq += e * e;
    worst = std::max(worst, std::abs(e));
  }
  TsFitReport& report = m.fit;
  report.points = static_cast<int>(masses.size());
  report.rmse = std::sqrt(sum_sq / static_cast<double>(masses.size()));
  report.max_abs_error = worst;
  report.iterations = best.start.iterations;
  report.starts = best.starts;
  report.termination = best.start.termination;
  report.membership = ToString(options.membership);
  m.provenance = options.provenance;
  m.provenance.tool_version = kVersion;

  // Leave-one-out (docs/fit.md): each point left out in turn, premises and consequents refitted on
  // the rest over the same domain (from the grid start and the full fit's premises), then
  // predicted; or, for large tables, the closed form with the premises fixed (LooMethod).
  report.loo_method = ToString(loo);
  if (loo == LooMethod::kPress) {
    double loo_sq = 0.0;
    for (double e : PressResiduals(m, masses, gains, options.smoothing)) loo_sq += e * e;
    report.loo_rmse = std::sqrt(loo_sq / static_cast<double>(masses.size()));
  } else if (loo == LooMethod::kRefit) {
    double loo_sq = 0.0;
    TsFitOptions loo_options = options;
    loo_options.restarts = 0;
    for (std::size_t k = 0; k < masses.size(); ++k) {
      std::vector<double> x, y;
      for (std::size_t j = 0; j < masses.size(); ++j) {
        if (j == k) continue;
        x.push_back(masses[j]);
        y.push_back(gains[j]);
      }
      const BestFit fold = FitOnce(layout, lo, hi, x, y, loo_options, {best.parameters}, tick);
      const double e = std::isfinite(fold.start.cost) ? fold.model.Evaluate(masses[k]) - gains[k]
                                                      : std::numeric_limits<double>::quiet_NaN();
      loo_sq += e * e;
    }
    report.loo_rmse = std::sqrt(loo_sq / static_cast<double>(masses.size()));
  } else {
    report.loo_rmse = std::nan("");
  }
  if (Status problem = m.Check(); !problem.ok()) {
    return Status::Failed(fmt::format("the fit produced an invalid model: {}", problem.message()));
  }
  *model = std::move(m);
  return {};
}

}  // namespace tandemtune
