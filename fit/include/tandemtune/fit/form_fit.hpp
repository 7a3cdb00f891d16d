// The fits of the schedule forms other than the TS model (docs/fit.md): each is linear in its
// parameters, so the fit is the linear least-squares solution (Eigen's column-pivoting QR), and
// the leave-one-out error is exact in closed form (PRESS, r_k / (1 − h_kk)).
#pragma once

#include <span>
#include <string>
#include <vector>

#include "tandemtune/core/status.hpp"
#include "tandemtune/fit/schedule_model.hpp"

namespace tandemtune {

/// Fits `spec` (analytic, poly:N or lut:N) to (x, y) points, x strictly ascending; the domain is
/// [min, max] of x. `law` gives the analytic form's constants (its kappa is fitted). Ok, and sets
/// *model's domain, form, coefficients or law and fit report; or invalid with a one-line error
/// naming the form ("poly:4 needs at least 5 points (the table has 3)").
Status FitLinearForm(std::span<const double> x, std::span<const double> y, const FormSpec& spec,
                     const AnalyticLaw& law, ScheduleModel* model);

/// The form's basis at x, as FitLinearForm uses it: the schedule is Σ_j θ_j φ_j(x) with θ the
/// coefficients (κ for the analytic form). `model` gives the domain (and the law).
void FormBasis(const ScheduleModel& model, double x, std::span<double> phi);

/// The schedule's free parameters, each in the output's unit so that one step size suits them all
/// (tune-schedule, docs/optimize.md): ts, per rule the consequent's value at the rule's centre and
/// its slope times the domain's width; analytic, κ times the law's value at the domain's middle;
/// poly, the coefficients; lut, the values. Model(...).Parameters() of them.
std::vector<double> FormParameters(const ScheduleModel& model);
/// The inverse: the model with these parameters, premises, knots and constants unchanged.
void SetFormParameters(std::span<const double> theta, ScheduleModel* model);

}  // namespace tandemtune
