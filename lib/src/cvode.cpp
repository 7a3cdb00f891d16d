// SUNDIALS CVODE, Adams–Moulton with fixed-point iteration (the closed loop is not stiff), as the
// accuracy reference (docs/model.md §5). Output samples come from CVODE's dense output (CV_NORMAL),
// so its internal steps are free of the 4 ms grid. The CVODE memory lives in the workspace and is
// re-used through CVodeReInit, so a run allocates nothing.
#include <cvode/cvode.h>
#include <nvector/nvector_serial.h>
#include <sundials/sundials_config.h>
#include <sundials/sundials_context.h>
#include <sunlinsol/sunlinsol_dense.h>
#include <sunmatrix/sunmatrix_dense.h>
#include <sunnonlinsol/sunnonlinsol_fixedpoint.h>

#include <algorithm>
#include <cmath>

#include "tandemtune/integrators.hpp"

namespace tandemtune {
namespace {

const char* CvodeFailure(int flag) {
  switch (flag) {
    case CV_TOO_MUCH_WORK:
      return "CVODE: too many steps between two output samples (CV_TOO_MUCH_WORK)";
    case CV_TOO_MUCH_ACC:
      return "CVODE: the tolerances cannot be met (CV_TOO_MUCH_ACC)";
    case CV_ERR_FAILURE:
      return "CVODE: repeated error-test failures (CV_ERR_FAILURE)";
    case CV_CONV_FAILURE:
      return "CVODE: repeated convergence failures (CV_CONV_FAILURE)";
    case CV_RHSFUNC_FAIL:
    case CV_FIRST_RHSFUNC_ERR:
    case CV_REPTD_RHSFUNC_ERR:
    case CV_UNREC_RHSFUNC_ERR:
      return "CVODE: the right-hand side failed";
    case CV_NLS_FAIL:
      return "CVODE: the nonlinear solver failed (CV_NLS_FAIL)";
    case CV_ILL_INPUT:
      return "CVODE: illegal input (CV_ILL_INPUT)";
    default:
      return "CVODE: solver error";
  }
}

class CvodeIntegrator final : public Workspace::Integrator {
 public:
  CvodeIntegrator() { SUNContext_Create(nullptr, &context_); }

  ~CvodeIntegrator() override {
    Release();
    SUNContext_Free(&context_);
  }

  IntegrationOutcome Integrate(const Model& model, const SimulationParams& numerics,
                               std::span<double> x, SampleSink& sink) override {
    IntegrationOutcome outcome;
    const auto n = static_cast<sunindextype>(x.size());
    if (memory_ == nullptr || n != size_ || numerics.cvode_max_order != max_order_ ||
        numerics.cvode_method != method_) {
      Create(n, numerics.cvode_max_order, numerics.cvode_method, x);
    }
    double* y = N_VGetArrayPointer(y_);
    std::copy(x.begin(), x.end(), y);
    model_ = &model;
    sink_ = &sink;
    rhs_non_finite_ = false;
    if (CVodeReInit(memory_, 0.0, y_) != CV_SUCCESS ||
        CVodeSStolerances(memory_, numerics.cvode_rtol, numerics.cvode_atol) != CV_SUCCESS ||
        CVodeSetMaxNumSteps(memory_, numerics.cvode_max_steps) != CV_SUCCESS) {
      outcome.solver_failed = true;
      outcome.message = CvodeFailure(CV_ILL_INPUT);
      return outcome;
    }
    const auto outputs =
        static_cast<std::size_t>(std::llround(numerics.horizon / numerics.output_step));
    if (sink.CheckState(x) && sink.OnSample(0, 0.0, x)) {
      for (std::size_t k = 1; k <= outputs; ++k) {
        const double t_out = static_cast<double>(k) * numerics.output_step;
        double t_reached = 0.0;
        const int flag = CVode(memory_, t_out, y_, &t_reached, CV_NORMAL);
        if (flag < 0) {
          std::copy(y, y + n, x.begin());  // the state CVODE reached, for the divergence check
          outcome.solver_failed = true;
          outcome.rhs_non_finite = rhs_non_finite_;
          outcome.message = CvodeFailure(flag);
          break;
        }
        std::copy(y, y + n, x.begin());
        if (!sink.CheckState(x) || !sink.OnSample(k, t_out, x)) break;
      }
    }
    // CVodeReInit reset the counters, so these are this run's.
    CVodeGetNumSteps(memory_, &outcome.stats.steps);
    CVodeGetNumRhsEvals(memory_, &outcome.stats.rhs_evals);
    model_ = nullptr;
    sink_ = nullptr;
    return outcome;
  }

 private:
  static int Rhs(sunrealtype /*t*/, N_Vector y, N_Vector ydot, void* user_data) {
    auto* self = static_cast<CvodeIntegrator*>(user_data);
    if (self->sink_->StopRequested()) return -1;  // unrecoverable: CVODE returns at once
    const double* x = N_VGetArrayPointer(y);
    double* dx = N_VGetArrayPointer(ydot);
    EvaluateDerivatives(*self->model_, x, dx);
    for (sunindextype i = 0; i < self->size_; ++i) {
      if (!std::isfinite(dx[i])) {
        self->rhs_non_finite_ = true;
        return 1;  // recoverable: CVODE retries with a smaller step, then gives up
      }
    }
    return 0;
  }

  // CVODE reports errors through this hook instead of printing them: the library does no I/O.
  static void SilentErrors(int, const char*, const char*, char*, void*) {}

  void Create(sunindextype n, int max_order, CvodeMethod method, std::span<const double> x) {
    Release();
    size_ = n;
    max_order_ = max_order;
    method_ = method;
    y_ = N_VNew_Serial(n, context_);
    std::copy(x.begin(), x.end(), N_VGetArrayPointer(y_));
    memory_ = CVodeCreate(method == CvodeMethod::kBdf ? CV_BDF : CV_ADAMS, context_);
    CVodeInit(memory_, &CvodeIntegrator::Rhs, 0.0, y_);
    CVodeSetUserData(memory_, this);
    CVodeSetErrHandlerFn(memory_, &CvodeIntegrator::SilentErrors, nullptr);
    CVodeSetMaxOrd(memory_, method == CvodeMethod::kBdf ? std::min(max_order, 5) : max_order);
    if (method == CvodeMethod::kBdf) {
      // Newton (CVODE's default nonlinear solver once a linear solver is attached) on a dense
      // matrix; the Jacobian by CVODE's difference quotients.
      matrix_ = SUNDenseMatrix(n, n, context_);
      linear_ = SUNLinSol_Dense(y_, matrix_, context_);
      CVodeSetLinearSolver(memory_, linear_, matrix_);
    } else {
      solver_ = SUNNonlinSol_FixedPoint(y_, 0, context_);
      CVodeSetNonlinearSolver(memory_, solver_);
    }
  }

  void Release() {
    if (memory_ != nullptr) CVodeFree(&memory_);
    if (solver_ != nullptr) SUNNonlinSolFree(solver_);
    if (linear_ != nullptr) SUNLinSolFree(linear_);
    if (matrix_ != nullptr) SUNMatDestroy(matrix_);
    if (y_ != nullptr) N_VDestroy(y_);
    memory_ = nullptr;
    solver_ = nullptr;
    linear_ = nullptr;
    matrix_ = nullptr;
    y_ = nullptr;
  }

  SUNContext context_ = nullptr;
  void* memory_ = nullptr;
  N_Vector y_ = nullptr;
  SUNNonlinearSolver solver_ = nullptr;
  SUNLinearSolver linear_ = nullptr;
  SUNMatrix matrix_ = nullptr;
  CvodeMethod method_ = CvodeMethod::kAdams;
  sunindextype size_ = 0;
  int max_order_ = 0;
  const Model* model_ = nullptr;
  SampleSink* sink_ = nullptr;
  bool rhs_non_finite_ = false;
};

}  // namespace

const char* SundialsVersion() {
  return SUNDIALS_VERSION;
}

std::unique_ptr<Workspace::Integrator> MakeCvodeIntegrator() {
  return std::make_unique<CvodeIntegrator>();
}

}  // namespace tandemtune
