// The few operations of the right-hand side that a double and a SIMD batch of runs spell
// differently (docs/performance.md, "Batches of runs"): the Euler angles' sine and cosine, and the
// rotor command's saturation. Each is written once, as a sequence of IEEE operations that are
// exact or correctly rounded in every lane (+, −, ×, rounding to an integer, selection), so a
// batch's lane holds the same bits as the scalar run of the same model: the batched sweep and
// `simulate` agree bit for bit, on any SIMD width. No fused multiply-add anywhere:
// the project is compiled with -ffp-contract=off (the top-level CMakeLists.txt).
#pragma once

#include <cmath>
#include <xsimd/xsimd.hpp>

namespace tandemtune::lanes {

template <class A>
using Batch = xsimd::batch<double, A>;

inline double Round(double x) {
  return std::nearbyint(x);
}
inline double Floor(double x) {
  return std::floor(x);
}
inline double Select(bool mask, double a, double b) {
  return mask ? a : b;
}
/// a where `mask`, else b, for a Jet (or any scalar type) with a plain mask.
template <class T>
T Select(bool mask, const T& a, const T& b) {
  return mask ? a : b;
}
/// a and b, a or b, for masks: plain bools (a scalar or Jet lane) or a batch's lanes.
inline bool And(bool a, bool b) {
  return a && b;
}
inline bool Or(bool a, bool b) {
  return a || b;
}
template <class A>
xsimd::batch_bool<double, A> And(const xsimd::batch_bool<double, A>& a,
                                 const xsimd::batch_bool<double, A>& b) {
  return a & b;
}
template <class A>
xsimd::batch_bool<double, A> Or(const xsimd::batch_bool<double, A>& a,
                                const xsimd::batch_bool<double, A>& b) {
  return a | b;
}
template <class A>
Batch<A> Round(const Batch<A>& x) {
  return xsimd::nearbyint(x);
}
template <class A>
Batch<A> Floor(const Batch<A>& x) {
  return xsimd::floor(x);
}
template <class A>
Batch<A> Select(const xsimd::batch_bool<double, A>& mask, const Batch<A>& a, const Batch<A>& b) {
  return xsimd::select(mask, a, b);
}

/// Above this |x| [rad] the two-constant reduction below loses exactness; the C library's sin and
/// cos take over (an angle that large has diverged long before).
inline constexpr double kSinCosReducedRange = 1e5;

/// sin x and cos x of N angles x[0..N) with |x| ≤ kSinCosReducedRange: x = q π/2 + r with q the
/// nearest integer (Cody–Waite, π/2 in three parts, each q·part exact), the minimax polynomials
/// of Cephes on |r| ≤ π/4, then the quadrant q mod 4: within 2 ulp of the C library's
/// (tests/batch_test.cpp). Each angle's operations are those of N = 1; they go stage by stage
/// across the angles only so that their independent chains overlap.
template <std::size_t N, class T>
[[gnu::always_inline]] inline void SinCosReducedN(const T* x, T* s, T* c) {
  constexpr double kTwoOverPi = 0.63661977236758134308;
  constexpr double kPio2A = 1.57079625129699707031;  // π/2 = A + B + C
  constexpr double kPio2B = 7.54978941586159635335E-8;
  constexpr double kPio2C = 5.39030285815811905290E-15;
  T q[N], r[N], z[N], sp[N], cp[N];
  for (std::size_t i = 0; i < N; ++i) q[i] = Round(x[i] * kTwoOverPi);
  for (std::size_t i = 0; i < N; ++i)
    r[i] = ((x[i] - q[i] * kPio2A) - q[i] * kPio2B) - q[i] * kPio2C;
  for (std::size_t i = 0; i < N; ++i) z[i] = r[i] * r[i];
  // sin r = r + r z (((((s0 z − s1) z + s2) z − s3) z + s4) z − s5), Horner from the inside.
  for (std::size_t i = 0; i < N; ++i)
    sp[i] = 1.58962301576546568060E-10 * z[i] - 2.50507477628578072866E-8;
  for (std::size_t i = 0; i < N; ++i)
    cp[i] = -1.13585365213876817300E-11 * z[i] + 2.08757008419747316778E-9;
  for (std::size_t i = 0; i < N; ++i) sp[i] = sp[i] * z[i] + 2.75573136213857245213E-6;
  for (std::size_t i = 0; i < N; ++i) cp[i] = cp[i] * z[i] - 2.75573141792967388112E-7;
  for (std::size_t i = 0; i < N; ++i) sp[i] = sp[i] * z[i] - 1.98412698295895385996E-4;
  for (std::size_t i = 0; i < N; ++i) cp[i] = cp[i] * z[i] + 2.48015872888517045348E-5;
  for (std::size_t i = 0; i < N; ++i) sp[i] = sp[i] * z[i] + 8.33333333332211858878E-3;
  for (std::size_t i = 0; i < N; ++i) cp[i] = cp[i] * z[i] - 1.38888888888730564116E-3;
  for (std::size_t i = 0; i < N; ++i) sp[i] = sp[i] * z[i] - 1.66666666666666307295E-1;
  for (std::size_t i = 0; i < N; ++i) cp[i] = cp[i] * z[i] + 4.16666666666665929218E-2;
  for (std::size_t i = 0; i < N; ++i) {
    const T sin_r = r[i] + r[i] * z[i] * sp[i];
    const T cos_r = (1.0 - 0.5 * z[i]) + z[i] * z[i] * cp[i];
    const T n = q[i] - 4.0 * Floor(q[i] * 0.25);  // the quadrant, 0 to 3, exactly
    const auto odd = (n == T(1.0)) || (n == T(3.0));
    const T sin_abs = Select(odd, cos_r, sin_r), cos_abs = Select(odd, sin_r, cos_r);
    s[i] = Select(n >= T(2.0), -sin_abs, sin_abs);
    c[i] = Select((n == T(1.0)) || (n == T(2.0)), -cos_abs, cos_abs);
  }
}

/// SinCosReducedN of one angle.
template <class T>
void SinCosReduced(const T& x, T& s, T& c) {
  SinCosReducedN<1>(&x, &s, &c);
}

/// sin and cos of a double, with the same bits as every lane of the batch overload.
inline void SinCos(double x, double& s, double& c) {
  if (!(std::abs(x) <= kSinCosReducedRange)) {
    s = std::sin(x);
    c = std::cos(x);
    return;
  }
  SinCosReduced(x, s, c);
}

/// Lane by lane the double overload's result. (Only the C library is called for the lanes out
/// of range: the double overload itself is not compiled into a kernel, whose instruction set
/// another caller may lack; tests/batch_test.cpp checks the kernels' symbols.)
template <class A>
void SinCos(const Batch<A>& x, Batch<A>& s, Batch<A>& c) {
  SinCosReduced(x, s, c);
  if (xsimd::all(xsimd::abs(x) <= Batch<A>(kSinCosReducedRange))) return;
  alignas(64) double xs[Batch<A>::size], ss[Batch<A>::size], cs[Batch<A>::size];
  x.store_aligned(xs);
  s.store_aligned(ss);
  c.store_aligned(cs);
  for (std::size_t i = 0; i < Batch<A>::size; ++i) {
    if (!(std::abs(xs[i]) <= kSinCosReducedRange)) {  // as the double overload, lane by lane
      ss[i] = std::sin(xs[i]);
      cs[i] = std::cos(xs[i]);
    }
  }
  s = Batch<A>::load_aligned(ss);
  c = Batch<A>::load_aligned(cs);
}

/// A forward-mode Jet (value `a`, derivatives `v`): the double overload's value, so that the
/// Jacobian's f(x) is the right-hand side's to the bit, and d sin = cos dx, d cos = −sin dx.
template <class T>
requires requires(T t) {
  t.a;
  t.v;
}
void SinCos(const T& x, T& s, T& c) {
  double sa, ca;
  SinCos(x.a, sa, ca);
  s.a = sa, s.v = ca * x.v;
  c.a = ca, c.v = -sa * x.v;
}

/// sin and cos of N angles x[0..N): each the single angle's overload, the lanes of a batch
/// computed together (SinCosReducedN) where all of them are in its range.
template <std::size_t N, class T>
void SinCosEach(const T* x, T* s, T* c) {
  for (std::size_t i = 0; i < N; ++i) SinCos(x[i], s[i], c[i]);
}
template <std::size_t N, class A>
void SinCosEach(const Batch<A>* x, Batch<A>* s, Batch<A>* c) {
  SinCosReducedN<N>(x, s, c);
  bool in_range = true;
  for (std::size_t i = 0; i < N; ++i) {
    in_range = in_range && xsimd::all(xsimd::abs(x[i]) <= Batch<A>(kSinCosReducedRange));
  }
  if (in_range) return;
  for (std::size_t i = 0; i < N; ++i) SinCos(x[i], s[i], c[i]);
}

/// c raised to lo where it is below (c < lo ? lo : c), and lowered to hi where above.
template <class T>
T RaiseTo(const T& c, const T& lo) {
  return c < lo ? lo : c;
}
template <class T>
T LowerTo(const T& c, const T& hi) {
  return hi < c ? hi : c;
}
template <class A>
Batch<A> RaiseTo(const Batch<A>& c, const Batch<A>& lo) {
  return xsimd::select(c < lo, lo, c);
}
template <class A>
Batch<A> LowerTo(const Batch<A>& c, const Batch<A>& hi) {
  return xsimd::select(hi < c, hi, c);
}

}  // namespace tandemtune::lanes
