#include "tandemtune/fit/form_fit.hpp"

#include <fmt/format.h>

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>

#include "tandemtune/core/version.hpp"

namespace tandemtune {

void FormBasis(const ScheduleModel& model, double x, std::span<double> phi) {
  std::fill(phi.begin(), phi.end(), 0.0);
  switch (model.form) {
    case ScheduleForm::kTs:
      return;
    case ScheduleForm::kAnalytic: {
      ScheduleModel unit = model;
      unit.law.kappa = 1.0;
      phi[0] = unit.Evaluate(x);
      return;
    }
    case ScheduleForm::kPoly: {
      const double lo = model.domain_min, hi = model.domain_max;
      const double u = (2.0 * x - lo - hi) / (hi - lo);
      double power = 1.0;
      for (double& p : phi) {
        p = power;
        power *= u;
      }
      return;
    }
    case ScheduleForm::kLut: {
      // The hat functions of the knots: the interpolation ScheduleModel::Evaluate does.
      const std::size_t n = phi.size();
      std::size_t j = 0;
      while (j + 2 < n && x > model.Knot(j + 1)) ++j;
      const double x0 = model.Knot(j), x1 = model.Knot(j + 1);
      const double t = std::clamp((x - x0) / (x1 - x0), 0.0, 1.0);
      phi[j] = 1.0 - t;
      phi[j + 1] = t;
      return;
    }
  }
}

namespace {

// The law's value at the domain's middle for κ = 1 [output unit]: κ's scale.
double LawScale(const ScheduleModel& m) {
  ScheduleModel unit = m;
  unit.law.kappa = 1.0;
  return unit.Evaluate(0.5 * (m.domain_min + m.domain_max));
}

}  // namespace

std::vector<double> FormParameters(const ScheduleModel& m) {
  const double width = m.domain_max - m.domain_min;
  std::vector<double> theta;
  switch (m.form) {
    case ScheduleForm::kTs:
      for (const TsRule& r : m.rules) {
        theta.push_back(r.slope * r.premise.b + r.intercept);
        theta.push_back(r.slope * width);
      }
      break;
    case ScheduleForm::kAnalytic:
      theta.push_back(m.law.kappa * LawScale(m));
      break;
    case ScheduleForm::kPoly:
    case ScheduleForm::kLut:
      theta = m.coefficients;
      break;
  }
  return theta;
}

void SetFormParameters(std::span<const double> theta, ScheduleModel* m) {
  const double width = m->domain_max - m->domain_min;
  switch (m->form) {
    case ScheduleForm::kTs:
      for (std::size_t i = 0; i < m->rules.size(); ++i) {
        TsRule& r = m->rules[i];
        r.slope = theta[2 * i + 1] / width;
        r.intercept = theta[2 * i] - r.slope * r.premise.b;
      }
      break;
    case ScheduleForm::kAnalytic:
      m->law.kappa = theta[0] / LawScale(*m);
      break;
    case ScheduleForm::kPoly:
    case ScheduleForm::kLut:
      m->coefficients.assign(theta.begin(), theta.end());
      break;
  }
}

Status FitLinearForm(std::span<const double> x, std::span<const double> y, const FormSpec& spec,
                     const AnalyticLaw& law, ScheduleModel* model) {
  const std::string name = ToString(spec);
  const std::size_t n = x.size();
  const std::size_t p = spec.form == ScheduleForm::kAnalytic ? 1
                        : spec.form == ScheduleForm::kPoly   ? static_cast<std::size_t>(spec.n) + 1
                                                             : static_cast<std::size_t>(spec.n);
  if (spec.form == ScheduleForm::kTs || p == 0)
    return Status::Invalid(name + ": not a linear form");
  if (n < std::max<std::size_t>(p, 2)) {
    return Status::Invalid(fmt::format("{} needs at least {} points (the table has {})", name,
                                       std::max<std::size_t>(p, 2), n));
  }
  ScheduleModel m = *model;
  m.form = spec.form;
  m.rules.clear();
  m.domain_min = x.front();
  m.domain_max = x.back();
  m.law = spec.form == ScheduleForm::kAnalytic ? law : AnalyticLaw{};
  m.law.kappa = 1.0;
  m.coefficients.assign(spec.form == ScheduleForm::kAnalytic ? 0 : p, 0.0);
  Eigen::MatrixXd a(n, p);
  Eigen::VectorXd b(n);
  std::vector<double> phi(p);
  for (std::size_t i = 0; i < n; ++i) {
    FormBasis(m, x[i], phi);
    for (std::size_t j = 0; j < p; ++j) a(i, j) = phi[j];
    b(i) = y[i];
  }
  if (!a.allFinite())
    return Status::Invalid(fmt::format("{}: the basis is not finite on the table's points", name));
  const Eigen::ColPivHouseholderQR<Eigen::MatrixXd> qr(a);
  if (static_cast<std::size_t>(qr.rank()) < p) {
    return Status::Invalid(fmt::format(
        "{}: the table's {} points do not determine its {} parameters (a knot with no point "
        "beside it?); use fewer",
        name, n, p));
  }
  const Eigen::VectorXd theta = qr.solve(b);
  if (spec.form == ScheduleForm::kAnalytic) {
    m.law.kappa = theta(0);
  } else {
    for (std::size_t j = 0; j < p; ++j) m.coefficients[j] = theta(j);
  }
  // The hat matrix's diagonal h_kk = |Q_k|² of the thin Q, for the exact leave-one-out residuals.
  const Eigen::MatrixXd q = qr.householderQ() * Eigen::MatrixXd::Identity(n, p);
  TsFitReport& f = m.fit;
  f = TsFitReport{};
  f.points = static_cast<int>(n);
  double sum = 0.0, press = 0.0;
  bool loo = n > p;
  for (std::size_t i = 0; i < n; ++i) {
    const double r = m.Evaluate(x[i]) - y[i];
    sum += r * r;
    f.max_abs_error = std::max(f.max_abs_error, std::abs(r));
    const double h = q.row(static_cast<Eigen::Index>(i)).squaredNorm();
    if (!(h < 1.0 - 1e-12)) loo = false;  // the point alone sets a parameter
    if (loo) press += (r / (1.0 - h)) * (r / (1.0 - h));
  }
  f.rmse = std::sqrt(sum / static_cast<double>(n));
  f.loo_rmse =
      loo ? std::sqrt(press / static_cast<double>(n)) : std::numeric_limits<double>::quiet_NaN();
  f.loo_method = loo ? "press" : "off";
  f.starts = 1;
  f.termination = "linear least squares";
  m.provenance.tool_version = kVersion;
  if (Status problem = m.Check(); !problem.ok()) return problem.WithContext(name);
  *model = std::move(m);
  return {};
}

}  // namespace tandemtune
