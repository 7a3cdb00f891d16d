#include "tandemtune/core/linear_system.hpp"

#include <fmt/format.h>

#include <Eigen/Dense>
#include <algorithm>
#include <array>
#include <cmath>
#include <numbers>

#include "tandemtune/core/composition.hpp"
#include "tandemtune/core/internal/integrators.hpp"
#include "tandemtune/core/state_layout.hpp"
#include "tandemtune/core/vehicle.hpp"

namespace tandemtune {
namespace {

// "leader_z", "follower_w3", "sensor_2": a vehicle's states by their meaning, the rest by index.
std::vector<std::string> StateNames(const StateLayout& layout) {
  static constexpr const char* kVehicle[vehicle_state::kSize] = {
      "x",   "y", "z", "vx", "vy", "vz", "roll", "pitch",
      "yaw", "p", "q", "r",  "w1", "w2", "w3",   "w4"};
  std::vector<std::string> names(layout.size());
  for (const StateBlock& b : layout.blocks()) {
    const bool vehicle = b.name == "leader" || b.name == "follower";
    for (std::size_t i = 0; i < b.size; ++i) {
      names[b.offset + i] = vehicle ? b.name + "_" + kVehicle[i] : fmt::format("{}_{}", b.name, i);
    }
  }
  return names;
}

}  // namespace

LinearSystem LinearizeAtHover(const Model& model, double drag, double beam_drag) {
  Model m = model;  // the gust's drags; inactive, they change nothing else (docs/model.md §11)
  m.disturbance.drag = drag;
  m.disturbance.beam_drag = model.composition->has_beam ? beam_drag : 0.0;
  LinearSystem s;
  s.states = static_cast<int>(m.layout->size());
  s.inputs = static_cast<int>(port::kInputs);
  s.outputs = static_cast<int>(port::kOutputs);
  const auto n = static_cast<std::size_t>(s.states);
  s.a.resize(n * n);
  s.b.resize(n * port::kInputs);
  s.c.resize(port::kOutputs * n);
  s.d.resize(static_cast<std::size_t>(port::kOutputs) * port::kInputs);
  std::array<double, kMaxStateSize> x{};
  InitialState(m, std::span(x.data(), n));
  m.composition->linearization(m, x.data(), s.a.data(), s.b.data(), s.c.data(), s.d.data());
  s.state_names = StateNames(*m.layout);
  return s;
}

FrequencyResponse::FrequencyResponse(const LinearSystem& system, int input, int output) {
  const auto n = static_cast<std::size_t>(system.states);
  std::vector<double> c(n);
  for (std::size_t j = 0; j < n; ++j) c[j] = system.C(output, static_cast<int>(j));
  Reduce(system.a, system.b.data() + static_cast<std::size_t>(input) * n, c.data(),
         system.D(output, input), 1.0);
}

Status FrequencyResponse::OpenLoop(const LinearSystem& system, const LoopInfo& loop,
                                   FrequencyResponse* out) {
  const int in = static_cast<int>(loop.input), y = static_cast<int>(loop.output);
  if (system.D(y, in) != 0.0) {
    return Status::InvalidField(
        "loop", fmt::format("{}: its command depends on its own input directly", loop.name));
  }
  // Open at the break: the plant's input is u alone, so A_ol = A − B_L C_L.
  const auto n = static_cast<std::size_t>(system.states);
  std::vector<double> a = system.a, c(n);
  const double* b = system.b.data() + static_cast<std::size_t>(in) * n;
  for (std::size_t j = 0; j < n; ++j) c[j] = system.C(y, static_cast<int>(j));
  for (std::size_t j = 0; j < n; ++j) {
    for (std::size_t i = 0; i < n; ++i) a[j * n + i] -= b[i] * c[j];
  }
  FrequencyResponse r;
  r.Reduce(std::move(a), b, c.data(), 0.0, -1.0);
  *out = std::move(r);
  return {};
}

namespace {

// Balancing (Parlett and Reinsch, as LAPACK's dgebal without its permutations): A ← S⁻¹ A S with S
// diagonal, of powers of 2 so that it is exact, until each state's row and column have norms
// within a factor 2 of each other. The loop's states span rotor speeds of 10⁴ rpm and attitudes of
// 10⁻³ rad; balanced, the orthogonal reduction to Hessenberg form loses no small entry to the
// round-off of the large ones. Returns S's diagonal.
std::vector<double> Balance(std::vector<double>& a, int n) {
  std::vector<double> scale(static_cast<std::size_t>(n), 1.0);
  const auto at = [&](int i, int j) -> double& { return a[static_cast<std::size_t>(j * n + i)]; };
  for (bool done = false; !done;) {
    done = true;
    for (int i = 0; i < n; ++i) {
      double column = 0.0, row = 0.0;
      for (int j = 0; j < n; ++j) {
        if (j == i) continue;
        column += std::abs(at(j, i));
        row += std::abs(at(i, j));
      }
      if (column == 0.0 || row == 0.0) continue;
      double f = 1.0;
      const double total = column + row;
      while (column < row / 2.0) column *= 2.0, row /= 2.0, f *= 2.0;
      while (column >= row * 2.0) column /= 2.0, row *= 2.0, f /= 2.0;
      if ((column + row) / f < 0.95 * total) {
        done = false;
        scale[static_cast<std::size_t>(i)] *= f;
        for (int j = 0; j < n; ++j) at(i, j) /= f;
        for (int j = 0; j < n; ++j) at(j, i) *= f;
      }
    }
  }
  return scale;
}

}  // namespace

void FrequencyResponse::Reduce(std::vector<double> a, const double* b, const double* c, double d,
                               double sign) {
  n_ = static_cast<int>(std::sqrt(static_cast<double>(a.size())) + 0.5);
  // c (sI − A)⁻¹ b = (c S)(sI − S⁻¹ A S)⁻¹ (S⁻¹ b), then the same with Q of the Hessenberg form.
  const std::vector<double> scale = Balance(a, n_);
  Eigen::VectorXd bs(n_);
  Eigen::RowVectorXd cs(n_);
  for (int i = 0; i < n_; ++i) {
    bs[i] = b[i] / scale[static_cast<std::size_t>(i)];
    cs[i] = c[i] * scale[static_cast<std::size_t>(i)];
  }
  const Eigen::Map<const Eigen::MatrixXd> am(a.data(), n_, n_);
  const Eigen::HessenbergDecomposition<Eigen::MatrixXd> hd(am);
  const Eigen::MatrixXd h = hd.matrixH();
  const Eigen::MatrixXd q = hd.matrixQ();
  h_.assign(h.data(), h.data() + h.size());
  q_.assign(q.data(), q.data() + q.size());
  a_ = std::move(a);
  b_.assign(bs.data(), bs.data() + n_);
  c_.assign(cs.data(), cs.data() + n_);
  d_ = d;
  sign_ = sign;
}

std::complex<double> FrequencyResponse::At(double w) const {
  using C = std::complex<double>;
  const auto n = static_cast<std::size_t>(n_);
  // (jω I − H) by Gaussian elimination with partial pivoting: H has one subdiagonal, so each
  // column pivots between two rows, O(n²). The factors, and the row swaps, kept for two solves.
  std::vector<C> m(n * n), f(n), x(n), r(n), dx(n), y(n);
  std::vector<bool> swapped(n);
  for (std::size_t j = 0; j < n; ++j) {
    for (std::size_t i = 0; i < n && i <= j + 1; ++i) m[j * n + i] = -h_[j * n + i];
    m[j * n + j] += C(0.0, w);
  }
  for (std::size_t k = 0; k + 1 < n; ++k) {
    swapped[k] = std::abs(m[k * n + k + 1]) > std::abs(m[k * n + k]);
    if (swapped[k]) {
      for (std::size_t j = k; j < n; ++j) std::swap(m[j * n + k], m[j * n + k + 1]);
    }
    const C pivot = m[k * n + k];
    f[k] = pivot == C(0.0) ? C(0.0) : m[k * n + k + 1] / pivot;  // 0: a pole at jω
    if (f[k] == C(0.0)) continue;
    for (std::size_t j = k; j < n; ++j) m[j * n + k + 1] -= f[k] * m[j * n + k];
  }
  // Solves (jω I − H) v = Qᵀ u and returns Q v, into `out` (not `y`, its scratch).
  const auto solve = [&](const std::vector<C>& u, std::vector<C>& out) {
    for (std::size_t i = 0; i < n; ++i) {
      C sum = 0.0;
      for (std::size_t k = 0; k < n; ++k) sum += q_[i * n + k] * u[k];
      y[i] = sum;
    }
    for (std::size_t k = 0; k + 1 < n; ++k) {
      if (swapped[k]) std::swap(y[k], y[k + 1]);
      y[k + 1] -= f[k] * y[k];
    }
    for (std::size_t k = n; k-- > 0;) {
      C sum = y[k];
      for (std::size_t j = k + 1; j < n; ++j) sum -= m[j * n + k] * y[j];
      y[k] = sum / m[k * n + k];
    }
    for (std::size_t i = 0; i < n; ++i) out[i] = 0.0;
    for (std::size_t k = 0; k < n; ++k) {
      for (std::size_t i = 0; i < n; ++i) out[i] += q_[k * n + i] * y[k];
    }
  };
  // x = (jω I − A)⁻¹ b through the Hessenberg form, then one step of refinement with the residual
  // of A itself. The orthogonal reduction spreads its round-off over every state; refined, the
  // solution is accurate state by state, as a dense LU's is, so that an output which is the small
  // difference of two states (Err_z = z_L − z_F at low frequencies) keeps its digits.
  for (std::size_t i = 0; i < n; ++i) r[i] = b_[i];
  solve(r, x);
  for (std::size_t i = 0; i < n; ++i) r[i] = b_[i] - C(0.0, w) * x[i];
  for (std::size_t j = 0; j < n; ++j) {
    for (std::size_t i = 0; i < n; ++i) r[i] += a_[j * n + i] * x[j];
  }
  solve(r, dx);
  C out = d_;
  for (std::size_t i = 0; i < n; ++i) out += c_[i] * (x[i] + dx[i]);
  return sign_ * out;
}

namespace {

// The root of f between log-frequencies a and b (f(a), f(b) of opposite signs), by bisection to
// the last bit of ω.
template <class F>
double Bisect(const F& f, double a, double b) {
  double fa = f(std::exp(a));
  for (int i = 0; i < 200; ++i) {
    const double mid = 0.5 * (a + b);
    if (mid <= a || mid >= b) break;
    const double fm = f(std::exp(mid));
    if ((fm < 0.0) == (fa < 0.0)) {
      a = mid;
      fa = fm;
    } else {
      b = mid;
    }
  }
  return std::exp(0.5 * (a + b));
}

// The maximum of g near log-frequency x[i] (a grid maximum), by golden-section search over its two
// neighbours' interval; returns {ω, g(ω)}.
template <class G>
std::pair<double, double> Peak(const G& g, double lo, double hi) {
  constexpr double kRatio = 0.6180339887498949;
  double a = lo, b = hi;
  double c = b - kRatio * (b - a), d = a + kRatio * (b - a);
  double gc = g(std::exp(c)), gd = g(std::exp(d));
  for (int i = 0; i < 200 && b - a > 1e-14 * std::max(1.0, std::abs(a)); ++i) {
    if (gc > gd) {
      b = d, d = c, gd = gc;
      c = b - kRatio * (b - a);
      gc = g(std::exp(c));
    } else {
      a = c, c = d, gc = gd;
      d = a + kRatio * (b - a);
      gd = g(std::exp(d));
    }
  }
  const double x = gc > gd ? c : d;
  return {std::exp(x), std::max(gc, gd)};
}

}  // namespace

LoopMargins Margins(const FrequencyResponse& loop, double w_min, double w_max, int per_decade,
                    bool peaks) {
  using C = std::complex<double>;
  LoopMargins r;
  const double lo = std::log(w_min), hi = std::log(w_max);
  const auto count =
      static_cast<std::size_t>(std::ceil((hi - lo) / std::log(10.0) * per_decade)) + 1;
  std::vector<double> x(count);
  std::vector<C> l(count);
  for (std::size_t i = 0; i < count; ++i) {
    x[i] = lo + (hi - lo) * static_cast<double>(i) / static_cast<double>(count - 1);
    l[i] = loop.At(std::exp(x[i]));
  }
  const auto magnitude = [&](double w) { return std::abs(loop.At(w)) - 1.0; };
  const auto imaginary = [&](double w) { return loop.At(w).imag(); };
  bool any_pm = false;
  for (std::size_t i = 0; i + 1 < count; ++i) {
    // A gain crossover: |L| = 1.
    if ((std::abs(l[i]) < 1.0) != (std::abs(l[i + 1]) < 1.0)) {
      const double w = Bisect(magnitude, x[i], x[i + 1]);
      const C at = loop.At(w);
      double pm = 180.0 + std::arg(at) * 180.0 / std::numbers::pi;
      if (pm > 180.0) pm -= 360.0;
      if (pm < r.pm_deg) r.pm_deg = pm, r.w_pm = w;
      any_pm = true;
      const double delay = pm > 0.0 ? pm * std::numbers::pi / 180.0 / w : 0.0;
      r.delay_margin = std::min(r.delay_margin, delay);
    }
    // A phase crossover: Im L changes sign on the negative real axis.
    if ((l[i].imag() < 0.0) != (l[i + 1].imag() < 0.0) &&
        (l[i].real() < 0.0 || l[i + 1].real() < 0.0)) {
      const double w = Bisect(imaginary, x[i], x[i + 1]);
      const C at = loop.At(w);
      if (!(at.real() < 0.0) || !(std::abs(at.imag()) <= 1e-8 * std::abs(at))) continue;  // a pole
      const double k = 1.0 / std::abs(at);
      if (k > 1.0 && k < r.gm_up) r.gm_up = k, r.w_gm_up = w;
      if (k < 1.0 && k > r.gm_down) r.gm_down = k, r.w_gm_down = w;
    }
  }
  if (!any_pm) r.delay_margin = HUGE_VAL;
  if (!peaks) return r;
  // The peaks of |S|, |T| and |S − T| = |1 − L| / |1 + L|.
  const auto peak = [&](auto g, double& value, double& where) {
    std::size_t best = 0;
    for (std::size_t i = 0; i < count; ++i) {
      if (g(l[i]) > g(l[best])) best = i;
    }
    const auto at = [&](double w) { return g(loop.At(w)); };
    const auto [w, v] = Peak(at, x[best > 0 ? best - 1 : 0], x[std::min(best + 1, count - 1)]);
    value = std::max(v, g(l[best]));
    where = v >= g(l[best]) ? w : std::exp(x[best]);
  };
  peak([](C v) { return 1.0 / std::abs(1.0 + v); }, r.ms, r.w_ms);
  peak([](C v) { return std::abs(v) / std::abs(1.0 + v); }, r.mt, r.w_mt);
  double st = 0.0;
  peak([](C v) { return std::abs(1.0 - v) / std::abs(1.0 + v); }, st, r.w_disk);
  r.disk_alpha = 2.0 / st;
  const double a = r.disk_alpha;
  r.disk_gm_low = a < 2.0 ? (2.0 - a) / (2.0 + a) : 0.0;
  r.disk_gm_high = a < 2.0 ? (2.0 + a) / (2.0 - a) : HUGE_VAL;
  r.disk_pm_deg = 2.0 * std::atan(a / 2.0) * 180.0 / std::numbers::pi;
  return r;
}

}  // namespace tandemtune
