// CVODE's vector arithmetic, compiled with this project's optimisation. Private to lib/.
#pragma once

#include <nvector/nvector_serial.h>
#include <sunmatrix/sunmatrix_sparse.h>

namespace tandemtune {

/// Replaces the element-wise operations of the serial N_Vector `v` (and of every vector CVODE
/// clones from it, since a clone copies the operations table) with implementations that compute
/// exactly the same values, in the same order and with the same special cases as SUNDIALS'
/// serial vector, but compiled with this project's flags. Debian's SUNDIALS 6.4 library is built
/// without optimisation (its code keeps every operand on the stack), and in a stiff run of 63
/// states those loops cost more than the Newton matrix's factorizations (docs/performance.md).
/// Results are bit-for-bit those of the library's own operations unless the build contracts
/// a·x + b·y into fused multiply–adds (TANDEMTUNE_NATIVE on an FMA machine).
void UseOptimizedSerialOps(N_Vector v);

/// The same for a compressed-column sparse matrix (and its clones): zero, copy and c·A + I.
void UseOptimizedSparseOps(SUNMatrix m);

}  // namespace tandemtune
