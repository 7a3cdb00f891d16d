// What the SUNDIALS integrators (cvode.cpp, arkode.cpp) share: the exact Jacobian's dense matrix
// and Eigen's LU behind SUNDIALS' matrix and linear-solver interfaces, and the gathering of the
// Jacobian's pattern into a compressed sparse column matrix for KLU.
#pragma once

#include <sundials/sundials_context.h>
#include <sundials/sundials_linearsolver.h>
#include <sundials/sundials_matrix.h>
#include <sundials/sundials_nvector.h>

#include <Eigen/Dense>
#include <cstddef>
#include <vector>

#include "tandemtune/core/internal/integrators.hpp"

namespace tandemtune {

/// A dense n×n matrix in an Eigen matrix (column-major), for the Jacobian of EvaluateJacobian.
SUNMatrix MakeDenseBlock(SUNContext context, Eigen::Index n);
/// The column-major values of a SUNDIALS dense matrix or of MakeDenseBlock's, and n.
double* MatrixData(SUNMatrix m, Eigen::Index* n);
/// Eigen's partial-pivoting LU as a SUNDIALS direct linear solver.
SUNLinearSolver MakeEigenLinearSolver(SUNContext context, sunindextype n);
/// The entries of the dense column-major n×n `dense` where `pattern` is set, into the CSC `jac`.
void GatherPattern(const char* pattern, const double* dense, std::size_t n, SUNMatrix jac);

/// The problem a SUNDIALS integrator solves, and its callbacks (CVODE's and ARKODE's right-hand
/// side and Jacobian functions have one signature): give `Problem*` as the user data.
struct SundialsProblem {
  /// f(y): a stop request is unrecoverable (-1, the solver returns at once); a non-finite value
  /// recoverable (1, the solver retries smaller, then gives up) and remembered.
  static int Rhs(sunrealtype t, N_Vector y, N_Vector ydot, void* user_data);
  /// J = ∂f/∂y, exact (jacobian.cpp): on the pattern into a sparse matrix, or into a dense one.
  static int Jacobian(sunrealtype t, N_Vector y, N_Vector fy, SUNMatrix jac, void* user_data,
                      N_Vector tmp1, N_Vector tmp2, N_Vector tmp3);
  static void SilentErrors(int, const char*, const char*, char*, void*) {}

  const Model* model_ = nullptr;
  SampleSink* sink_ = nullptr;
  sunindextype size_ = 0;
  bool sparse_ = false;
  bool rhs_non_finite_ = false;
  std::vector<double> dense_jacobian_;  // the sparse path's n×n Jacobian, column-major
  std::vector<char> pattern_;           // and where it may be nonzero (JacobianPattern)
};

}  // namespace tandemtune
