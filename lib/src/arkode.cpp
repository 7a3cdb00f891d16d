// `integrator: dirk`: SUNDIALS ARKODE's ARKStep with the whole right-hand side implicit, its
// default diagonally implicit Runge–Kutta method of order 4 with an embedded order-3 error
// estimate, at rtol and atol. Its Newton iteration uses what CVODE BDF does: the exact
// Jacobian, KLU on the model's pattern (or Eigen's dense LU, cvode_linear_solver). The samples come
// from the cubic Hermite between step ends, as CVODE BDF's do. The stiff-path study of
// docs/performance.md measured it against BDF and the explicit path.
#include <arkode/arkode_arkstep.h>
#include <nvector/nvector_serial.h>
#include <sunlinsol/sunlinsol_klu.h>
#include <sunmatrix/sunmatrix_sparse.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <vector>

#include "serial_vector_ops.hpp"
#include "sundials_solvers.hpp"
#include "tandemtune/core/internal/integrators.hpp"

namespace tandemtune {
namespace {

const char* ArkodeFailure(int flag) {
  switch (flag) {
    case ARK_TOO_MUCH_WORK:
      return "ARKODE: too many steps (ARK_TOO_MUCH_WORK)";
    case ARK_ERR_FAILURE:
      return "ARKODE: repeated error-test failures (ARK_ERR_FAILURE)";
    case ARK_CONV_FAILURE:
      return "ARKODE: repeated convergence failures (ARK_CONV_FAILURE)";
    case ARK_RHSFUNC_FAIL:
    case ARK_FIRST_RHSFUNC_ERR:
    case ARK_REPTD_RHSFUNC_ERR:
    case ARK_UNREC_RHSFUNC_ERR:
      return "ARKODE: the right-hand side failed";
    default:
      return "ARKODE: solver error";
  }
}

class ArkodeIntegrator final : public Workspace::Integrator, SundialsProblem {
 public:
  ArkodeIntegrator() { SUNContext_Create(nullptr, &context_); }
  ~ArkodeIntegrator() override {
    Release();
    SUNContext_Free(&context_);
  }

  IntegrationOutcome Integrate(const Model& model, const SimulationParams& numerics,
                               std::span<double> x, SampleSink& sink) override {
    IntegrationOutcome outcome;
    const auto n = static_cast<sunindextype>(x.size());
    const bool sparse = numerics.cvode_linear_solver == LinearSolverKind::kSparse;
    if (memory_ == nullptr || n != size_ || sparse != sparse_) Create(n, sparse, x);
    double* y = N_VGetArrayPointer(y_);
    std::copy(x.begin(), x.end(), y);
    model_ = &model;
    sink_ = &sink;
    rhs_non_finite_ = false;
    const auto fail = [&](int flag) {
      outcome.solver_failed = true;
      outcome.rhs_non_finite = rhs_non_finite_;
      outcome.message = ArkodeFailure(flag);
    };
    if (sparse_) {
      JacobianPattern(model, x, dense_jacobian_.data(), pattern_.data());
      if (SUNLinSol_KLUReInit(linear_, matrix_, n * n, SUNKLU_REINIT_PARTIAL) != SUNLS_SUCCESS) {
        fail(ARK_ILL_INPUT);
        return outcome;
      }
    }
    if (ARKStepReInit(memory_, nullptr, &SundialsProblem::Rhs, 0.0, y_) != ARK_SUCCESS ||
        ARKStepSStolerances(memory_, numerics.rtol, numerics.atol) != ARK_SUCCESS ||
        ARKStepSetMaxNumSteps(memory_, numerics.cvode_max_steps) != ARK_SUCCESS ||
        ARKStepSetStopTime(memory_, numerics.horizon) != ARK_SUCCESS) {
      fail(ARK_ILL_INPUT);
      return outcome;
    }
    const auto outputs =
        static_cast<std::size_t>(std::llround(numerics.horizon / numerics.output_step));
    std::span<double> sample(sample_.data(), x.size());
    const std::span<const std::size_t> wanted = sink.SampleComponents();
    if (sink.CheckState(x) && sink.OnSample(0, 0.0, x)) {
      std::copy(x.begin(), x.end(), x0_.begin());
      EvaluateDerivatives(model, x0_.data(), f0_.data());
      double t0 = 0.0;
      std::size_t k = 1;
      while (k <= outputs) {
        double t1 = 0.0;
        const int flag = ARKStepEvolve(memory_, numerics.horizon, y_, &t1, ARK_ONE_STEP);
        std::copy(y, y + n, x.begin());
        if (flag < 0) {
          fail(flag);
          break;
        }
        if (!sink.CheckState(x)) break;
        EvaluateDerivatives(model, x.data(), f1_.data());
        const bool last = flag == ARK_TSTOP_RETURN || t1 >= numerics.horizon;
        if (!HermiteSamples(t0, t1 - t0, x0_.data(), f0_.data(), x.data(), f1_.data(), last,
                            numerics.output_step, outputs, k, sample, wanted, sink)) {
          break;
        }
        t0 = t1;
        std::copy(x.begin(), x.end(), x0_.begin());
        std::copy(f1_.begin(), f1_.begin() + n, f0_.begin());
      }
    }
    long explicit_evals = 0, implicit_evals = 0;
    ARKStepGetNumSteps(memory_, &outcome.stats.steps);
    ARKStepGetNumRhsEvals(memory_, &explicit_evals, &implicit_evals);
    outcome.stats.rhs_evals = implicit_evals + outcome.stats.steps;  // + the samples' f(x1)
    ARKStepGetNumJacEvals(memory_, &outcome.stats.jacobian_evals);
    ARKStepGetNumLinSolvSetups(memory_, &outcome.stats.linear_setups);
    model_ = nullptr;
    sink_ = nullptr;
    return outcome;
  }

 private:
  void Create(sunindextype n, bool sparse, std::span<const double> x) {
    Release();
    size_ = n;
    sparse_ = sparse;
    y_ = N_VNew_Serial(n, context_);
    UseOptimizedSerialOps(y_);
    std::copy(x.begin(), x.end(), N_VGetArrayPointer(y_));
    memory_ = ARKStepCreate(nullptr, &SundialsProblem::Rhs, 0.0, y_, context_);
    ARKStepSetUserData(memory_, static_cast<SundialsProblem*>(this));
    ARKStepSetErrHandlerFn(memory_, &SundialsProblem::SilentErrors, nullptr);
    if (sparse) {
      const auto entries = static_cast<std::size_t>(n * n);
      matrix_ = SUNSparseMatrix(n, n, n * n, CSC_MAT, context_);
      UseOptimizedSparseOps(matrix_);
      linear_ = SUNLinSol_KLU(y_, matrix_, context_);
      SUNLinSol_KLUSetOrdering(linear_, 0);  // AMD
      dense_jacobian_.assign(entries, 0.0);
      pattern_.assign(entries, 0);
    } else {
      matrix_ = MakeDenseBlock(context_, static_cast<Eigen::Index>(n));
      linear_ = MakeEigenLinearSolver(context_, n);
    }
    ARKStepSetLinearSolver(memory_, linear_, matrix_);
    ARKStepSetJacFn(memory_, &SundialsProblem::Jacobian);
  }

  void Release() {
    if (memory_ != nullptr) ARKStepFree(&memory_);
    if (linear_ != nullptr) SUNLinSolFree(linear_);
    if (matrix_ != nullptr) SUNMatDestroy(matrix_);
    if (y_ != nullptr) N_VDestroy(y_);
    memory_ = nullptr;
    linear_ = nullptr;
    matrix_ = nullptr;
    y_ = nullptr;
  }

  SUNContext context_ = nullptr;
  void* memory_ = nullptr;
  N_Vector y_ = nullptr;
  SUNLinearSolver linear_ = nullptr;
  SUNMatrix matrix_ = nullptr;
  std::array<double, kMaxStateSize> x0_{}, f0_{}, f1_{}, sample_{};
};

}  // namespace

std::unique_ptr<Workspace::Integrator> MakeArkodeIntegrator() {
  return std::make_unique<ArkodeIntegrator>();
}

}  // namespace tandemtune
