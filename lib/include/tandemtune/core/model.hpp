// The constant closed-loop model derived from a Scenario: everything the right-hand side needs,
// computed once per run configuration (docs/model.md §2–§4), grouped by the part of the composed
// system that uses it. Immutable and shared between threads; the per-run state lives in the
// integrator's workspace (simulator.hpp).
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <memory>
#include <span>
#include <vector>

#include "tandemtune/core/run_status.hpp"
#include "tandemtune/core/scenario.hpp"
#include "tandemtune/core/state_layout.hpp"
#include "tandemtune/core/vehicle.hpp"

namespace tandemtune {

/// The leader's reference: the target stepped at t = 0 and its shaping filter (docs/model.md §3).
template <class P = double>
struct ReferenceModelT {
  AxesOf<P> start{};      ///< the leader's start, r_d(0) [m]
  AxesOf<P> target{};     ///< [m]
  P shaping_omega = 0.0;  ///< ω_n [rad/s]
  P shaping_zeta = 0.0;   ///< ζ [-]
};
using ReferenceModel = ReferenceModelT<double>;

template <class A, class B, class F>
void ForEachParameter(const ReferenceModelT<A>& from, ReferenceModelT<B>& to, F&& f) {
  for (int i = 0; i < 3; ++i) f(from.start[i], to.start[i]);
  for (int i = 0; i < 3; ++i) f(from.target[i], to.target[i]);
  f(from.shaping_omega, to.shaping_omega), f(from.shaping_zeta, to.shaping_zeta);
}
inline bool SameStructure(const ReferenceModel&, const ReferenceModel&) {
  return true;
}
static_assert(sizeof(ReferenceModel) == 64,
              "a member was added: walk it (ForEachParameter) or compare it (SameStructure)");

/// The leader's outer PD loop (docs/model.md §3, article eq. 2).
template <class P = double>
struct LeaderLawModelT {
  AxesOf<P> kp{};  ///< [1/s²]
  AxesOf<P> kd{};  ///< [1/s]
};
using LeaderLawModel = LeaderLawModelT<double>;

template <class A, class B, class F>
void ForEachParameter(const LeaderLawModelT<A>& from, LeaderLawModelT<B>& to, F&& f) {
  for (int i = 0; i < 3; ++i) f(from.kp[i], to.kp[i]);
  for (int i = 0; i < 3; ++i) f(from.kd[i], to.kd[i]);
}
inline bool SameStructure(const LeaderLawModel&, const LeaderLawModel&) {
  return true;
}
static_assert(sizeof(LeaderLawModel) == 48,
              "a member was added: walk it (ForEachParameter) or compare it (SameStructure)");

/// What the follower measures (docs/model.md §4): its force sensor and its IMU's filtered
/// acceleration.
template <class P = double>
struct SensorModelT {
  P accel_filter_rate = 0.0;  ///< N_a [1/s]
};
using SensorModel = SensorModelT<double>;

template <class A, class B, class F>
void ForEachParameter(const SensorModelT<A>& from, SensorModelT<B>& to, F&& f) {
  f(from.accel_filter_rate, to.accel_filter_rate);
}
inline bool SameStructure(const SensorModel&, const SensorModel&) {
  return true;
}
static_assert(sizeof(SensorModel) == 8,
              "a member was added: walk it (ForEachParameter) or compare it (SameStructure)");

/// The follower's admittance law (docs/model.md §4, article eqs. 10–12).
template <class P = double>
struct AdmittanceModelT {
  AxesOf<P> virtual_mass{};        ///< m_v [kg]
  AxesOf<P> damping{};             ///< c [N·s/m]
  AxesOf<P> stiffness{};           ///< K [N/m]
  P derivative_filter_rate = 0.0;  ///< N [1/s]
  /// P_x, P_y [rad/N]: the scenario's follower.p_x, p_y (P·m) over m
  P kp_x = 0.0, kp_y = 0.0;
  P kd_x = 0.0, kd_y = 0.0;                 ///< D_x, D_y [rad·s/N], follower.d_x, d_y over m
  P p_z = 0.0;                              ///< P_Z [rpm/N]
  P d_z = 0.0;                              ///< D_Z [rpm·s/N]
  bool far_end[3] = {false, false, false};  ///< far_end law: the axes rebuilt from the beam
};
using AdmittanceModel = AdmittanceModelT<double>;

template <class A, class B, class F>
void ForEachParameter(const AdmittanceModelT<A>& from, AdmittanceModelT<B>& to, F&& f) {
  for (int i = 0; i < 3; ++i) f(from.virtual_mass[i], to.virtual_mass[i]);
  for (int i = 0; i < 3; ++i) f(from.damping[i], to.damping[i]);
  for (int i = 0; i < 3; ++i) f(from.stiffness[i], to.stiffness[i]);
  f(from.derivative_filter_rate, to.derivative_filter_rate);
  f(from.kp_x, to.kp_x), f(from.kp_y, to.kp_y), f(from.kd_x, to.kd_x), f(from.kd_y, to.kd_y);
  f(from.p_z, to.p_z), f(from.d_z, to.d_z);
}
inline bool SameStructure(const AdmittanceModel& a, const AdmittanceModel& b) {
  return a.far_end[0] == b.far_end[0] && a.far_end[1] == b.far_end[1] &&
         a.far_end[2] == b.far_end[2];
}
static_assert(sizeof(AdmittanceModel) == 136,
              "a member was added: walk it (ForEachParameter) or compare it (SameStructure)");
template <class A, class B>
void CopyStructure(const AdmittanceModelT<A>& from, AdmittanceModelT<B>& to) {
  for (int i = 0; i < 3; ++i) to.far_end[i] = from.far_end[i];
}

/// The beam and its grips in the physical coupling (docs/model.md §9).
template <class P = double>
struct BeamModelT {
  P mass = 0.0;                 ///< m_P [kg]
  P estimated_mass = 0.0;       ///< m̂_P, whose weight share the sensor removes (M46) [kg]
  P half_length = 0.0;          ///< L_b/2 [m]
  P inertia_axial = 0.0;        ///< m_P r_b²/2 [kg·m²]
  P inertia_transverse = 0.0;   ///< m_P (3 r_b² + L_b²)/12 [kg·m²]
  P static_deflection = 0.0;    ///< δ = m_P g / (2 k_g), each grip at hover [m]
  bool rigid = false;           ///< rigid grips (a moment) or pins
  P stiffness = 0.0;            ///< k_g [N/m]
  P damping = 0.0;              ///< c_g [N·s/m]
  P twist_damping = 0.0;        ///< c_t [N·m·s/rad]
  P rot_stiffness = 0.0;        ///< k_r [N·m/rad]
  P rot_damping = 0.0;          ///< c_r [N·m·s/rad]
  P sin_divergence_tilt = 0.0;  ///< sin of the tilt that diverges [-]
  P sin_max_tilt = 0.0;         ///< sin of acceptance.max_tilt, beyond which a run is tilted [-]
  P divergence_stretch = 0.0;   ///< [m]
};
using BeamModel = BeamModelT<double>;

template <class A, class B, class F>
void ForEachParameter(const BeamModelT<A>& e, BeamModelT<B>& g, F&& f) {
  f(e.mass, g.mass), f(e.estimated_mass, g.estimated_mass), f(e.half_length, g.half_length);
  f(e.inertia_axial, g.inertia_axial), f(e.inertia_transverse, g.inertia_transverse);
  f(e.static_deflection, g.static_deflection), f(e.stiffness, g.stiffness);
  f(e.damping, g.damping), f(e.twist_damping, g.twist_damping);
  f(e.rot_stiffness, g.rot_stiffness), f(e.rot_damping, g.rot_damping);
  f(e.sin_divergence_tilt, g.sin_divergence_tilt), f(e.sin_max_tilt, g.sin_max_tilt);
  f(e.divergence_stretch, g.divergence_stretch);
}
inline bool SameStructure(const BeamModel& a, const BeamModel& b) {
  return a.rigid == b.rigid;
}
static_assert(sizeof(BeamModel) == 120,
              "a member was added: walk it (ForEachParameter) or compare it (SameStructure)");
template <class A, class B>
void CopyStructure(const BeamModelT<A>& from, BeamModelT<B>& to) {
  to.rigid = from.rigid;
}

/// What one Monte Carlo sample's truth adds to the design (docs/model.md §11): the constant parts
/// (biases, the mean wind, the drags) and the parameters of its held noise, which
/// DisturbanceGenerator (disturbance.hpp) turns into the inputs of each output interval. Inactive
/// in the design model itself.
template <class P = double>
struct DisturbanceModelT {
  bool active = false;      ///< this model is a sample's truth with disturbances
  bool held = false;        ///< ... some of them noise, held over each output interval
  bool fixed_step = false;  ///< the scenario's samples have held noise: every run of it uses RK4
  bool wind = false;        ///< a mean wind or turbulence acts through the drags
  AxesOf<P> force_bias{};   ///< this sample's force sensor bias [N]
  AxesOf<P> accel_bias{};   ///< this sample's accelerometer bias [m/s²]
  AxesOf<P> wind_mean{};    ///< [m/s]
  P drag = 0.0;             ///< each vehicle's [N·s/m]
  P beam_drag = 0.0;        ///< the physical beam's [N·s/m]
  // The held noise: key (seed, sample) of its generator, the hold Δt_out and the spectra, alike
  // for every sample of a scenario (double also in a batch: they shape a run, not one lane).
  std::uint64_t seed = 0, sample = 0;
  double hold_step = 0.0;            ///< Δt_out [s]
  double force_noise = 0.0;          ///< σ_F at the sensor's output [N]
  double force_bandwidth = 0.0;      ///< f_F; 0: white [Hz]
  double force_drift = 0.0;          ///< q, the offset's random walk [N/√s]
  double force_drift_start[3] = {};  ///< this sample's drift at t = 0, since the tare [N]
  double accel_noise = 0.0;          ///< σ_a [m/s²]
  double leader_noise = 0.0;         ///< σ_p [m]
  double turbulence = 0.0;           ///< σ_g of each gust component [m/s]
  double gust_tau_horizontal = 0.0;  ///< L_u / V [s]
  double gust_tau_vertical = 0.0;    ///< L_w / V [s]
};
using DisturbanceModel = DisturbanceModelT<double>;

template <class A, class B, class F>
void ForEachParameter(const DisturbanceModelT<A>& d, DisturbanceModelT<B>& h, F&& f) {
  for (int i = 0; i < 3; ++i) f(d.force_bias[i], h.force_bias[i]);
  for (int i = 0; i < 3; ++i) f(d.accel_bias[i], h.accel_bias[i]);
  for (int i = 0; i < 3; ++i) f(d.wind_mean[i], h.wind_mean[i]);
  f(d.drag, h.drag), f(d.beam_drag, h.beam_drag);
}
/// The flags, the noise's key and its spectra: what a batch's lanes share.
template <class A, class B>
void CopyStructure(const DisturbanceModelT<A>& d, DisturbanceModelT<B>& e) {
  e.active = d.active, e.held = d.held, e.fixed_step = d.fixed_step, e.wind = d.wind;
  e.seed = d.seed, e.sample = d.sample, e.hold_step = d.hold_step;
  e.force_noise = d.force_noise, e.force_bandwidth = d.force_bandwidth;
  e.force_drift = d.force_drift;
  e.accel_noise = d.accel_noise, e.leader_noise = d.leader_noise;
  e.turbulence = d.turbulence, e.gust_tau_horizontal = d.gust_tau_horizontal;
  e.gust_tau_vertical = d.gust_tau_vertical;
}
inline bool SameStructure(const DisturbanceModel& d, const DisturbanceModel& e) {
  // The key (seed, sample) and the drift's start differ between lanes: each lane's generator is
  // its own.
  return d.active == e.active && d.held == e.held && d.fixed_step == e.fixed_step &&
         d.wind == e.wind && d.hold_step == e.hold_step && d.force_noise == e.force_noise &&
         d.force_bandwidth == e.force_bandwidth && d.force_drift == e.force_drift &&
         d.accel_noise == e.accel_noise && d.leader_noise == e.leader_noise &&
         d.turbulence == e.turbulence && d.gust_tau_horizontal == e.gust_tau_horizontal &&
         d.gust_tau_vertical == e.gust_tau_vertical;
}
/// Whether two samples' held noise is the same sequence: the generator's key and everything it
/// reads (DisturbanceGenerator, disturbance.hpp). Runs of one sample at several gains or masses
/// share it (common random numbers), and a batch of them draws it once. (Defined in model.cpp:
/// the batch kernels, compiled for their own instruction sets, share no inline code.)
bool SameHeldNoise(const DisturbanceModel& d, const DisturbanceModel& e);
static_assert(sizeof(DisturbanceModel) == 208,
              "a member was added: walk it (ForEachParameter) or compare it (SameStructure)");

/// The own constants of a follower law registered outside the library (its kSettings,
/// compose.hpp), in the order it declares them; the library's laws read AdmittanceModel.
template <class P = double>
struct LawSettingsT {
  static constexpr std::size_t kCapacity = 8;
  P values[kCapacity] = {};
};
template <class A, class B, class F>
void ForEachParameter(const LawSettingsT<A>& from, LawSettingsT<B>& to, F&& f) {
  for (std::size_t i = 0; i < LawSettingsT<A>::kCapacity; ++i) f(from.values[i], to.values[i]);
}

/// Values shared by the copies of a model, made once by BuildModel. Copied and released out of line
/// (model.cpp), so that a batch kernel, compiled for its own instruction set, instantiates none of
/// their code (tests/batch_test.cpp, "ShareNoCode").
class SharedSamples {
 public:
  SharedSamples() = default;
  explicit SharedSamples(std::vector<double> values);
  SharedSamples(const SharedSamples& other);
  SharedSamples& operator=(const SharedSamples& other);
  ~SharedSamples();
  const double* data() const { return data_; }
  std::size_t size() const { return size_; }

 private:
  void* owner_ = nullptr;  // a std::shared_ptr<const std::vector<double>>, model.cpp's
  const double* data_ = nullptr;
  std::size_t size_ = 0;
};

/// The composed closed loop a model is (composition.hpp): its parts' names, its state layout, and
/// the right-hand side and the other functions generated for it.
struct Composition;

/// The whole two-vehicle closed loop.
template <class P = double>
struct ModelT {
  const Composition* composition = nullptr;  ///< the composed loop (static, never null once built)
  const StateLayout* layout = nullptr;       ///< its layout
  P gravity = 0.0;                           ///< g [m/s²]
  VehicleModelT<P> leader;
  VehicleModelT<P> follower;
  AxesOf<P> follower_start{};  ///< (−L_b, 0, 0) [m]
  ReferenceModelT<P> reference;
  LeaderLawModelT<P> leader_law;
  SensorModelT<P> sensor;
  AdmittanceModelT<P> admittance;
  BeamModelT<P> beam;  ///< physical coupling only
  DisturbanceModelT<P> disturbance;
  LawSettingsT<P> law_settings;  ///< a registered law's own constants
  bool track_effort = false;     ///< the metric sink also measures the follower's rotor effort
  bool track_tilt = false;       ///< ... and the beam's peak tilt
  // Divergence limits (docs/model.md §5).
  P divergence_angle = 0.0;       ///< [rad]
  P divergence_half_width = 0.0;  ///< [m]
  /// acceptance.min_progress: below it the run is stalled (docs/model.md §12); read from each
  /// lane's own model, never packed [-].
  double min_progress = 0.0;
  /// A logged manoeuvre (docs/model.md §3): the reference moves at each output interval's slope,
  /// held (DisturbanceInputsT::reference_velocity), through logged_reference's samples.
  bool logged = false;
  /// Its r_d at the output samples t_k = k Δt_out, k = 0 … N, three values a sample [m]; empty
  /// for a step.
  SharedSamples logged_reference;
  /// The velocity everything starts with: a logged manoeuvre's at log_start, 0 otherwise [m/s].
  /// The run starts in the trim of that uniform motion (docs/model.md §3).
  std::array<double, 3> start_velocity{};
};
using Model = ModelT<double>;

/// Calls f(from.x, to.x) for every parameter x of type P (a double of `from`, its counterpart of
/// `to`: a batch packs one model per lane this way, batch.hpp): each part's parameters by its own
/// walk, beside its params above. The other members (the composition, flags, the noise's key and
/// spectra) are the structure a batch's lanes share: SameStructure compares them and
/// CopyStructure copies them.
template <class A, class B, class F>
void ForEachParameter(const ModelT<A>& from, ModelT<B>& to, F&& f) {
  f(from.gravity, to.gravity);
  ForEachParameter(from.leader, to.leader, f);
  ForEachParameter(from.follower, to.follower, f);
  for (int i = 0; i < 3; ++i) f(from.follower_start[i], to.follower_start[i]);
  ForEachParameter(from.reference, to.reference, f);
  ForEachParameter(from.leader_law, to.leader_law, f);
  ForEachParameter(from.sensor, to.sensor, f);
  ForEachParameter(from.admittance, to.admittance, f);
  ForEachParameter(from.beam, to.beam, f);
  ForEachParameter(from.disturbance, to.disturbance, f);
  ForEachParameter(from.law_settings, to.law_settings, f);
  f(from.divergence_angle, to.divergence_angle);
  f(from.divergence_half_width, to.divergence_half_width);
}

/// The structure of `from` (all but ForEachParameter's members) into `to`.
template <class A, class B>
void CopyStructure(const ModelT<A>& from, ModelT<B>& to) {
  to.composition = from.composition;
  to.layout = from.layout;
  CopyStructure(from.leader, to.leader);
  CopyStructure(from.follower, to.follower);
  CopyStructure(from.admittance, to.admittance);
  CopyStructure(from.beam, to.beam);
  CopyStructure(from.disturbance, to.disturbance);
  to.track_effort = from.track_effort;
  to.track_tilt = from.track_tilt;
  to.logged = from.logged;
  to.logged_reference = from.logged_reference;
  to.start_velocity = from.start_velocity;
}

/// Whether a and b share everything but their parameters (ForEachParameter), and so can run as
/// two lanes of one batch.
bool SameStructure(const Model& a, const Model& b);

/// A vehicle's body from its parameters `body` (docs/model.md §2, §9): the mass it accelerates
/// (m_Q, plus m_P/2 of the scenario's payload in the paper coupling), kF, kM, the inertia and the
/// rotor lag. Its controller (gains, ω_h, trim mass) is not touched.
void SetVehicleBody(const Scenario& scenario, const VehicleParams& body, VehicleModel& v);

/// The beam and its grips of the scenario (docs/model.md §9), at its payload mass.
BeamModel BuildBeam(const Scenario& scenario);

/// P* = 1/(4 √(kF g m)) [rpm/N], m = mQ + mP/2 at the scenario's payload mass: the follower gain at
/// which its acceleration response matches the leader's (docs/model.md §5); the swept optimum lies
/// near it.
double AccelerationMatchingGain(const Scenario& scenario);

/// Derives the model from a scenario that passed Validate (docs/model.md §2: m, ω_h and the
/// designed attitude gains follow the payload mass).
Model BuildModel(const Scenario& scenario);

/// The initial state of docs/model.md §4 into `x` (model.layout->size() values): both at rest and
/// level, rotors at ω_h, r_d at the leader's start, the law's contact motion at the follower, every
/// filter at zero.
void InitialState(const Model& model, std::span<double> x);

/// The values of every signal of model.layout at state `x`, into `out` (layout->signals().size()).
void EvaluateSignals(const Model& model, std::span<const double> x, std::span<double> out);

/// Why state `x` has left the coupling's own valid region (the physical beam's tilt or a grip's
/// stretch, docs/model.md §9; its tilt beyond acceptance.max_tilt, §12), or none.
Departure CouplingDivergence(const Model& model, std::span<const double> x);

/// Whether the leader, at the horizon's state `x`, covered less than model.min_progress of its
/// reference's displacement on some axis the reference moved by at least 10 cm (docs/model.md §12).
bool LeaderStalled(const Model& model, std::span<const double> x);
/// The beam's tilt from the horizontal at state `x` [rad]: the physical beam's axis, or in the
/// paper coupling the line from the follower to the leader.
double BeamTilt(const Model& model, std::span<const double> x);

/// The Jacobian ∂f/∂x of EvaluateDerivatives at `x`, exact, by forward-mode automatic
/// differentiation of the templated right-hand side; column-major into `jacobian` (n·n values,
/// n = layout->size()), with f(x) into `dx`.
void EvaluateJacobian(const Model& model, const double* x, double* dx, double* jacobian);

/// Where the Jacobian of this model can be nonzero near `x`: column-major n·n flags into
/// `pattern`, 1 on the diagonal and wherever EvaluateJacobian is nonzero (or not finite) at `x`
/// or at two fixed perturbations of it, each state moved by up to 1e-6 (1 + |x_i|), small enough
/// that no rotor command saturates (a saturated command has no derivative). A term that
/// vanishes at one state (a zero angle, rate or force) does not vanish at all three; a term that
/// is zero for this model at every state (a zero gain) is left out. `scratch` holds n·n values.
void JacobianPattern(const Model& model, std::span<const double> x, double* scratch, char* pattern);

/// An estimate of the spectral radius of ∂f/∂x at `x`, the rate of the fastest mode [1/s], by 32
/// power-iteration products with the exact Jacobian; what the explicit stiff path's step is chosen
/// from (docs/performance.md). 0 or not finite where the iteration is.
double SpectralRadiusEstimate(const Model& model, std::span<const double> x);

}  // namespace tandemtune
