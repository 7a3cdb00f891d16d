// CVODE's vector arithmetic as this project compiles it (lib/src/serial_vector_ops.hpp) against
// the SUNDIALS library's own serial operations: bit for bit, in every special case they have.
#include <gtest/gtest.h>
#include <nvector/nvector_serial.h>
#include <sundials/sundials_context.h>

#include <cstring>
#include <random>
#include <vector>

#include "serial_vector_ops.hpp"

namespace tandemtune {
namespace {

class SerialOps : public ::testing::Test {
 protected:
  static constexpr sunindextype kN = 63;
  void SetUp() override {
    SUNContext_Create(nullptr, &context_);
    std::mt19937_64 random(7);
    std::uniform_real_distribution<double> u(-3.0, 3.0);
    for (N_Vector* v : {&x_, &y_, &w_}) {
      *v = N_VNew_Serial(kN, context_);
      N_Vector made = *v;
      for (sunindextype i = 0; i < kN; ++i) NV_Ith_S(made, i) = u(random);
    }
    NV_Ith_S(x_, 5) = 0.0;  // a zero, for the reciprocals' and norms' edge
  }
  void TearDown() override {
    for (N_Vector v : {x_, y_, w_}) N_VDestroy(v);
    SUNContext_Free(&context_);
  }
  // A vector holding `from`'s values, with the library's operations or with ours.
  N_Vector Copy(N_Vector from, bool ours) const {
    N_Vector v = N_VClone(from);
    if (ours) UseOptimizedSerialOps(v);
    std::memcpy(N_VGetArrayPointer(v), N_VGetArrayPointer(from), kN * sizeof(double));
    return v;
  }
  static bool Same(N_Vector a, N_Vector b) {
    return std::memcmp(N_VGetArrayPointer(a), N_VGetArrayPointer(b), kN * sizeof(double)) == 0;
  }
  SUNContext context_ = nullptr;
  N_Vector x_ = nullptr, y_ = nullptr, w_ = nullptr;
};

TEST_F(SerialOps, LinearSumMatchesTheLibraryInEveryCaseAndAliasing) {
  const double coefficients[] = {1.0, -1.0, 0.0, 0.3, -0.3, 2.5, 1.0 / 3.0};
  int cases = 0;
  for (double a : coefficients) {
    for (double b : coefficients) {
      for (int alias = 0; alias < 3; ++alias) {  // z separate, z = x, z = y
        N_Vector r[2];
        for (int ours = 0; ours < 2; ++ours) {
          N_Vector x = Copy(x_, ours), y = Copy(y_, ours), z = Copy(w_, ours);
          N_Vector target = alias == 0 ? z : alias == 1 ? x : y;
          N_VLinearSum(a, x, b, y, target);
          r[ours] = Copy(target, false);
          N_VDestroy(x), N_VDestroy(y), N_VDestroy(z);
        }
        EXPECT_TRUE(Same(r[0], r[1])) << "a = " << a << ", b = " << b << ", alias " << alias;
        N_VDestroy(r[0]), N_VDestroy(r[1]);
        ++cases;
      }
    }
  }
  EXPECT_EQ(cases, 147);
}

TEST_F(SerialOps, TheOtherOperationsMatchTheLibrary) {
  N_Vector lib_x = Copy(x_, false), our_x = Copy(x_, true);
  N_Vector lib_z = Copy(w_, false), our_z = Copy(w_, true);
  EXPECT_EQ(N_VWrmsNorm(lib_x, y_), N_VWrmsNorm(our_x, y_));
  EXPECT_EQ(N_VWSqrSumLocal(lib_x, y_), N_VWSqrSumLocal(our_x, y_));
  EXPECT_EQ(N_VMaxNorm(lib_x), N_VMaxNorm(our_x));
  EXPECT_EQ(N_VMin(lib_x), N_VMin(our_x));
  for (double c : {1.0, -1.0, 0.7}) {
    N_VScale(c, lib_x, lib_z), N_VScale(c, our_x, our_z);
    EXPECT_TRUE(Same(lib_z, our_z)) << "scale " << c;
  }
  N_VScale(0.7, lib_z, lib_z), N_VScale(0.7, our_z, our_z);  // in place
  EXPECT_TRUE(Same(lib_z, our_z));
  N_VProd(lib_x, y_, lib_z), N_VProd(our_x, y_, our_z);
  EXPECT_TRUE(Same(lib_z, our_z));
  N_VDiv(y_, lib_x, lib_z), N_VDiv(y_, our_x, our_z);  // one division by zero: inf in both
  EXPECT_TRUE(Same(lib_z, our_z));
  N_VAbs(lib_x, lib_z), N_VAbs(our_x, our_z);
  EXPECT_TRUE(Same(lib_z, our_z));
  N_VInv(lib_x, lib_z), N_VInv(our_x, our_z);
  EXPECT_TRUE(Same(lib_z, our_z));
  N_VAddConst(lib_x, 0.1, lib_z), N_VAddConst(our_x, 0.1, our_z);
  EXPECT_TRUE(Same(lib_z, our_z));
  N_VConst(4.2, lib_z), N_VConst(4.2, our_z);
  EXPECT_TRUE(Same(lib_z, our_z));
  // A clone keeps the operations: CVODE clones the state vector for all of its own.
  N_Vector clone = N_VClone(our_x);
  EXPECT_EQ(clone->ops->nvlinearsum, our_x->ops->nvlinearsum);
  EXPECT_NE(clone->ops->nvlinearsum, lib_x->ops->nvlinearsum);
  for (N_Vector v : {lib_x, our_x, lib_z, our_z, clone}) N_VDestroy(v);
}

}  // namespace
}  // namespace tandemtune
