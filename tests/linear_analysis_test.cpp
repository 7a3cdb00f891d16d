// The linearised loop with its named inputs and outputs (linear_system.hpp): its A is the exact
// Jacobian the rest of the library uses, its input columns are the disturbances' own paths
// differentiated numerically, and the margins of a loop whose margins are known by hand come out
// as the hand calculation says.
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <cmath>
#include <complex>
#include <numbers>
#include <vector>

#include "tandemtune/core/composition.hpp"
#include "tandemtune/core/linear_system.hpp"
#include "tandemtune/core/model.hpp"
#include "tandemtune/core/scenario_schema.hpp"
#include "tandemtune/core/scenario_yaml.hpp"
#include "tandemtune/core/simulator.hpp"
#include "tandemtune/core/spectrum.hpp"

namespace tandemtune {
namespace {

Scenario Physical(double mass) {
  Scenario s;
  s.payload.mass = mass;
  for (auto [key, value] : {std::pair{"simulation.coupling", "physical"},
                            {"follower.law", "far_end"},
                            {"grip.kind", "pin"}}) {
    EXPECT_EQ(ApplyOverride(key, value, &s).message(), "") << key;
  }
  return s;
}

Scenario Paper(double mass) {
  Scenario s;
  s.payload.mass = mass;
  return s;
}

// A system whose one input-to-output transfer is L(s) = k / (s (s + 1) (s + 2)) in controllable
// canonical form.
LinearSystem ThirdOrder(double k) {
  LinearSystem s;
  s.states = 3, s.inputs = 1, s.outputs = 1;
  // x1' = x2, x2' = x3, x3' = −2 x2 − 3 x3 + u: s³ + 3 s² + 2 s.
  s.a = {0, 0, 0, 1, 0, -2, 0, 1, -3};  // column-major
  s.b = {0, 0, 1};
  s.c = {k, 0, 0};
  s.d = {0};
  return s;
}

TEST(Margins, OfAThirdOrderLoopAreTheHandCalculation) {
  // ∠L = −90° − atan ω − atan(ω/2) = −180° at ω = √2, where |L| = k/6: GM = 6/k. The gain
  // crossover solves ω² (ω² + 1)(ω² + 4) = k².
  const double k = 2.0;
  const LinearSystem s = ThirdOrder(k);
  const FrequencyResponse l(s, 0, 0);
  EXPECT_NEAR(std::abs(l.At(1.0) - k / (std::complex<double>(0, 1) * std::complex<double>(1, 1) *
                                        std::complex<double>(2, 1))),
              0.0, 1e-15);
  const LoopMargins m = Margins(l);
  EXPECT_NEAR(m.gm_up, 6.0 / k, 1e-12);
  EXPECT_NEAR(m.w_gm_up, std::sqrt(2.0), 1e-12);
  EXPECT_EQ(m.gm_down, 0.0);  // no phase crossover above |L| = 1
  // ω_c: the root of ω⁶ + 5 ω⁴ + 4 ω² − k² by bisection here, independently of Margins.
  double a = 0.1, b = 2.0;
  for (int i = 0; i < 200; ++i) {
    const double w = 0.5 * (a + b), p = w * w * (w * w + 1) * (w * w + 4) - k * k;
    (p > 0 ? b : a) = w;
  }
  const double wc = 0.5 * (a + b);
  const double pm = 180.0 - 90.0 - (std::atan(wc) + std::atan(wc / 2)) * 180.0 / std::numbers::pi;
  EXPECT_NEAR(m.w_pm, wc, 1e-12);
  EXPECT_NEAR(m.pm_deg, pm, 1e-10);
  EXPECT_NEAR(m.delay_margin, pm * std::numbers::pi / 180.0 / wc, 1e-10);
  // The peaks of |S| and |T| on a fine grid of their own, no finer than the margins' search.
  double ms = 0.0, mt = 0.0, st = 0.0;
  for (int i = 0; i <= 200000; ++i) {
    const double w = std::pow(10.0, -3.0 + 7.0 * i / 200000.0);
    const std::complex<double> v = l.At(w);
    ms = std::max(ms, 1.0 / std::abs(1.0 + v));
    mt = std::max(mt, std::abs(v / (1.0 + v)));
    st = std::max(st, std::abs((1.0 - v) / (1.0 + v)));
  }
  EXPECT_NEAR(m.ms, ms, 1e-8);
  EXPECT_NEAR(m.mt, mt, 1e-8);
  EXPECT_NEAR(m.disk_alpha, 2.0 / st, 1e-8);
  // The disk's gains and phase from its α (the balanced disk, σ = 0).
  EXPECT_NEAR(m.disk_gm_high, (2 + m.disk_alpha) / (2 - m.disk_alpha), 1e-12);
  EXPECT_LT(m.disk_gm_high, m.gm_up);  // a disk margin is never larger than the classical one
  EXPECT_LT(m.disk_pm_deg, m.pm_deg);
}

TEST(Margins, OfAnUnstableLoopShowNoPositivePhaseMargin) {
  const LoopMargins m = Margins(FrequencyResponse(ThirdOrder(8.0), 0, 0));  // GM 6/8 < 1
  EXPECT_NEAR(m.gm_down, 6.0 / 8.0, 1e-12);
  EXPECT_EQ(m.gm_up, HUGE_VAL);
  EXPECT_LT(m.pm_deg, 0.0);
  EXPECT_EQ(m.delay_margin, 0.0);
}

// The closed loop's A is the library's exact Jacobian, bit for bit, on both couplings.
TEST(Linearize, ItsAIsTheExactJacobian) {
  for (const Scenario& s : {Paper(2.5), Physical(2.5)}) {
    const Model m = BuildModel(s);
    const LinearSystem sys = LinearizeAtHover(m, 0.0, 0.0);
    const auto n = static_cast<std::size_t>(sys.states);
    ASSERT_EQ(n, m.layout->size());
    std::vector<double> x(n), dx(n), j(n * n);
    InitialState(m, x);
    EvaluateJacobian(m, x.data(), dx.data(), j.data());
    EXPECT_EQ(sys.a, j);
    EXPECT_EQ(sys.state_names[m.layout->leader_height()], "leader_z");
  }
}

// B's columns against central differences of the right-hand side through the paths the
// disturbances take in a simulation (a force-sensor bias, a mean wind with its drags) and through
// the leader's target; C's rows of Err_z and the heights are the states' differences.
TEST(Linearize, ItsInputsAreTheDisturbancesPathsDifferentiated) {
  for (const Scenario& s : {Paper(2.5), Physical(2.5)}) {
    const Model m = BuildModel(s);
    const double drag = 0.3, beam_drag = 0.2;
    const LinearSystem sys = LinearizeAtHover(m, drag, beam_drag);
    const auto n = static_cast<std::size_t>(sys.states);
    std::vector<double> x(n), plus(n), minus(n);
    InitialState(m, x);
    const auto difference = [&](auto set) {
      Model p = m, q = m;
      set(p, 1e-6);
      set(q, -1e-6);
      EvaluateDerivatives(p, x.data(), plus.data());
      EvaluateDerivatives(q, x.data(), minus.data());
      std::vector<double> column(n);
      for (std::size_t i = 0; i < n; ++i) column[i] = (plus[i] - minus[i]) / 2e-6;
      return column;
    };
    for (int axis = 0; axis < 3; ++axis) {
      SCOPED_TRACE(axis);
      const auto bias = difference([&](Model& d, double h) {
        d.disturbance.active = true;
        d.disturbance.force_bias[axis] = h;
      });
      const auto wind = difference([&](Model& d, double h) {
        d.disturbance.active = d.disturbance.wind = true;
        d.disturbance.drag = drag;
        d.disturbance.beam_drag = m.composition->has_beam ? beam_drag : 0.0;
        d.disturbance.wind_mean[axis] = h;
      });
      for (std::size_t i = 0; i < n; ++i) {
        const double scale = 1.0 + std::abs(bias[i]) + std::abs(wind[i]);
        EXPECT_NEAR(sys.B(static_cast<int>(i), port::kForceX + axis), bias[i], 1e-6 * scale) << i;
        EXPECT_NEAR(sys.B(static_cast<int>(i), port::kWindX + axis), wind[i], 1e-6 * scale) << i;
      }
    }
    const auto target = difference([](Model& d, double h) { d.reference.target[2] += h; });
    for (std::size_t i = 0; i < n; ++i) {
      EXPECT_NEAR(sys.B(static_cast<int>(i), port::kReferenceZ), target[i],
                  1e-6 * (1.0 + std::abs(target[i])));
    }
    const int zl = static_cast<int>(m.layout->leader_height()),
              zf = static_cast<int>(m.layout->follower_height());
    for (int j = 0; j < sys.states; ++j) {
      EXPECT_EQ(sys.C(port::kErrZ, j), j == zl ? 1.0 : j == zf ? -1.0 : 0.0);
      EXPECT_EQ(sys.C(port::kLeaderZ, j), j == zl ? 1.0 : 0.0);
    }
    for (int k = 0; k < sys.inputs; ++k) EXPECT_EQ(sys.D(port::kErrZ, k), 0.0);
  }
}

// The loop broken and closed again: at every frequency the closed loop's response from the break
// to the command is 1/(1 + L) − 1 = −L/(1 + L), computed from A itself, not from A_ol.
TEST(Linearize, TheBrokenLoopClosesToTheClosedLoop) {
  for (const Scenario& s : {Paper(1.0), Physical(5.0)}) {
    const LinearSystem sys = LinearizeAtHover(BuildModel(s), 0.0, 0.0);
    for (const LoopInfo& loop : LinearLoops()) {
      SCOPED_TRACE(loop.name);
      FrequencyResponse open;
      ASSERT_EQ(FrequencyResponse::OpenLoop(sys, loop, &open).message(), "");
      const FrequencyResponse closed(sys, loop.input, loop.output);
      for (double w : {0.01, 0.3, 1.0, 4.0, 20.0, 300.0}) {
        const std::complex<double> l = open.At(w), t = closed.At(w);
        EXPECT_LT(std::abs(t + l / (1.0 + l)), 1e-10 * (1.0 + std::abs(t))) << w;
      }
    }
  }
}

}  // namespace
}  // namespace tandemtune

namespace tandemtune {
namespace {

// The frequency responses against a dense LU of jω I − A itself in long double (Eigen's, with
// partial pivoting), no balancing and no Hessenberg form: within 1e-8 relative on both couplings,
// from the low frequencies near the neutral modes to the fast ones.
TEST(FrequencyResponse, IsTheDenseSolveOfTheLoop) {
  for (const Scenario& s : {Paper(1.0), Paper(2.5), Physical(2.5)}) {
    const LinearSystem sys = LinearizeAtHover(BuildModel(s), 0.3, 0.2);
    const int n = sys.states;
    const Eigen::Map<const Eigen::MatrixXd> a(sys.a.data(), n, n);
    double worst = 0.0;
    // The vertical paths (on the paper coupling a horizontal input reaches no height at all).
    for (int input : {port::kReferenceZ, port::kForceZ, port::kWindZ}) {
      for (int output : {port::kErrZ, port::kFollowerZ}) {
        const FrequencyResponse h(sys, input, output);
        for (double w : {0.05, 0.1, 0.5, 2.0, 10.0, 80.0}) {
          using Q = std::complex<long double>;
          using MatrixQ = Eigen::Matrix<Q, Eigen::Dynamic, Eigen::Dynamic>;
          MatrixQ m = -a.cast<long double>().cast<Q>();
          m.diagonal().array() += Q(0.0L, w);
          Eigen::Matrix<Q, Eigen::Dynamic, 1> b(n);
          Eigen::Matrix<Q, 1, Eigen::Dynamic> c(n);
          for (int i = 0; i < n; ++i) b[i] = sys.B(i, input), c[i] = sys.C(output, i);
          const Q exact = (c * m.partialPivLu().solve(b))(0) + Q(sys.D(output, input));
          const std::complex<double> direct(static_cast<double>(exact.real()),
                                            static_cast<double>(exact.imag()));
          if (exact == Q(0.0L)) {  // no path: far_end does not read the force along z
            EXPECT_EQ(h.At(w), std::complex<double>(0.0)) << input << " " << output << " " << w;
            continue;
          }
          const double e = std::abs(h.At(w) - direct) / std::abs(direct);
          EXPECT_LT(e, 1e-8) << input << " " << output << " " << w;
          worst = std::max(worst, e);
        }
      }
    }
    std::printf("frequency responses against the long-double solve: worst %.2e relative\n", worst);
  }
}

}  // namespace
}  // namespace tandemtune

namespace tandemtune {
namespace {

// A gain margin is a statement about the closed loop: the law's gains of the broken axis scaled by
// k scale L by k, so the loop linearised with its gains times 0.999 gm_up is stable at hover and
// with 1.001 gm_up it is not (spectrum.hpp's eigenvalues, not the frequency response).
TEST(Margins, AGainMarginIsWhereTheClosedLoopLosesStability) {
  struct Case {
    Scenario scenario;
    port::Input input;
    const char* p;
    const char* d;
  };
  const Case cases[] = {{Paper(2.5), port::kFollowerPitch, "follower.p_x", "follower.d_x"},
                        {Physical(5.0), port::kFollowerCollective, "follower.p_z", "follower.d_z"}};
  for (const Case& c : cases) {
    SCOPED_TRACE(c.p);
    const LinearSystem sys = LinearizeAtHover(BuildModel(c.scenario), 0.0, 0.0);
    const LoopInfo* loop = nullptr;
    for (const LoopInfo& l : LinearLoops()) {
      if (l.input == c.input) loop = &l;
    }
    ASSERT_NE(loop, nullptr);
    FrequencyResponse l;
    ASSERT_EQ(FrequencyResponse::OpenLoop(sys, *loop, &l).message(), "");
    const LoopMargins m = Margins(l);
    ASSERT_TRUE(std::isfinite(m.gm_up));
    ASSERT_GT(m.gm_up, 1.0);
    for (auto [factor, stable] : {std::pair{0.999, true}, {1.001, false}}) {
      Scenario s = c.scenario;
      for (const char* key : {c.p, c.d}) {
        const ParameterInfo* gain = FindParameter(key);
        gain->set(s, gain->get(s) * factor * m.gm_up);
      }
      EXPECT_EQ(!HasGrowingMode(HoverSpectrum(BuildModel(s))), stable) << factor;
    }
  }
}

}  // namespace
}  // namespace tandemtune
