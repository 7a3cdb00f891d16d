// What the SUNDIALS integrators (cvode.cpp, arkode.cpp) share: the exact Jacobian's dense matrix
// and Eigen's LU behind SUNDIALS' matrix and linear-solver interfaces, and the gathering of the
// Jacobian's pattern into a compressed sparse column matrix for KLU.
#pragma once

#include <sundials/sundials_context.h>
#include <sundials/sundials_linearsolver.h>
#include <sundials/sundials_matrix.h>

#include <Eigen/Dense>
#include <cstddef>

namespace tandemtune {

/// A dense n×n matrix in an Eigen matrix (column-major), for the Jacobian of EvaluateJacobian.
SUNMatrix MakeDenseBlock(SUNContext context, Eigen::Index n);
/// The column-major values of a SUNDIALS dense matrix or of MakeDenseBlock's, and n.
double* MatrixData(SUNMatrix m, Eigen::Index* n);
/// Eigen's partial-pivoting LU as a SUNDIALS direct linear solver.
SUNLinearSolver MakeEigenLinearSolver(SUNContext context, sunindextype n);
/// The entries of the dense column-major n×n `dense` where `pattern` is set, into the CSC `jac`.
void GatherPattern(const char* pattern, const double* dense, std::size_t n, SUNMatrix jac);

}  // namespace tandemtune
