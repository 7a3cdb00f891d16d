#include "serial_vector_ops.hpp"

#include <cmath>

namespace tandemtune {
namespace {

// Each operation below has the semantics of SUNDIALS 6.4's nvector_serial.c operation of the
// same name: the same special cases (which decide the rounding: c·(x + y) is not c·x + c·y) and
// the same summation order.

sunindextype Length(N_Vector v) {
  return NV_LENGTH_S(v);
}
double* Data(N_Vector v) {
  return NV_DATA_S(v);
}

void Axpy(double a, N_Vector x, N_Vector y) {  // y ← a·x + y
  const sunindextype n = Length(x);
  const double* xd = Data(x);
  double* yd = Data(y);
  if (a == 1.0) {
    for (sunindextype i = 0; i < n; ++i) yd[i] += xd[i];
  } else if (a == -1.0) {
    for (sunindextype i = 0; i < n; ++i) yd[i] -= xd[i];
  } else {
    for (sunindextype i = 0; i < n; ++i) yd[i] += a * xd[i];
  }
}

template <class Op>
void Binary(N_Vector x, N_Vector y, N_Vector z, Op op) {
  const sunindextype n = Length(x);
  const double* xd = Data(x);
  const double* yd = Data(y);
  double* zd = Data(z);
  for (sunindextype i = 0; i < n; ++i) zd[i] = op(xd[i], yd[i]);
}

template <class Op>
void Unary(N_Vector x, N_Vector z, Op op) {
  const sunindextype n = Length(x);
  const double* xd = Data(x);
  double* zd = Data(z);
  for (sunindextype i = 0; i < n; ++i) zd[i] = op(xd[i]);
}

void LinearSum(double a, N_Vector x, double b, N_Vector y, N_Vector z) {
  if (b == 1.0 && z == y) return Axpy(a, x, y);
  if (a == 1.0 && z == x) return Axpy(b, y, x);
  if (a == 1.0 && b == 1.0) return Binary(x, y, z, [](double p, double q) { return p + q; });
  if (a == 1.0 && b == -1.0) return Binary(x, y, z, [](double p, double q) { return p - q; });
  if (a == -1.0 && b == 1.0) return Binary(y, x, z, [](double p, double q) { return p - q; });
  if (a == 1.0 || b == 1.0) {  // c·v1 + v2
    const double c = a == 1.0 ? b : a;
    return a == 1.0 ? Binary(y, x, z, [c](double p, double q) { return (c * p) + q; })
                    : Binary(x, y, z, [c](double p, double q) { return (c * p) + q; });
  }
  if (a == -1.0 || b == -1.0) {  // c·v1 − v2
    const double c = a == -1.0 ? b : a;
    return a == -1.0 ? Binary(y, x, z, [c](double p, double q) { return (c * p) - q; })
                     : Binary(x, y, z, [c](double p, double q) { return (c * p) - q; });
  }
  if (a == b) return Binary(x, y, z, [a](double p, double q) { return a * (p + q); });
  if (a == -b) return Binary(x, y, z, [a](double p, double q) { return a * (p - q); });
  Binary(x, y, z, [a, b](double p, double q) { return (a * p) + (b * q); });
}

void Const(double c, N_Vector z) {
  const sunindextype n = Length(z);
  double* zd = Data(z);
  for (sunindextype i = 0; i < n; ++i) zd[i] = c;
}

void Scale(double c, N_Vector x, N_Vector z) {
  if (z == x) {
    const sunindextype n = Length(x);
    double* xd = Data(x);
    for (sunindextype i = 0; i < n; ++i) xd[i] *= c;
  } else if (c == 1.0) {
    Unary(x, z, [](double p) { return p; });
  } else if (c == -1.0) {
    Unary(x, z, [](double p) { return -p; });
  } else {
    Unary(x, z, [c](double p) { return c * p; });
  }
}

double WSqrSum(N_Vector x, N_Vector w) {
  const sunindextype n = Length(x);
  const double* xd = Data(x);
  const double* wd = Data(w);
  double sum = 0.0;
  for (sunindextype i = 0; i < n; ++i) {
    const double p = xd[i] * wd[i];
    sum += p * p;
  }
  return sum;
}

double WrmsNorm(N_Vector x, N_Vector w) {
  return std::sqrt(WSqrSum(x, w) / static_cast<double>(Length(x)));
}

double MaxNorm(N_Vector x) {
  const sunindextype n = Length(x);
  const double* xd = Data(x);
  double max = 0.0;
  for (sunindextype i = 0; i < n; ++i) {
    if (std::abs(xd[i]) > max) max = std::abs(xd[i]);
  }
  return max;
}

double Min(N_Vector x) {
  const sunindextype n = Length(x);
  const double* xd = Data(x);
  double min = xd[0];
  for (sunindextype i = 1; i < n; ++i) {
    if (xd[i] < min) min = xd[i];
  }
  return min;
}

// The saved library operations that the sparse matrix falls back on.
SUNMatrix (*library_sparse_clone)(SUNMatrix) = nullptr;
int (*library_sparse_scaleaddi)(double, SUNMatrix) = nullptr;

int SparseZero(SUNMatrix a) {  // no entries (the library also zeroes the values it keeps)
  sunindextype* columns = SM_INDEXPTRS_S(a);
  for (sunindextype j = 0; j <= SM_NP_S(a); ++j) columns[j] = 0;
  return SUNMAT_SUCCESS;
}

int SparseCopy(SUNMatrix a, SUNMatrix b) {  // B ← A, structure and values
  const sunindextype nnz = SM_INDEXPTRS_S(a)[SM_NP_S(a)];
  if (SM_NNZ_S(b) < nnz || SM_NP_S(b) != SM_NP_S(a)) return SUNMAT_ILL_INPUT;
  const sunindextype* ac = SM_INDEXPTRS_S(a);
  const sunindextype* ar = SM_INDEXVALS_S(a);
  const double* av = SM_DATA_S(a);
  sunindextype* bc = SM_INDEXPTRS_S(b);
  sunindextype* br = SM_INDEXVALS_S(b);
  double* bv = SM_DATA_S(b);
  for (sunindextype j = 0; j <= SM_NP_S(a); ++j) bc[j] = ac[j];
  for (sunindextype k = 0; k < nnz; ++k) {
    br[k] = ar[k];
    bv[k] = av[k];
  }
  return SUNMAT_SUCCESS;
}

int SparseScaleAddI(double c, SUNMatrix a) {  // A ← c·A + I, in place when the diagonal is stored
  const sunindextype* columns = SM_INDEXPTRS_S(a);
  const sunindextype* rows = SM_INDEXVALS_S(a);
  double* values = SM_DATA_S(a);
  const sunindextype np = SM_NP_S(a);
  for (sunindextype j = 0; j < np; ++j) {
    bool diagonal = false;
    for (sunindextype k = columns[j]; k < columns[j + 1]; ++k) diagonal |= rows[k] == j;
    if (!diagonal) return library_sparse_scaleaddi(c, a);
  }
  for (sunindextype j = 0; j < np; ++j) {
    for (sunindextype k = columns[j]; k < columns[j + 1]; ++k) {
      values[k] = c * values[k] + (rows[k] == j ? 1.0 : 0.0);
    }
  }
  return SUNMAT_SUCCESS;
}

SUNMatrix SparseClone(SUNMatrix a) {
  SUNMatrix b = library_sparse_clone(a);
  if (b != nullptr) UseOptimizedSparseOps(b);
  return b;
}

}  // namespace

void UseOptimizedSparseOps(SUNMatrix m) {
  if (library_sparse_clone == nullptr) {
    library_sparse_clone = m->ops->clone;
    library_sparse_scaleaddi = m->ops->scaleaddi;
  }
  m->ops->zero = SparseZero;
  m->ops->copy = SparseCopy;
  m->ops->scaleaddi = SparseScaleAddI;
  m->ops->clone = SparseClone;
}

void UseOptimizedSerialOps(N_Vector v) {
  N_Vector_Ops ops = v->ops;
  ops->nvlinearsum = LinearSum;
  ops->nvconst = Const;
  ops->nvprod = [](N_Vector x, N_Vector y, N_Vector z) {
    Binary(x, y, z, [](double p, double q) { return p * q; });
  };
  ops->nvdiv = [](N_Vector x, N_Vector y, N_Vector z) {
    Binary(x, y, z, [](double p, double q) { return p / q; });
  };
  ops->nvscale = Scale;
  ops->nvabs = [](N_Vector x, N_Vector z) { Unary(x, z, [](double p) { return std::abs(p); }); };
  ops->nvinv = [](N_Vector x, N_Vector z) { Unary(x, z, [](double p) { return 1.0 / p; }); };
  ops->nvaddconst = [](N_Vector x, double b, N_Vector z) {
    Unary(x, z, [b](double p) { return p + b; });
  };
  ops->nvmaxnorm = MaxNorm;
  ops->nvmaxnormlocal = MaxNorm;
  ops->nvwrmsnorm = WrmsNorm;
  ops->nvwsqrsumlocal = WSqrSum;
  ops->nvmin = Min;
  ops->nvminlocal = Min;
}

}  // namespace tandemtune
