#include "tandemtune/optimize/refine.hpp"

#include <fmt/format.h>

#include <array>
#include <cmath>
#include <limits>
#include <nlopt.hpp>

#include "tandemtune/core/text.hpp"
#include "tandemtune/optimize/sweep.hpp"
#include "tandemtune/optimize/tuning_limits.hpp"

namespace tandemtune {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

struct Objective {
  const Scenario* base = nullptr;
  std::span<const RefineBound> bounds;
  Workspace* workspace = nullptr;
  StopToken stop;
  bool batch = true;
  nlopt::opt* opt = nullptr;
  bool stopped = false;
  int evals = 0;
  std::vector<double> best_x;
  double best = kInf;
  double best_error = kInf;  // the error there (PointResult::error)
  // tuning.constraint.*: evaluated at every point; `cobyla`: handed to NLopt as inequality
  // constraints (the objective then stays the objective where they break), else a breach is +inf.
  bool constrained = false, cobyla = false;
  std::vector<double> last_x;
  ConstraintValues last, best_constraints;

  // Never throws into NLopt: a run that is not ok is +inf.
  double operator()(const std::vector<double>& x) {
    Scenario s = *base;
    for (std::size_t i = 0; i < bounds.size(); ++i) bounds[i].param->set(s, x[i]);
    const PointResult p = EvaluatePoint(s, *workspace, stop, nullptr, batch);
    if (p.status == RunStatus::kStopped) {
      stopped = true;
      if (opt != nullptr) opt->force_stop();
      return kInf;
    }
    ++evals;
    // tuning_limits.hpp: a point that breaks an acceptance limit is no better than a failed run;
    // stability at hover is checked only where the point would become the best.
    double value = p.status == RunStatus::kOk && std::isfinite(p.objective) ? p.objective : kInf;
    if (ResultBreach(p, s) != Breach::kNone) value = kInf;
    last_x = x;
    last = constrained ? EvaluateConstraints(p, s) : ConstraintValues{};
    const bool feasible = last.Breached() == Constraint::kNone;
    if (!feasible && !cobyla) value = kInf;
    if (value < best && feasible && UnstableAtHover(s)) value = kInf;
    if (value < best && feasible) {
      best = value;
      best_x = x;
      best_error = p.error;
      best_constraints = last;
    }
    return value;
  }

  static double Call(const std::vector<double>& x, std::vector<double>& /*grad*/, void* self) {
    return (*static_cast<Objective*>(self))(x);
  }
};

using ConstraintCall = InequalityConstraint<Objective>;

nlopt::algorithm ToNlopt(RefineAlgorithm a) {
  switch (a) {
    case RefineAlgorithm::kNelderMead:
      return nlopt::LN_NELDERMEAD;
    case RefineAlgorithm::kSubplex:
      return nlopt::LN_SBPLX;
    case RefineAlgorithm::kCobyla:
      return nlopt::LN_COBYLA;
    case RefineAlgorithm::kBobyqa:
      return nlopt::LN_BOBYQA;
  }
  return nlopt::LN_NELDERMEAD;
}

}  // namespace

std::string NloptVersion() {
  int major = 0, minor = 0, bugfix = 0;
  nlopt::version(major, minor, bugfix);
  return fmt::format("{}.{}.{}", major, minor, bugfix);
}

const char* NloptResultName(int code) {
  const char* name = nlopt_result_to_string(static_cast<nlopt_result>(code));
  return name != nullptr ? name : "";
}

Status RefineOptions::Validate() const {
  if (!(xtol_abs > 0) || !std::isfinite(xtol_abs)) {
    return Status::InvalidField("xtol_abs", fmt::format("must be > 0 (got {})", xtol_abs));
  }
  if (!(ftol_abs >= 0) || !std::isfinite(ftol_abs)) {
    return Status::InvalidField("ftol_abs", fmt::format("must be >= 0 (got {})", ftol_abs));
  }
  if (max_evals < 1)
    return Status::InvalidField("max_evals", fmt::format("must be >= 1 (got {})", max_evals));
  return {};
}

RefineResult Minimize(const Scenario& base, std::span<const RefineBound> bounds,
                      const RefineOptions& options, Workspace& workspace, StopToken stop,
                      bool binding) {
  RefineResult refused;
  refused.value = kInf;
  if (Status problem = options.Validate(); !problem.ok()) {
    refused.status = problem.WithContext("options");
    return refused;
  }
  if (Status problem = Validate(base); !problem.ok()) {
    refused.status = problem.WithContext("scenario");
    return refused;
  }
  for (std::size_t i = 0; i < bounds.size(); ++i) {
    const RefineBound& b = bounds[i];
    std::string problem;
    if (b.param == nullptr) {
      problem = "no parameter (a misspelt key?)";
    } else if (b.param->type == ParamType::kChoice) {
      problem = fmt::format("{} is a choice, not a number", b.param->key);
    } else if (!std::isfinite(b.lower) || !std::isfinite(b.upper) || !std::isfinite(b.start) ||
               !std::isfinite(b.initial_step)) {
      problem = "bounds, start and step must be finite numbers";
    } else if (b.lower > b.upper) {
      problem = fmt::format("lower {} is above upper {}", b.lower, b.upper);
    } else if (Status range = CheckValue(*b.param, b.lower); !range.ok()) {
      problem = fmt::format("lower: {}: {}", b.param->key, range.message());
    } else if (Status range = CheckValue(*b.param, b.upper); !range.ok()) {
      problem = fmt::format("upper: {}: {}", b.param->key, range.message());
    }
    if (!problem.empty()) {
      refused.status = Status::Invalid(fmt::format("bounds[{}]: {}", i, problem));
      return refused;
    }
  }
  const unsigned dim = static_cast<unsigned>(bounds.size());
  Objective objective;
  objective.base = &base;
  objective.bounds = bounds;
  objective.workspace = &workspace;
  objective.stop = stop;
  objective.batch = options.batch;
  objective.constrained = HasConstraints(base.tuning);
  objective.cobyla = objective.constrained && binding;
  std::vector<double> x(dim), lower(dim), upper(dim), step(dim);
  for (unsigned i = 0; i < dim; ++i) {
    lower[i] = bounds[i].lower;
    upper[i] = bounds[i].upper;
    x[i] = std::min(std::max(bounds[i].start, lower[i]), upper[i]);
    step[i] = bounds[i].initial_step > 0 ? bounds[i].initial_step : 0.25 * (upper[i] - lower[i]);
  }
  objective(x);  // the start's own value: the result is never worse than it
  RefineResult result;
  const bool degenerate = [&] {
    for (unsigned i = 0; i < dim; ++i) {
      if (!(upper[i] > lower[i])) return true;
    }
    return dim == 0;
  }();
  nlopt::result code = nlopt::SUCCESS;
  if (!degenerate && options.max_evals > 1 && !objective.stopped) {
    nlopt::opt opt(objective.cobyla ? nlopt::LN_COBYLA : ToNlopt(options.algorithm), dim);
    objective.opt = &opt;
    std::vector<ConstraintCall> constraints;
    if (objective.cobyla) {
      const std::array<double, kConstraints> limits = ConstraintLimits(base.tuning);
      for (std::size_t i = 0; i < kConstraints; ++i) {
        if (limits[i] > 0.0) constraints.push_back({&objective, i});
      }
      for (ConstraintCall& c : constraints) {
        opt.add_inequality_constraint(&ConstraintCall::Call, &c, 0.0);
      }
    }
    opt.set_lower_bounds(lower);
    opt.set_upper_bounds(upper);
    opt.set_initial_step(step);
    opt.set_xtol_abs(options.xtol_abs);
    if (options.ftol_abs > 0) opt.set_ftol_abs(options.ftol_abs);
    opt.set_maxeval(options.max_evals - 1);
    opt.set_min_objective(&Objective::Call, &objective);
    double value = 0.0;
    try {
      code = opt.optimize(x, value);
    } catch (const nlopt::roundoff_limited&) {
      code = nlopt::ROUNDOFF_LIMITED;
    } catch (const nlopt::forced_stop&) {
      code = nlopt::FORCED_STOP;
    } catch (const std::bad_alloc&) {
      code = nlopt::OUT_OF_MEMORY;
    } catch (const std::invalid_argument&) {
      code = nlopt::INVALID_ARGS;
    } catch (const std::runtime_error&) {
      code = nlopt::FAILURE;
    }
    objective.opt = nullptr;
  }
  if (objective.stopped) result.status = Status::Interrupted();
  result.x = objective.best_x.empty() ? x : objective.best_x;
  result.value = objective.best;
  result.error_at_x = objective.best_error;
  result.constraints = objective.best_constraints;
  result.evals = objective.evals;
  result.nlopt_code = static_cast<int>(code);
  result.nlopt_name = NloptResultName(static_cast<int>(code));
  return result;
}

}  // namespace tandemtune
