#include "tandemtune/core/model.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <memory>
#include <stdexcept>

#include "tandemtune/core/composition.hpp"
#include "tandemtune/core/leader_law.hpp"
#include "tandemtune/core/text.hpp"

namespace tandemtune {

void SetVehicleBody(const Scenario& s, const VehicleParams& body, VehicleModel& v) {
  v.mass = HasBeam(s.simulation.coupling) ? body.mass : body.mass + 0.5 * s.payload.mass;
  v.thrust_constant = body.thrust_constant;
  v.drag_constant = body.drag_constant;
  v.inertia = body.inertia;
  v.rotor_rate = 1.0 / body.rotor_time_constant;
}

BeamModel BuildBeam(const Scenario& s) {
  BeamModel b;
  const double mp = s.payload.mass, lb = s.payload.beam_length, rb = s.payload.radius;
  b.mass = mp;
  b.estimated_mass = mp;
  b.half_length = 0.5 * lb;
  b.inertia_axial = 0.5 * mp * rb * rb;
  b.inertia_transverse = mp * (3.0 * rb * rb + lb * lb) / 12.0;
  b.rigid = s.grip.kind == GripKind::kRigid;
  b.stiffness = s.grip.stiffness;
  b.damping = s.grip.damping;
  b.twist_damping = s.grip.twist_damping;
  b.rot_stiffness = s.grip.rot_stiffness;
  b.rot_damping = s.grip.rot_damping;
  b.static_deflection = mp * s.gravity / (2.0 * s.grip.stiffness);
  b.sin_divergence_tilt = std::sin(s.simulation.divergence_tilt);
  b.sin_max_tilt = std::sin(s.acceptance.max_tilt);
  b.divergence_stretch = s.simulation.divergence_stretch;
  return b;
}

namespace {

// docs/model.md §2: m = mQ + mP/2, ω_h = √(m g / (4 kF)), attitude gains designed from the plant.
// In the physical coupling (§9) the body accelerates m_Q only; the beam is a body of its own, and
// the vehicle still holds up m at trim.
VehicleModel BuildVehicle(const Scenario& s) {
  VehicleModel v;
  v.trim_mass = s.vehicle.mass + 0.5 * s.payload.mass;
  SetVehicleBody(s, s.vehicle, v);
  v.design_thrust_constant = s.vehicle.thrust_constant;
  v.arm_length = s.vehicle.arm_length;
  const RotorBoundsInfo bounds = RotorBounds(s);  // docs/model.md §10
  v.rotor_limits = bounds.on;
  v.rotor_min = bounds.on ? bounds.min : 0.0;
  v.rotor_max = bounds.on ? bounds.max : 0.0;
  v.hover_speed = std::sqrt(v.trim_mass * s.gravity / (4.0 * v.thrust_constant));
  const AttitudeParams& a = s.attitude;
  if (a.gain_mode == AttitudeGainMode::kExplicit) {
    const AttitudeGains& k = a.explicit_gains;
    v.kp_roll = k.kp_roll;
    v.kd_roll = k.kd_roll;
    v.kp_pitch = k.kp_pitch;
    v.kd_pitch = k.kd_pitch;
    v.kp_yaw = k.kp_yaw;
    v.kd_yaw = k.kd_yaw;
    return v;
  }
  // Roll/pitch: u1 ≈ 4 l kF ω_h Δω_φ, so kP = I ω_a² / (4 l kF ω_h), kD = 2 ζ_a ω_a I / (4 l kF
  // ω_h).
  const double roll_pitch_scale = 4.0 * v.arm_length * v.thrust_constant * v.hover_speed;
  const double wa = a.omega_roll_pitch;
  v.kp_roll = v.inertia[0] * wa * wa / roll_pitch_scale;
  v.kd_roll = 2.0 * a.zeta_roll_pitch * wa * v.inertia[0] / roll_pitch_scale;
  v.kp_pitch = v.inertia[1] * wa * wa / roll_pitch_scale;
  v.kd_pitch = 2.0 * a.zeta_roll_pitch * wa * v.inertia[1] / roll_pitch_scale;
  // Yaw: u3 ≈ 8 kM ω_h Δω_ψ, so kP = Izz ω_ψ² / (8 kM ω_h), kD = 2 ζ_ψ ω_ψ Izz / (8 kM ω_h).
  const double yaw_scale = 8.0 * v.drag_constant * v.hover_speed;
  const double wy = a.omega_yaw;
  v.kp_yaw = v.inertia[2] * wy * wy / yaw_scale;
  v.kd_yaw = 2.0 * a.zeta_yaw * wy * v.inertia[2] / yaw_scale;
  return v;
}

}  // namespace

double AccelerationMatchingGain(const Scenario& s) {
  const double m = s.vehicle.mass + 0.5 * s.payload.mass;
  return 1.0 / (4.0 * std::sqrt(s.vehicle.thrust_constant * s.gravity * m));
}

Model BuildModel(const Scenario& s) {
  Model m;
  m.gravity = s.gravity;
  m.leader = BuildVehicle(s);
  m.follower = BuildVehicle(s);
  m.follower_start = {-s.payload.beam_length, 0.0, 0.0};
  m.reference.start = {0.0, 0.0, 0.0};
  if (s.manoeuvre.kind == ManoeuvreKind::kLogged) {
    // docs/model.md §3, "A logged manoeuvre": the log's reference at every output sample, from
    // log_start on; the run starts there, the follower the beam's length behind.
    if (!s.manoeuvre.log_data) {
      throw std::invalid_argument(fmt::format(
          "manoeuvre.log: {} has not been read (the front end reads it: LoadManoeuvreLog)",
          EchoPath(s.manoeuvre.log)));
    }
    const ManoeuvreLog& log = *s.manoeuvre.log_data;
    const double h = s.simulation.output_step;
    const auto n = static_cast<std::size_t>(std::llround(s.simulation.horizon / h));
    std::vector<double> path(3 * (n + 1));
    double r0[3];  // where the run starts moving as the log does there (its velocity, or chord)
    log.At(s.manoeuvre.log_start, r0, m.start_velocity.data());
    for (std::size_t k = 0; k <= n; ++k) {
      double r[3], v[3];
      log.At(std::min(s.manoeuvre.log_start + static_cast<double>(k) * h, log.t.back()), r, v);
      std::copy(r, r + 3, path.begin() + static_cast<std::ptrdiff_t>(3 * k));
    }
    for (int i = 0; i < 3; ++i) {
      m.reference.start[i] = path[static_cast<std::size_t>(i)];
      m.follower_start[i] += m.reference.start[i];
    }
    m.logged = true;
    m.logged_reference = SharedSamples(std::move(path));
  }
  m.reference.target = s.manoeuvre.target;
  m.reference.shaping_omega = s.manoeuvre.shaping_omega;
  m.reference.shaping_zeta = s.manoeuvre.shaping_zeta;
  m.leader_law.kp = s.leader.kp;
  m.leader_law.kd = s.leader.kd;
  m.sensor.accel_filter_rate = s.follower.accel_filter_rate;
  const FollowerParams& f = s.follower;
  AdmittanceModel& a = m.admittance;
  a.virtual_mass = f.virtual_mass;
  a.damping = f.damping;
  a.stiffness = f.stiffness;
  a.derivative_filter_rate = f.derivative_filter_rate;
  const double mass = m.follower.trim_mass;  // docs/model.md §4: P_x = 0.08/m etc.
  a.kp_x = f.p_x / mass;
  a.kp_y = f.p_y / mass;
  a.kd_x = f.d_x / mass;
  a.kd_y = f.d_y / mass;
  a.p_z = f.p_z;
  a.d_z = f.d_z;
  for (int i = 0; i < 3; ++i) a.far_end[i] = Contains(f.far_end_axes, i);
  m.track_effort = s.tuning.effort_weight > 0.0 || s.tuning.constraint_max_rotor_rate > 0.0;
  m.track_tilt = s.tuning.tilt_weight > 0.0 || s.tuning.constraint_max_tilt > 0.0;
  // docs/model.md §11: the design has no disturbances; its samples' held noise (or a logged
  // manoeuvre, §3) makes every run of the scenario, the nominal one included, use the same fixed
  // step.
  m.disturbance.fixed_step = HasHeldInputs(s);
  m.disturbance.hold_step = s.simulation.output_step;
  m.divergence_angle = s.simulation.divergence_angle;
  m.divergence_half_width = s.simulation.divergence_half_width;
  m.min_progress = s.acceptance.min_progress;
  // docs/model.md §9: the beam as a thin cylinder and its grips.
  m.beam = BuildBeam(s);
  // The composed closed loop of the scenario's coupling and follower law, with the sensor the
  // coupling gives that law (docs/design.md, "Compositions").
  m.composition = FindComposition(s.simulation.coupling, f.law);
  if (m.composition == nullptr) {
    throw std::logic_error(fmt::format("no closed loop composes coupling {} and law {}",
                                       ToString(s.simulation.coupling), ToString(f.law)));
  }
  m.layout = m.composition->layout;
  // A registered law's own constants, in the order it declares them (compose.hpp).
  const auto [first, count] = LawSettingSlots(f.law);
  for (std::size_t j = 0; j < count; ++j) m.law_settings.values[j] = s.parts.values[first + j];
  return m;
}

namespace {
using SamplesOwner = std::shared_ptr<const std::vector<double>>;
}  // namespace

SharedSamples::SharedSamples(std::vector<double> values) {
  auto* owner = new SamplesOwner(std::make_shared<const std::vector<double>>(std::move(values)));
  owner_ = owner;
  data_ = (*owner)->data();
  size_ = (*owner)->size();
}
SharedSamples::SharedSamples(const SharedSamples& other)
    : owner_(other.owner_ != nullptr ? new SamplesOwner(*static_cast<SamplesOwner*>(other.owner_))
                                     : nullptr),
      data_(other.data_),
      size_(other.size_) {}
SharedSamples& SharedSamples::operator=(const SharedSamples& other) {
  if (this != &other) {
    SharedSamples copy(other);
    std::swap(owner_, copy.owner_);
    std::swap(data_, copy.data_);
    std::swap(size_, copy.size_);
  }
  return *this;
}
SharedSamples::~SharedSamples() {
  delete static_cast<SamplesOwner*>(owner_);
}

void InitialState(const Model& model, std::span<double> x) {
  model.composition->initialize(model, x.data());
}

void EvaluateSignals(const Model& model, std::span<const double> x, std::span<double> out) {
  model.composition->signals(model, x.data(), out.data());
}

double BeamTilt(const Model& model, std::span<const double> x) {
  return model.composition->tilt(model, x.data());
}

Departure CouplingDivergence(const Model& model, std::span<const double> x) {
  return model.composition->divergence(model, x.data());
}

bool LeaderStalled(const Model& model, std::span<const double> x) {
  // docs/model.md §12: per axis, the leader's displacement over its reference's.
  const std::size_t leader = model.layout->leader() + vehicle_state::kPos;
  const std::size_t reference = model.layout->Block("reference").offset;
  for (int i = 0; i < 3; ++i) {
    const double start = model.reference.start[i];
    const double commanded = x[reference + dynamics::reference_state::kPos + i] - start;
    if (!(std::abs(commanded) >= 0.1)) continue;
    if (!((x[leader + i] - start) / commanded >= model.min_progress)) return true;
  }
  return false;
}

}  // namespace tandemtune

namespace tandemtune {

bool SameHeldNoise(const DisturbanceModel& d, const DisturbanceModel& e) {
  return SameStructure(d, e) && d.seed == e.seed && d.sample == e.sample &&
         std::equal(d.force_drift_start, d.force_drift_start + 3, e.force_drift_start);
}

bool SameStructure(const Model& a, const Model& b) {
  return a.composition == b.composition && a.layout == b.layout &&
         SameStructure(a.leader, b.leader) && SameStructure(a.follower, b.follower) &&
         SameStructure(a.reference, b.reference) && SameStructure(a.leader_law, b.leader_law) &&
         SameStructure(a.sensor, b.sensor) && SameStructure(a.admittance, b.admittance) &&
         SameStructure(a.beam, b.beam) && SameStructure(a.disturbance, b.disturbance) &&
         a.track_effort == b.track_effort && a.track_tilt == b.track_tilt &&
         a.min_progress == b.min_progress && a.logged == b.logged &&
         a.start_velocity == b.start_velocity &&
         a.logged_reference.data() == b.logged_reference.data();
}

}  // namespace tandemtune
