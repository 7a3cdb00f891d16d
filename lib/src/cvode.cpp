// SUNDIALS CVODE: Adams–Moulton with fixed-point iteration (the paper closed loop is not stiff),
// the accuracy reference (docs/model.md §5); or BDF with a Newton iteration on a dense linear
// solver, its Jacobian exact by automatic differentiation (jacobian.cpp) or by CVODE's difference
// quotients, for the stiff physical coupling (docs/model.md §9). Output samples come from CVODE's
// dense output (CV_NORMAL), so its internal steps are free of the 4 ms grid. The CVODE memory lives
// in the workspace and is re-used through CVodeReInit, so a run allocates nothing.
#include <cvode/cvode.h>
#include <nvector/nvector_serial.h>
#include <sundials/sundials_config.h>
#include <sundials/sundials_context.h>
#include <sunlinsol/sunlinsol_klu.h>
#include <sunmatrix/sunmatrix_dense.h>
#include <sunmatrix/sunmatrix_sparse.h>
#include <sunnonlinsol/sunnonlinsol_fixedpoint.h>

#include <Eigen/Dense>
#include <algorithm>
#include <array>
#include <cmath>
#include <vector>

#include "serial_vector_ops.hpp"
#include "sundials_solvers.hpp"
#include "tandemtune/core/internal/integrators.hpp"

namespace tandemtune {
namespace {

Eigen::MatrixXd& Block(SUNMatrix m) {
  return *static_cast<Eigen::MatrixXd*>(m->content);
}

}  // namespace

// The Newton matrix when the Jacobian is ours (autodiff): an n×n column-major block whose copy and
// shift M = I − γJ, done by CVODE at every factorization, are plain vectorised loops (SUNDIALS'
// dense matrix does them element by element through its column pointers). The difference-quotient
// Jacobian needs SUNDIALS' own dense type and keeps it.
SUNMatrix MakeDenseBlock(SUNContext context, Eigen::Index n) {
  SUNMatrix m = SUNMatNewEmpty(context);
  m->content = new Eigen::MatrixXd(Eigen::MatrixXd::Zero(n, n));
  m->ops->getid = [](SUNMatrix) { return SUNMATRIX_CUSTOM; };
  m->ops->clone = [](SUNMatrix self) { return MakeDenseBlock(self->sunctx, Block(self).rows()); };
  m->ops->destroy = [](SUNMatrix self) {
    if (self == nullptr) return;
    delete &Block(self);
    self->content = nullptr;
    SUNMatFreeEmpty(self);
  };
  m->ops->zero = [](SUNMatrix self) -> int {
    Block(self).setZero();
    return SUNMAT_SUCCESS;
  };
  m->ops->copy = [](SUNMatrix from, SUNMatrix to) -> int {
    Block(to) = Block(from);  // same size: no allocation
    return SUNMAT_SUCCESS;
  };
  m->ops->scaleaddi = [](sunrealtype c, SUNMatrix self) -> int {
    Eigen::MatrixXd& a = Block(self);
    a *= c;
    a.diagonal().array() += 1.0;
    return SUNMAT_SUCCESS;
  };
  m->ops->space = [](SUNMatrix self, long* real, long* integer) -> int {
    *real = static_cast<long>(Block(self).size());
    *integer = 1;
    return SUNMAT_SUCCESS;
  };
  return m;
}

// The n×n column-major storage of either kind of Newton matrix.
double* MatrixData(SUNMatrix m, Eigen::Index* n) {
  if (SUNMatGetID(m) == SUNMATRIX_DENSE) {
    *n = static_cast<Eigen::Index>(SM_ROWS_D(m));
    return SM_DATA_D(m);
  }
  *n = Block(m).rows();
  return Block(m).data();
}

// The Newton iteration's linear solver: Eigen's partially pivoted LU of the dense matrix
// M = I − γJ that CVODE forms, several times faster than SUNDIALS' own dense LU (docs/physical.md
// has the measurement). Storage sized once; a factorization or a solve allocates nothing.
namespace {
using EigenLu = Eigen::PartialPivLU<Eigen::MatrixXd>;
}  // namespace

SUNLinearSolver MakeEigenLinearSolver(SUNContext context, sunindextype n) {
  SUNLinearSolver s = SUNLinSolNewEmpty(context);
  s->content = new EigenLu(static_cast<Eigen::Index>(n));
  s->ops->gettype = [](SUNLinearSolver) { return SUNLINEARSOLVER_DIRECT; };
  s->ops->setup = [](SUNLinearSolver self, SUNMatrix a) -> int {
    EigenLu& lu = *static_cast<EigenLu*>(self->content);
    Eigen::Index n = 0;
    const double* data = MatrixData(a, &n);
    lu.compute(Eigen::Map<const Eigen::MatrixXd>(data, n, n));
    // A zero pivot: CVODE retries with a smaller step (a recoverable failure).
    return (lu.matrixLU().diagonal().array() == 0.0).any() ? SUNLS_LUFACT_FAIL : SUNLS_SUCCESS;
  };
  s->ops->solve = [](SUNLinearSolver self, SUNMatrix, N_Vector x, N_Vector b, sunrealtype) -> int {
    const EigenLu& lu = *static_cast<EigenLu*>(self->content);
    const Eigen::Index n = lu.rows();
    Eigen::Map<Eigen::VectorXd> xv(N_VGetArrayPointer(x), n);
    xv = lu.solve(Eigen::Map<const Eigen::VectorXd>(N_VGetArrayPointer(b), n));
    return SUNLS_SUCCESS;
  };
  s->ops->free = [](SUNLinearSolver self) -> int {
    delete static_cast<EigenLu*>(self->content);
    self->content = nullptr;
    SUNLinSolFreeEmpty(self);
    return SUNLS_SUCCESS;
  };
  return s;
}

int SundialsProblem::Rhs(sunrealtype /*t*/, N_Vector y, N_Vector ydot, void* user_data) {
  auto* self = static_cast<SundialsProblem*>(user_data);
  if (self->sink_->StopRequested()) return -1;
  double* dx = N_VGetArrayPointer(ydot);
  EvaluateDerivatives(*self->model_, N_VGetArrayPointer(y), dx);
  for (sunindextype i = 0; i < self->size_; ++i) {
    if (!std::isfinite(dx[i])) {
      self->rhs_non_finite_ = true;
      return 1;
    }
  }
  return 0;
}

int SundialsProblem::Jacobian(sunrealtype /*t*/, N_Vector y, N_Vector /*fy*/, SUNMatrix jac,
                              void* user_data, N_Vector tmp1, N_Vector, N_Vector) {
  auto* self = static_cast<SundialsProblem*>(user_data);
  if (self->sparse_) {
    EvaluateJacobian(*self->model_, N_VGetArrayPointer(y), N_VGetArrayPointer(tmp1),
                     self->dense_jacobian_.data());
    GatherPattern(self->pattern_.data(), self->dense_jacobian_.data(),
                  static_cast<std::size_t>(self->size_), jac);
    return 0;
  }
  Eigen::Index n = 0;
  EvaluateJacobian(*self->model_, N_VGetArrayPointer(y), N_VGetArrayPointer(tmp1),
                   MatrixData(jac, &n));
  return 0;
}

void GatherPattern(const char* pattern, const double* dense, std::size_t n, SUNMatrix jac) {
  sunindextype* columns = SM_INDEXPTRS_S(jac);
  sunindextype* rows = SM_INDEXVALS_S(jac);
  double* values = SM_DATA_S(jac);
  sunindextype k = 0;
  for (std::size_t c = 0; c < n; ++c) {
    columns[c] = k;
    for (std::size_t r = 0; r < n; ++r) {
      if (pattern[c * n + r] == 0) continue;
      rows[k] = static_cast<sunindextype>(r);
      values[k] = dense[c * n + r];
      ++k;
    }
  }
  columns[n] = k;
}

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

class CvodeIntegrator final : public Workspace::Integrator, SundialsProblem {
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
    // `numerics` is resolved (ResolveIntegrator): the linear solver is sparse or dense.
    const bool sparse = numerics.cvode_method == CvodeMethod::kBdf &&
                        numerics.cvode_linear_solver == LinearSolverKind::kSparse;
    if (memory_ == nullptr || n != size_ || numerics.cvode_max_order != max_order_ ||
        numerics.cvode_method != method_ || numerics.cvode_jacobian != jacobian_ ||
        sparse != sparse_) {
      Create(n, numerics.cvode_max_order, numerics.cvode_method, numerics.cvode_jacobian, sparse,
             x);
    }
    double* y = N_VGetArrayPointer(y_);
    std::copy(x.begin(), x.end(), y);
    model_ = &model;
    sink_ = &sink;
    rhs_non_finite_ = false;
    if (sparse_) {
      // This model's pattern, and KLU's ordering and symbolic analysis redone for it at the first
      // factorization.
      JacobianPattern(model, x, dense_jacobian_.data(), pattern_.data());
      if (SUNLinSol_KLUReInit(linear_, matrix_, n * n, SUNKLU_REINIT_PARTIAL) != SUNLS_SUCCESS) {
        outcome.solver_failed = true;
        outcome.message = CvodeFailure(CV_ILL_INPUT);
        return outcome;
      }
    }
    if (CVodeReInit(memory_, 0.0, y_) != CV_SUCCESS ||
        CVodeSStolerances(memory_, numerics.rtol, numerics.atol) != CV_SUCCESS ||
        CVodeSetMaxNumSteps(memory_, numerics.cvode_max_steps) != CV_SUCCESS) {
      outcome.solver_failed = true;
      outcome.message = CvodeFailure(CV_ILL_INPUT);
      return outcome;
    }
    const auto outputs =
        static_cast<std::size_t>(std::llround(numerics.horizon / numerics.output_step));
    if (method_ == CvodeMethod::kBdf) {
      IntegrateSteps(numerics, outputs, x, sink, outcome);
    } else if (sink.CheckState(x) && sink.OnSample(0, 0.0, x)) {
      for (std::size_t k = 1; k <= outputs; ++k) {
        const double t_out = static_cast<double>(k) * numerics.output_step;
        double t_reached = 0.0;
        const int flag = CVode(memory_, t_out, y_, &t_reached, CV_NORMAL);
        if (flag < 0) {
          std::copy(y, y + n, x.begin());  // the state CVODE reached, for the divergence check
          Failed(flag, outcome);
          break;
        }
        std::copy(y, y + n, x.begin());
        if (!sink.CheckState(x) || !sink.OnSample(k, t_out, x)) break;
      }
    }
    // CVodeReInit reset the counters, so these are this run's.
    CVodeGetNumSteps(memory_, &outcome.stats.steps);
    CVodeGetNumRhsEvals(memory_, &outcome.stats.rhs_evals);
    if (method_ == CvodeMethod::kBdf) {
      CVodeGetNumJacEvals(memory_, &outcome.stats.jacobian_evals);
      CVodeGetNumLinSolvSetups(memory_, &outcome.stats.linear_setups);
      CVodeGetNumLinRhsEvals(memory_, &outcome.stats.jacobian_rhs_evals);
    }
    model_ = nullptr;
    sink_ = nullptr;
    return outcome;
  }

 private:
  // CVODE gave up with `flag`: why, and whether a non-finite right-hand side made it.
  void Failed(int flag, IntegrationOutcome& outcome) const {
    outcome.solver_failed = true;
    outcome.rhs_non_finite = rhs_non_finite_;
    outcome.message = CvodeFailure(flag);
  }

  // BDF: one internal step at a time to the horizon (a stop time, never overshot), the divergence
  // checked at every step end and the samples inside each step by cubic Hermite interpolation of
  // the components the sink reads, from the step ends' states and CVODE's derivatives there. A
  // stiff run takes a tenth as many steps as samples, so this spares CVODE's full-state
  // interpolation at every sample.
  void IntegrateSteps(const SimulationParams& numerics, std::size_t outputs, std::span<double> x,
                      SampleSink& sink, IntegrationOutcome& outcome) {
    const std::size_t n = x.size();
    double* y = N_VGetArrayPointer(y_);
    std::span<double> sample(sample_.data(), n);
    const std::span<const std::size_t> wanted = sink.SampleComponents();
    if (!sink.CheckState(x) || !sink.OnSample(0, 0.0, x)) return;
    if (CVodeSetStopTime(memory_, numerics.horizon) != CV_SUCCESS) {
      outcome.solver_failed = true;
      outcome.message = CvodeFailure(CV_ILL_INPUT);
      return;
    }
    std::copy(x.begin(), x.end(), x0_.begin());
    EvaluateDerivatives(*model_, x0_.data(), f0_.data());
    double t0 = 0.0;
    std::size_t k = 1;
    while (k <= outputs) {
      double t1 = 0.0;
      const int flag = CVode(memory_, numerics.horizon, y_, &t1, CV_ONE_STEP);
      std::copy(y, y + n, x.begin());
      if (flag < 0) {
        Failed(flag, outcome);
        return;
      }
      if (!sink.CheckState(x)) return;
      CVodeGetDky(memory_, t1, 1, dky_);
      const double* f1 = N_VGetArrayPointer(dky_);
      const bool last = flag == CV_TSTOP_RETURN || t1 >= numerics.horizon;
      if (!HermiteSamples(t0, t1 - t0, x0_.data(), f0_.data(), x.data(), f1, last,
                          numerics.output_step, outputs, k, sample, wanted, sink)) {
        return;
      }
      t0 = t1;
      std::copy(x.begin(), x.end(), x0_.begin());
      std::copy(f1, f1 + n, f0_.begin());
    }
  }

  void Create(sunindextype n, int max_order, CvodeMethod method, JacobianKind jacobian, bool sparse,
              std::span<const double> x) {
    Release();
    size_ = n;
    max_order_ = max_order;
    method_ = method;
    jacobian_ = jacobian;
    sparse_ = sparse;
    y_ = N_VNew_Serial(n, context_);
    dky_ = N_VNew_Serial(n, context_);
    UseOptimizedSerialOps(y_);  // before CVodeInit, which clones y_ for all its vectors
    UseOptimizedSerialOps(dky_);
    std::copy(x.begin(), x.end(), N_VGetArrayPointer(y_));
    memory_ = CVodeCreate(method == CvodeMethod::kBdf ? CV_BDF : CV_ADAMS, context_);
    CVodeInit(memory_, &SundialsProblem::Rhs, 0.0, y_);
    CVodeSetUserData(memory_, static_cast<SundialsProblem*>(this));
    CVodeSetErrHandlerFn(memory_, &SundialsProblem::SilentErrors, nullptr);
    CVodeSetMaxOrd(memory_, method == CvodeMethod::kBdf ? std::min(max_order, 5) : max_order);
    if (method == CvodeMethod::kBdf) {
      // Newton (CVODE's default nonlinear solver once a linear solver is attached); the
      // Jacobian exact, or by CVODE's difference quotients when none is set. With the exact one,
      // by default, KLU on its sparsity pattern (a sixth of the 63 × 63 entries for the force
      // law), ordered by AMD, which fills in least here (docs/physical.md); else a dense LU.
      if (sparse) {
        const auto entries = static_cast<std::size_t>(n * n);
        matrix_ = SUNSparseMatrix(n, n, n * n, CSC_MAT, context_);  // room for any pattern
        UseOptimizedSparseOps(matrix_);
        linear_ = SUNLinSol_KLU(y_, matrix_, context_);
        SUNLinSol_KLUSetOrdering(linear_, 0);  // AMD
        dense_jacobian_.assign(entries, 0.0);
        pattern_.assign(entries, 0);
      } else {
        matrix_ = jacobian == JacobianKind::kAutodiff
                      ? MakeDenseBlock(context_, static_cast<Eigen::Index>(n))
                      : SUNDenseMatrix(n, n, context_);
        linear_ = MakeEigenLinearSolver(context_, n);
      }
      CVodeSetLinearSolver(memory_, linear_, matrix_);
      if (jacobian == JacobianKind::kAutodiff) CVodeSetJacFn(memory_, &SundialsProblem::Jacobian);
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
    if (dky_ != nullptr) N_VDestroy(dky_);
    dky_ = nullptr;
    memory_ = nullptr;
    solver_ = nullptr;
    linear_ = nullptr;
    matrix_ = nullptr;
    y_ = nullptr;
  }

  SUNContext context_ = nullptr;
  void* memory_ = nullptr;
  N_Vector y_ = nullptr;
  N_Vector dky_ = nullptr;  // CVODE's derivative at a step end
  std::array<double, kMaxStateSize> x0_{}, f0_{}, sample_{};
  SUNNonlinearSolver solver_ = nullptr;
  SUNLinearSolver linear_ = nullptr;
  SUNMatrix matrix_ = nullptr;
  CvodeMethod method_ = CvodeMethod::kAdams;
  JacobianKind jacobian_ = JacobianKind::kAutodiff;
  int max_order_ = 0;
};

}  // namespace

const char* SundialsVersion() {
  return SUNDIALS_VERSION;
}

std::unique_ptr<Workspace::Integrator> MakeCvodeIntegrator() {
  return std::make_unique<CvodeIntegrator>();
}

}  // namespace tandemtune
