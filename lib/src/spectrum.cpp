#include "tandemtune/core/spectrum.hpp"

#include <fmt/format.h>

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <cstring>
#include <map>
#include <memory>
#include <mutex>
#include <numbers>
#include <tuple>

#include "tandemtune/core/internal/integrators.hpp"

namespace tandemtune {
namespace {

static_assert(Spectrum::kMax == kMaxStateSize);

// A block's matrix and Eigen's solver for it, one per block size, made on the size's first use:
// the same size's later calls reuse their memory.
struct BlockSolver {
  explicit BlockSolver(int size) : matrix(size, size), solver(size) {}  // made in place, not copied
  Eigen::MatrixXd matrix;
  Eigen::EigenSolver<Eigen::MatrixXd> solver;
};

// The eigenvalues of a few blocks met lately, found by their entries: a sweep over a gain leaves
// the blocks the gain does not enter (the leader's, the reference's) the same from point to point.
struct KnownBlock {
  int size = 0;
  std::array<double, kMaxStateSize * kMaxStateSize> entries{};
  std::array<std::complex<double>, kMaxStateSize> eigenvalues{};
};
constexpr std::size_t kKnownBlocks = 4;

// One thread's scratch, made on its first call: the Jacobian, the components, the block solvers
// and the known blocks, so that no later call of the same sizes allocates.
struct Scratch {
  std::array<double, kMaxStateSize * kMaxStateSize> jacobian{};
  std::array<double, kMaxStateSize> dx{};
  // Tarjan's strongly connected components, iteratively.
  std::array<int, kMaxStateSize> index{}, low{}, stack{}, component{}, next_edge{}, calls{};
  std::array<bool, kMaxStateSize> on_stack{};
  std::array<int, kMaxStateSize> members{};
  std::array<std::unique_ptr<BlockSolver>, kMaxStateSize + 1> solvers;
  std::array<KnownBlock, kKnownBlocks> known;
  std::size_t next_known = 0;  // the entry a new block replaces, round robin
  std::array<double, kMaxStateSize * kMaxStateSize> entries{};  // the current block's, packed
};

Scratch& ThreadScratch() {
  thread_local std::unique_ptr<Scratch> scratch;
  if (!scratch) scratch = std::make_unique<Scratch>();
  return *scratch;
}

// The strongly connected components of the graph i → j where A(i, j) ≠ 0, numbered into
// s.component; returns their count.
int Components(Scratch& s, int n) {
  const auto edge = [&](int i, int j) { return i != j && s.jacobian[j * n + i] != 0.0; };
  std::fill(s.index.begin(), s.index.begin() + n, -1);
  int counter = 0, top = 0, components = 0;
  for (int root = 0; root < n; ++root) {
    if (s.index[root] >= 0) continue;
    int depth = 0;
    s.calls[depth] = root;
    s.index[root] = s.low[root] = counter++;
    s.stack[top++] = root;
    s.on_stack[root] = true;
    s.next_edge[root] = 0;
    while (depth >= 0) {
      const int v = s.calls[depth];
      if (s.next_edge[v] < n) {
        const int w = s.next_edge[v]++;
        if (!edge(v, w)) continue;
        if (s.index[w] < 0) {
          s.index[w] = s.low[w] = counter++;
          s.stack[top++] = w;
          s.on_stack[w] = true;
          s.next_edge[w] = 0;
          s.calls[++depth] = w;
        } else if (s.on_stack[w]) {
          s.low[v] = std::min(s.low[v], s.index[w]);
        }
        continue;
      }
      if (s.low[v] == s.index[v]) {
        int w;
        do {
          w = s.stack[--top];
          s.on_stack[w] = false;
          s.component[w] = components;
        } while (w != v);
        ++components;
      }
      if (--depth >= 0) {
        const int parent = s.calls[depth];
        s.low[parent] = std::min(s.low[parent], s.low[v]);
      }
    }
  }
  return components;
}

// The mixer's directions (docs/model.md §2, (M11)) as an orthonormal basis of one vehicle's four
// rotor speeds, columns collective, pitch, roll and yaw: rotor i's row holds its share of each.
constexpr double kHalf = 0.5, kRoot = 0.70710678118654752440;
constexpr double kMixer[4][4] = {{kHalf, -kRoot, 0.0, kHalf},
                                 {kHalf, 0.0, kRoot, -kHalf},
                                 {kHalf, kRoot, 0.0, kHalf},
                                 {kHalf, 0.0, -kRoot, -kHalf}};

// A ← Qᵀ A Q with Q the identity but for the mixer's basis on each vehicle's rotor speeds (an
// orthogonal similarity: the same eigenvalues). At hover the collective, the pitch, the roll and
// the yaw of a vehicle act on different axes, so in this basis the loop falls apart into blocks
// per axis, each far smaller than the whole. A new entry that is a sum of four terms cancelling to
// their round-off (below 1e-13 of the sum of their magnitudes) is exactly 0, and set so, so that
// the blocks separate; no other entry is touched.
void MixerBasis(const Model& model, int n, double* a) {
  const auto combine = [](const double* terms, const double(&q)[4][4], int j, int stride) {
    double sum = 0.0, scale = 0.0;
    for (int i = 0; i < 4; ++i) {
      const double term = terms[i * stride] * q[i][j];
      sum += term;
      scale += std::abs(term);
    }
    return std::abs(sum) <= 1e-13 * scale ? 0.0 : sum;
  };
  for (const std::size_t vehicle : {model.layout->leader(), model.layout->follower()}) {
    const int r = static_cast<int>(vehicle + vehicle_state::kRotor);
    double t[4];
    for (int row = 0; row < n; ++row) {  // A Q on the four columns
      for (int j = 0; j < 4; ++j) t[j] = combine(a + r * n + row, kMixer, j, n);
      for (int j = 0; j < 4; ++j) a[(r + j) * n + row] = t[j];
    }
    for (int col = 0; col < n; ++col) {  // Qᵀ (A Q) on the four rows
      for (int j = 0; j < 4; ++j) t[j] = combine(a + col * n + r, kMixer, j, 1);
      for (int j = 0; j < 4; ++j) a[col * n + r + j] = t[j];
    }
  }
}

}  // namespace

double Spectrum::Radius() const {
  double r = 0.0;
  for (const std::complex<double>& l : values()) r = std::max(r, std::abs(l));
  return r;
}

bool Grows(std::complex<double> lambda, double neutral) {
  const double magnitude = std::abs(lambda);
  return magnitude >= neutral && lambda.real() > 1e-7 * std::max(1.0, magnitude);
}

bool HasGrowingMode(const Spectrum& spectrum, double neutral) {
  for (const std::complex<double>& l : spectrum.values()) {
    if (Grows(l, neutral)) return true;
  }
  return false;
}

Spectrum LinearSpectrum(const Model& model, std::span<const double> x) {
  Spectrum out;
  const int n = static_cast<int>(x.size());
  out.size = x.size();
  Scratch& s = ThreadScratch();
  EvaluateJacobian(model, x.data(), s.dx.data(), s.jacobian.data());
  for (int k = 0; k < n * n; ++k) {
    if (!std::isfinite(s.jacobian[k])) return out;  // untrusted
  }
  MixerBasis(model, n, s.jacobian.data());
  const int components = Components(s, n);
  std::size_t next = 0;
  for (int c = 0; c < components; ++c) {
    int size = 0;
    for (int i = 0; i < n; ++i) {
      if (s.component[i] == c) s.members[size++] = i;
    }
    if (size == 1) {
      out.eigenvalues[next++] = s.jacobian[s.members[0] * n + s.members[0]];
      continue;
    }
    const auto entries = static_cast<std::size_t>(size) * static_cast<std::size_t>(size);
    for (int j = 0; j < size; ++j) {
      for (int i = 0; i < size; ++i) {
        s.entries[static_cast<std::size_t>(j * size + i)] =
            s.jacobian[s.members[j] * n + s.members[i]];
      }
    }
    // The same block met lately: its eigenvalues, the same bits (the solver is deterministic).
    const KnownBlock* known = nullptr;
    for (const KnownBlock& k : s.known) {
      if (k.size == size &&
          std::memcmp(k.entries.data(), s.entries.data(), entries * sizeof(double)) == 0) {
        known = &k;
        break;
      }
    }
    if (known == nullptr) {
      std::unique_ptr<BlockSolver>& b = s.solvers[static_cast<std::size_t>(size)];
      if (!b) b = std::make_unique<BlockSolver>(size);
      std::copy(s.entries.begin(), s.entries.begin() + static_cast<std::ptrdiff_t>(entries),
                b->matrix.data());
      b->solver.compute(b->matrix, /*computeEigenvectors=*/false);
      if (b->solver.info() != Eigen::Success) return out;
      KnownBlock& slot = s.known[s.next_known];
      s.next_known = (s.next_known + 1) % kKnownBlocks;
      slot.size = size;
      std::copy(s.entries.begin(), s.entries.begin() + static_cast<std::ptrdiff_t>(entries),
                slot.entries.begin());
      for (int i = 0; i < size; ++i)
        slot.eigenvalues[static_cast<std::size_t>(i)] = b->solver.eigenvalues()[i];
      known = &slot;
    }
    for (int i = 0; i < size; ++i)
      out.eigenvalues[next++] = known->eigenvalues[static_cast<std::size_t>(i)];
  }
  out.trusted = true;
  return out;
}

Spectrum HoverSpectrum(const Model& model) {
  std::array<double, kMaxStateSize> x{};
  const std::span<double> state(x.data(), model.layout->size());
  InitialState(model, state);
  return LinearSpectrum(model, state);
}

double Rk4NumericalDamping(std::complex<double> lambda, double h) {
  const std::complex<double> z = h * lambda;
  const std::complex<double> r = 1.0 + z * (1.0 + z * (0.5 + z * (1.0 / 6.0 + z / 24.0)));
  return lambda.real() - std::log(std::abs(r)) / h;
}

double GuardedRk4Step(const Spectrum& spectrum, double h_max, double horizon, double factor) {
  const double radius = spectrum.Radius();
  double h = radius > 0.0 ? std::min(h_max, factor / radius) : h_max;
  const double slowest = -10.0 / horizon, floor = 1.0 / horizon;
  const auto keeps_verdicts = [&](double step) {
    for (const std::complex<double>& l : spectrum.values()) {
      if (l.real() < slowest) continue;
      const double allowed = 0.1 * std::max(std::abs(l.real()), floor);
      if (!(std::abs(Rk4NumericalDamping(l, step)) <= allowed)) return false;
    }
    return true;
  };
  const double shrink = std::exp2(-1.0 / 8.0);
  for (int i = 0; i < 400 && !keeps_verdicts(h); ++i) h *= shrink;
  return h;
}

namespace {

int NeutralModes(const Spectrum& spectrum, double tolerance) {
  int neutral = 0;
  for (const std::complex<double>& l : spectrum.values()) neutral += std::abs(l) < tolerance;
  return neutral;
}

// The neutral modes of the scenario's composition at the embedded defaults: the structure's own
// (positions nothing holds, the quaternion's norm, the far end's held states). Computed once per
// composition and tolerance.
int StructuralNeutralModes(const Scenario& scenario, double tolerance) {
  Scenario defaults;
  defaults.simulation.coupling = scenario.simulation.coupling;
  defaults.follower.law = scenario.follower.law;
  defaults.follower.far_end_axes = scenario.follower.far_end_axes;
  defaults.grip.kind = scenario.grip.kind;
  using Key = std::tuple<Coupling, FollowerLawKind, AxisSet, GripKind, double>;
  static std::mutex lock;
  static std::map<Key, int> known;
  const Key key{defaults.simulation.coupling, defaults.follower.law, defaults.follower.far_end_axes,
                defaults.grip.kind, tolerance};
  {
    const std::lock_guard<std::mutex> hold(lock);
    if (const auto it = known.find(key); it != known.end()) return it->second;
  }
  const int neutral = NeutralModes(HoverSpectrum(BuildModel(defaults)), tolerance);
  const std::lock_guard<std::mutex> hold(lock);
  known.emplace(key, neutral);
  return neutral;
}

}  // namespace

ModeSummary LinearModes(const Scenario& scenario, double tolerance, bool keep_eigenvalues) {
  const Model model = BuildModel(scenario);
  const Spectrum spectrum = HoverSpectrum(model);
  ModeSummary s;
  s.states = static_cast<int>(spectrum.size);
  s.rightmost_real = -HUGE_VAL;
  for (const std::complex<double>& l : spectrum.values()) {
    const double magnitude = std::abs(l);
    if (!std::isfinite(magnitude)) continue;
    s.fastest = std::max(s.fastest, magnitude);
    if (keep_eigenvalues) {
      s.real.push_back(l.real());
      s.imag.push_back(l.imag());
    }
    if (magnitude < tolerance) {
      ++s.neutral;
      continue;
    }
    // The right-most mode; of a conjugate pair, the one with Im λ >= 0.
    if (l.real() > s.rightmost_real || (l.real() == s.rightmost_real && l.imag() > 0)) {
      s.rightmost_real = l.real();
      s.rightmost_hz = std::abs(l.imag()) / (2.0 * std::numbers::pi);
      s.rightmost_damping = -l.real() / magnitude;
    }
  }
  if (!spectrum.trusted) {
    s.untrusted = "a non-finite Jacobian entry or no convergence of the eigenvalues";
    return s;
  }
  const int structural = StructuralNeutralModes(scenario, tolerance);
  if (s.neutral > structural) {
    s.untrusted =
        fmt::format("{} neutral modes where the composition has {}", s.neutral, structural);
    return s;
  }
  s.trusted = true;
  s.stable = !HasGrowingMode(spectrum, tolerance);
  return s;
}

}  // namespace tandemtune
