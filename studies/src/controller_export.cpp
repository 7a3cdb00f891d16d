#include "tandemtune/studies/controller_export.hpp"

#include <fmt/format.h>

#include <Eigen/Dense>
#include <array>
#include <cctype>
#include <cmath>
#include <numbers>
#include <unsupported/Eigen/MatrixFunctions>

#include "tandemtune/core/composition.hpp"
#include "tandemtune/core/model.hpp"
#include "tandemtune/core/scenario_yaml.hpp"
#include "tandemtune/core/text.hpp"
#include "tandemtune/core/version.hpp"
#include "tandemtune/fit/exporters.hpp"

namespace tandemtune {
namespace {

std::string_view LawName(const Scenario& scenario) {
  return FollowerLawNames()[static_cast<std::size_t>(scenario.follower.law)];
}

// The washout rate ω_w of the law (follower.force_washout.rate, its first own setting) [1/s]; 0
// for every other law.
double WashoutRate(const Scenario& scenario) {
  if (LawName(scenario) != "force_washout") return 0.0;
  return scenario.parts.values[LawSettingSlots(scenario.follower.law).first];
}

// The fastest rate of the law's discretised filters [1/s].
double FastestFilter(const Scenario& scenario) {
  return std::max(scenario.follower.derivative_filter_rate, WashoutRate(scenario));
}

template <typename... Args>
void Put(std::string& out, fmt::format_string<Args...> format, Args&&... args) {
  fmt::format_to(std::back_inserter(out), format, std::forward<Args>(args)...);
}

}  // namespace

double MinimumControllerRate(const Scenario& scenario) {
  return FastestFilter(scenario) / std::numbers::pi;
}

double RecommendedControllerRate(const Scenario& scenario) {
  return 2.0 * FastestFilter(scenario);
}

ControllerExportProblem ExportController(const Scenario& scenario, const ScheduleSet& set,
                                         const ControllerExportOptions& options,
                                         std::string* text) {
  ExportOptions schedule_options;
  schedule_options.name = options.name;
  if (Status p = schedule_options.Validate(); !p.ok()) {
    return {"name", p.message().substr(Field("name").size() + 2)};  // the message after "<name>: "
  }
  const std::string_view law = LawName(scenario);
  const bool far = law == "far_end" || law == "far_end_integral";
  const bool integral = law == "far_end_integral";
  if (law != "force" && law != "force_washout" && !far) {
    return {"law", fmt::format("follower.law: {} has no generated form (force, force_washout, "
                               "far_end and far_end_integral have)",
                               law)};
  }
  const double washout = WashoutRate(scenario);
  const PreflightParams& routine = scenario.preflight;
  const bool preflight = routine.hover > 0.0;
  const double minimum = MinimumControllerRate(scenario);
  if (!std::isfinite(options.rate_hz) || !(options.rate_hz > minimum) || options.rate_hz > 1e6) {
    return {"rate_hz",
            fmt::format("must be above {:.4g} Hz, where the law's fastest filter ({:.4g} 1/s) "
                        "stays below the Nyquist frequency, and at most 1e6 (got {})",
                        minimum, FastestFilter(scenario), options.rate_hz)};
  }
  // The schedule must be the one tuned for this law: its provenance names the law and coupling.
  const TsProvenance& tuned = set.gains.front().provenance;
  const std::string_view coupling =
      CouplingNames()[static_cast<std::size_t>(scenario.simulation.coupling)];
  if (!tuned.law.empty() && tuned.law != law) {
    return {"model", fmt::format("the schedule was tuned for follower.law {}, the scenario's is {}",
                                 tuned.law, law)};
  }
  if (!tuned.coupling.empty() && tuned.coupling != coupling) {
    return {"model",
            fmt::format("the schedule was tuned on simulation.coupling {}, the scenario's is {}",
                        tuned.coupling, coupling)};
  }
  int pz_gain = -1, dz_gain = -1;
  for (std::size_t g = 0; g < set.gains.size(); ++g) {
    const ScheduleModel& m = set.gains[g];
    if (m.input_key != "payload.mass") {
      return {"model", fmt::format("the schedule's input is {}, where the generated law reads "
                                   "the payload mass",
                                   m.input_key)};
    }
    if (m.output_key == "follower.p_z") {
      pz_gain = static_cast<int>(g);
    } else if (m.output_key == "follower.d_z") {
      dz_gain = static_cast<int>(g);
    } else {
      return {"model", fmt::format("{} is not a gain the generated {} law schedules (follower.p_z "
                                   "and follower.d_z are)",
                                   m.output_key, law)};
    }
  }
  const bool single = options.single_precision;
  const char* real = single ? "float" : "double";
  const auto lit = [single](double v) { return CppLiteral(v, single); };
  const std::string& name = options.name;
  schedule_options.name = name + "_schedule";
  schedule_options.single_precision = single;
  const std::vector<std::string> functions = ScheduleFunctionNames(set, schedule_options.name);
  const FollowerParams& f = scenario.follower;
  const Model model = BuildModel(scenario);  // the constants the far-end laws read
  const double beam_length = 2.0 * model.beam.half_length;
  const ScheduleModel& first = set.gains.front();
  const double h = 1.0 / options.rate_hz;
  // docs/controller.md: exact zero-order hold of each linear filter over one sample.
  const double filter_a = std::exp(-f.derivative_filter_rate * h);
  const double filter_b = -std::expm1(-f.derivative_filter_rate * h);
  // docs/controller.md: per axis, the exact hold of x = (p_c, v_c, s), x' = A x + u with u and
  // the admittance error e held over the sample: Phi = e^{A h}, Gamma = int_0^h e^{A t} dt, from
  // the exponential of [[A h, I h], [0, 0]]. (Holding e rather than letting it follow p_c and v_c
  // under frozen p_F, v_F keeps the sampled loop closer to the continuous one: docs/controller.md.)
  std::array<Eigen::Matrix3d, 3> phi, gamma;
  for (int i = 0; i < 3; ++i) {
    const double n = f.derivative_filter_rate;
    Eigen::Matrix3d a;
    a << -washout, 1.0, 0.0, 0.0, -washout, 0.0, 0.0, 0.0, -n;
    Eigen::Matrix<double, 6, 6> big = Eigen::Matrix<double, 6, 6>::Zero();
    big.topLeftCorner<3, 3>() = a * h;
    big.topRightCorner<3, 3>() = Eigen::Matrix3d::Identity() * h;
    const Eigen::Matrix<double, 6, 6> e = big.exp();
    phi[i] = e.topLeftCorner<3, 3>();
    gamma[i] = e.topRightCorner<3, 3>();
  }
  const auto matrices = [&](bool of_phi) {
    std::string text = "{";
    for (int i = 0; i < 3; ++i) {
      text += i ? ",\n        {" : "{";
      for (int r = 0; r < 3; ++r) {
        for (int c = 0; c < 3; ++c) {
          text += (r || c ? ", " : "") + lit(of_phi ? phi[i](r, c) : gamma[i](r, c));
        }
      }
      text += "}";
    }
    return text + "}";
  };

  std::string guard;
  for (char c : name) guard += static_cast<char>(std::toupper(static_cast<unsigned char>(c)));
  guard = "TANDEMTUNE_GENERATED_" + guard + (single ? "_FLOAT" : "") + "_LAW_HPP_";
  std::string out;
  Put(out, "// {}: the follower's admittance law `{}`, discretised at {} Hz in {}, generated by\n",
      name, law, fmt::format("{:.17g}", options.rate_hz), real);
  Put(out, "// tandemtune {} from scenario {} (docs/controller.md). Do not edit: export again.\n",
      kVersion, ScenarioHash(scenario));
  Put(out,
      "// C++11 and later; no heap, no exceptions, no RTTI, no static storage in functions; "
      "nothing\n// outside <cstdint>, <cstring> and <cmath>.\n");
  Put(out,
      "// The linear states advance by their exact zero-order hold with the inputs held over "
      "the\n");
  Put(out, "// sample; the outputs are the law's at the sample instant (docs/model.md §4, §9).\n");
  Put(out, "#ifndef {}\n#define {}\n\n", guard, guard);
  const bool trim = (integral && model.follower.rotor_limits) || preflight;
  if (trim) Put(out, "#include <cmath>\n");
  Put(out, "#include <cstdint>\n#include <cstring>\n\n");
  std::string schedules = ExportCppHeader(set, schedule_options);
  out += schedules;
  out += "\nnamespace tandemtune {\nnamespace generated {\n\n";
  Put(out,
      "/// What the follower measures at one sample, in the world frame (x forward, y left, z "
      "up).\n");
  Put(out, "struct {}_inputs {{\n", name);
  if (preflight) {
    Put(out,
        "  {} force_N[3];     // the grip force its sensor reads, raw: this code tares it and "
        "removes the beam's weight [N]\n",
        real);
  } else {
    Put(out, "  {} force_N[3];     // the grip force its sensor reads, tared [N]\n", real);
  }
  Put(out,
      "  {} accel_m_s2[3];  // its own inertial acceleration, gravity removed, as its IMU filters "
      "it [m/s^2]\n",
      real);
  Put(out, "  {} vel_m_s[3];     // its own velocity [m/s]\n", real);
  Put(out, "  {} pos_m[3];       // its own position [m]\n", real);
  Put(out, "  {} payload_kg;     // {} [kg]\n", real,
      preflight && routine.mass_from_force == Switch::kOn
          ? "the payload mass the crew was told (the routine reads its own)"
          : "the payload mass the gains are scheduled at");
  if (preflight) {
    Put(out,
        "  {} rotor_rpm_mean;  // the mean of its four rotor speeds, measured (the hover's) "
        "[rpm]\n",
        real);
    Put(out,
        "  std::uint32_t phase;  // kGround (unloaded, on the ground), kHover (beam attached, "
        "level), kClimb\n");
  }
  if (far) {
    Put(out,
        "  {} dir[3];         // the beam's unit direction at the grip, from it to the far end "
        "(grip encoders) [-]\n",
        real);
    Put(out, "  {} dir_rate_1_s[3];  // its rate of change [1/s]\n", real);
    Put(out,
        "  {} far_accel_m_s2[3];  // the far end's acceleration a_F + L_b d'', through the IMU's "
        "filter [m/s^2]\n",
        real);
  }
  Put(out, "}};\n\n");
  Put(out, "/// What its inner loop takes (docs/model.md §2, M12).\n");
  Put(out, "struct {}_outputs {{\n", name);
  Put(out, "  {} roll_rad;   // phi^d, the roll target [rad]\n", real);
  Put(out, "  {} pitch_rad;  // theta^d, the pitch target [rad]\n", real);
  Put(out, "  {} yaw_rad;    // psi^d, the yaw target, always 0 [rad]\n", real);
  Put(out, "  {} rotor_rpm;  // the collective rotor-speed increment over hover [rpm]\n", real);
  if (preflight) {
    Put(out,
        "  {} hover_rpm;  // the hover speed the inner loop adds rotor_rpm to (the routine's) "
        "[rpm]\n",
        real);
  }
  Put(out, "}};\n\n");
  Put(out, "class {} {{\n public:\n", name);
  Put(out, "  static constexpr {} kRateHz = {};  // [Hz]\n", real, lit(options.rate_hz));
  Put(out, "  /// The scenario's follower.law this code implements.\n");
  Put(out, "  static const char* law() {{ return \"{}\"; }}\n", law);
  Put(out, "  /// The flags of the last step (0: ok).\n");
  Put(out, "  enum Status : std::uint32_t {{\n");
  Put(out, "    kOk = 0u,\n    kNotStarted = 1u,         // no step since reset()\n");
  Put(out,
      "    kNonFiniteInput = 2u,     // an input was NaN or infinite: outputs 0, state held\n");
  Put(out,
      "    kMassOutsideDomain = 4u{}  // the payload lies outside [{}, {}] kg: the schedule holds "
      "its end\n{}  }};\n\n",
      preflight ? "," : "", fmt::format("{:.17g}", first.domain_min),
      fmt::format("{:.17g}", first.domain_max),
      preflight
          ? "    kPreflightRunning = 8u,     // a phase of the routine is averaging: outputs 0\n"
            "    kPreflightIncomplete = 16u,  // kClimb before the routine is done: outputs 0\n"
            "    kPreflightOrder = 32u       // kHover before the ground's tare: ignored\n"
          : "");
  if (preflight) {
    Put(out, "  /// The phases of the flight: in.phase tells the code which one it is in.\n");
    Put(out, "  enum Phase : std::uint32_t {{ kGround = 0u, kHover = 1u, kClimb = 2u }};\n");
    const long samples = std::max(1L, std::lround(routine.hover * options.rate_hz));
    Put(out,
        "  /// The samples the routine averages in each of kGround and kHover (T_h f_s).\n"
        "  static constexpr std::uint32_t kRoutineSamples = {}u;\n\n",
        samples);
  }
  Put(out, "  {}() {{ reset(); }}\n\n", name);
  Put(out,
      "  /// Arms the law: the next step takes the follower's position as the contact point's.\n");
  Put(out,
      "  void reset() {{\n    std::memset(pc_, 0, sizeof pc_);\n    std::memset(vc_, 0, sizeof "
      "vc_);\n");
  Put(out, "    std::memset(s_, 0, sizeof s_);\n");
  if (integral) Put(out, "    xi_ = {};\n", lit(0));
  if (preflight) {
    Put(out,
        "    std::memset(force_offset_, 0, sizeof force_offset_);\n"
        "    std::memset(accel_offset_, 0, sizeof accel_offset_);\n"
        "    std::memset(mean_force_, 0, sizeof mean_force_);\n"
        "    std::memset(mean_accel_, 0, sizeof mean_accel_);\n");
    Put(out,
        "    mean_load_ = mean_rotor_ = mass_ = hover_ = {};\n    routine_ = kRoutineStart;\n    "
        "count_ = 0u;\n",
        lit(0));
  }
  Put(out, "    started_ = false;\n    status_ = kNotStarted;\n  }}\n\n");
  Put(out, "  std::uint32_t status() const {{ return status_; }}\n\n");
  if (preflight) {
    Put(out,
        "  /// What the routine learnt, once status() has left kPreflightRunning in kHover: the "
        "payload\n  /// mass it read [kg] and the hover speed it holds [rpm].\n");
    Put(out, "  bool routine_done() const {{ return routine_ == kHoverDone; }}\n");
    Put(out, "  {} routine_mass_kg() const {{ return mass_; }}\n", real);
    Put(out, "  {} routine_hover_rpm() const {{ return hover_; }}\n\n", real);
  }

  Put(out, "  /// The vertical gains it flies at a payload: P_Z [rpm/N] and D_Z [rpm s/N].\n");
  Put(out, "  static {} gain_p_z({} payload_kg) {{ return {}; }}\n", real, real,
      pz_gain >= 0 ? functions[static_cast<std::size_t>(pz_gain)] + "(payload_kg)"
                   : "static_cast<void>(payload_kg), " + lit(f.p_z));
  Put(out, "  static {} gain_d_z({} payload_kg) {{ return {}; }}\n\n", real, real,
      dz_gain >= 0 ? functions[static_cast<std::size_t>(dz_gain)] + "(payload_kg)"
                   : "static_cast<void>(payload_kg), " + lit(f.d_z));
  Put(out, "  {}_outputs step(const {}_inputs& in) {{\n", name, name);
  Put(out, "    {}_outputs out = {{{}, {}, {}, {}{}}};\n", name, lit(0), lit(0), lit(0), lit(0),
      preflight ? ", hover_" : "");
  Put(out,
      "    if (!Finite(in)) {{\n      status_ = kNonFiniteInput;\n      return out;\n    }}\n");
  if (preflight) {
    Put(out,
        "    // docs/model.md §13: the routine on the ground and in the hover; the law flies once "
        "it is done.\n");
    Put(out,
        "    if (in.phase != kClimb) {{\n      Preflight(in);\n      out.hover_rpm = hover_;\n"
        "      return out;\n    }}\n");
    Put(out,
        "    if (routine_ != kHoverDone) {{\n      status_ = kPreflightIncomplete;\n      "
        "return out;\n    }}\n");
  }
  Put(out, "    const {} payload = {};  // the payload the law is designed for [kg]\n", real,
      preflight && routine.mass_from_force == Switch::kOn ? "mass_" : "in.payload_kg");
  Put(out, "    status_ = payload < {} || payload > {} ? kMassOutsideDomain : kOk;\n",
      lit(first.domain_min), lit(first.domain_max));
  Put(out,
      "    if (!started_) {{\n      for (int i = 0; i < 3; ++i) pc_[i] = in.pos_m[i];\n      "
      "started_ = true;\n    }}\n");
  Put(out, "    // M4, M27: the trim mass and the horizontal gains over it.\n");
  Put(out, "    const {} m = {} + {} * payload;  // [kg]\n", real, lit(scenario.vehicle.mass),
      lit(0.5));
  // What the law reads of the sensors: with the routine, the raw readings less its tares, and
  // the beam's weight share at the payload removed (M46).
  Put(out, "    {} force[3], accel[3]{};\n    for (int i = 0; i < 3; ++i) {{\n", real,
      far ? ", far_accel[3]" : "");
  if (preflight) {
    Put(out, "      force[i] = in.force_N[i] - force_offset_[i];\n");
    Put(out, "      accel[i] = in.accel_m_s2[i] - accel_offset_[i];\n");
    if (far) {
      Put(out, "      far_accel[i] = in.far_accel_m_s2[i] - accel_offset_[i];  // the same IMU\n");
    }
    Put(out, "    }}\n");
    if (model.composition->has_beam) {
      Put(out, "    force[2] += {} * payload * kGravity;  // M46: the weight share\n", lit(0.5));
    }
  } else {
    Put(out, "      force[i] = in.force_N[i];\n      accel[i] = in.accel_m_s2[i];\n");
    if (far) Put(out, "      far_accel[i] = in.far_accel_m_s2[i];\n");
    Put(out, "    }}\n");
  }
  Put(out, "    const {} kp_x = {} / m, kp_y = {} / m, kd_x = {} / m, kd_y = {} / m;\n", real,
      lit(f.p_x), lit(f.p_y), lit(f.d_x), lit(f.d_y));
  if (preflight && routine.gain_scaling == Switch::kOn) {
    Put(out,
        "    // M61a: the loop gain flown as designed, P_Z and D_Z scaled by the learnt hover "
        "speed over the design's.\n");
    Put(out, "    const {} ratio = hover_ / std::sqrt(m * kGravity / kFourThrust);\n", real);
    Put(out, "    const {} p_z = ratio * gain_p_z(payload), d_z = ratio * gain_d_z(payload);\n",
        real);
  } else {
    Put(out, "    const {} p_z = gain_p_z(payload), d_z = gain_d_z(payload);\n", real);
  }
  const auto axes = [&](const Axes& a) {
    return fmt::format("{{{}, {}, {}}}", lit(a[0]), lit(a[1]), lit(a[2]));
  };
  Put(out, "    const {} virtual_mass[3] = {};  // m_v [kg]\n", real, axes(f.virtual_mass));
  Put(out, "    const {} damping[3] = {};  // c [N s/m]\n", real, axes(f.damping));
  Put(out, "    const {} stiffness[3] = {};  // K [N/m]\n", real, axes(f.stiffness));
  Put(out, "    {} e[3], e_dot[3], a_c[3];\n", real);
  if (far) {
    Put(out, "    const bool far_end[3] = {{{}, {}, {}}};  // the axes rebuilt from the far end\n",
        model.admittance.far_end[0], model.admittance.far_end[1], model.admittance.far_end[2]);
  }
  Put(out, "    for (int i = 0; i < 3; ++i) {{\n");
  if (far) {
    Put(out, "      if (far_end[i]) {{\n");
    Put(out,
        "        // M48: the contact motion rebuilt from the far end, p_c - p_F = L_b (d - e1),\n"
        "        // v_c - v_F = L_b d', a_c the far end's acceleration and F := m a_c.\n");
    Put(out, "        a_c[i] = far_accel[i];\n");
    Put(out,
        "        e[i] = m * a_c[i] + virtual_mass[i] * (a_c[i] - accel[i]) +\n"
        "               damping[i] * (kBeamLength * in.dir_rate_1_s[i]) +\n"
        "               stiffness[i] * (kBeamLength * (in.dir[i] - (i == 0 ? {} : {})));\n",
        lit(1), lit(0));
    Put(out, "        e_dot[i] = kFilterRate * (e[i] - s_[i]);\n        continue;\n      }}\n");
  }
  Put(out, "      a_c[i] = force[i] / m;  // M21 [m/s^2]\n");
  Put(out, "      // M24: the admittance force error [N]; M25: its filtered derivative [N/s].\n");
  Put(out, "      e[i] = force[i] + virtual_mass[i] * (a_c[i] - accel[i]) +\n");
  Put(out,
      "             damping[i] * (vc_[i] - in.vel_m_s[i]) + stiffness[i] * (pc_[i] - "
      "in.pos_m[i]);\n");
  Put(out, "      e_dot[i] = kFilterRate * (e[i] - s_[i]);\n    }}\n");
  Put(out, "    // M26: the commands.\n");
  Put(out, "    out.roll_rad = -(kp_y * e[1] + kd_y * e_dot[1]);\n");
  Put(out, "    out.pitch_rad = kp_x * e[0] + kd_x * e_dot[0];\n");
  Put(out, "    out.rotor_rpm = p_z * e[2] + d_z * e_dot[2];\n");
  if (integral) {
    Put(out,
        "    // M48a: the integral spring on the height the beam shows, h = L_b d_z, with its\n"
        "    // share K_I xi (K_I = P_Z k_I) clamped: xi holds where the share has reached its "
        "limit\n"
        "    // or the collective a rotor bound, and h pushes further.\n");
    Put(out, "    const {} share = p_z * kIntegralRate * xi_;  // [rpm]\n", real);
    Put(out, "    out.rotor_rpm += share;\n");
    Put(out, "    const {} h = kBeamLength * in.dir[2];  // [m]\n", real);
    Put(out, "    const {} zero = {};\n", real, lit(0));
    Put(out,
        "    bool hold = (share >= kIntegralLimit && h > zero) || (share <= -kIntegralLimit && h < "
        "zero);\n");
    if (model.follower.rotor_limits) {
      Put(out,
          "    // M4: the hover speed the inner loop adds the collective to, at the trim mass "
          "[rpm].\n");
      Put(out, "    const {} base = {} + out.rotor_rpm;\n", real,
          preflight ? "hover_" : "std::sqrt(m * kGravity / kFourThrust)");
      Put(out,
          "    hold = hold || (base >= kRotorMax && h > zero) || (base <= kRotorMin && h < "
          "zero);\n");
    }
    Put(out, "    if (!hold) xi_ += kDt * h;  // the integral of the held h over the sample\n");
  }
  Put(out,
      "    // The states to the next sample: each axis's (p_c, v_c, s) by the exact hold of its\n"
      "    // linear dynamics with the inputs and e held over the sample, x <- Phi x + Gamma u.\n");
  Put(out, "    const {} kPhi[3][9] = {};\n", real, matrices(true));
  Put(out, "    const {} kGamma[3][9] = {};\n", real, matrices(false));
  Put(out, "    for (int i = 0; i < 3; ++i) {{\n");
  if (far) {
    Put(out, "      if (far_end[i]) {{  // rebuilt, not integrated: e is the inputs' alone\n");
    Put(out, "        s_[i] = kFilterA * s_[i] + kFilterB * e[i];\n        continue;\n      }}\n");
  }
  Put(out,
      "      // M22, M22a, M25: p_c' = v_c - w (p_c - p_F), v_c' = a_c - w (v_c - v_F), s' = N (e "
      "- "
      "s),\n      // the inputs and e held.\n");
  Put(out, "      const {} u[3] = {{kWashout * in.pos_m[i], a_c[i] + kWashout * in.vel_m_s[i],\n",
      real);
  Put(out, "                       kFilterRate * e[i]}};\n");
  Put(out, "      const {} x[3] = {{pc_[i], vc_[i], s_[i]}};\n", real);
  Put(out, "      {} next[3];\n", real);
  Put(out, "      for (int r = 0; r < 3; ++r) {{\n");
  Put(out,
      "        next[r] = kPhi[i][3 * r] * x[0] + kPhi[i][3 * r + 1] * x[1] + kPhi[i][3 * r + 2] * "
      "x[2] +\n                  kGamma[i][3 * r] * u[0] + kGamma[i][3 * r + 1] * u[1] +\n"
      "                  kGamma[i][3 * r + 2] * u[2];\n      }}\n");
  Put(out, "      pc_[i] = next[0];\n      vc_[i] = next[1];\n      s_[i] = next[2];\n");
  Put(out, "    }}\n    return out;\n  }}\n\n");
  Put(out, " private:\n");
  Put(out,
      "  static bool Finite({} v) {{ return v - v == v - v; }}  // false for NaN and infinities\n",
      real);
  Put(out, "  static bool Finite(const {}_inputs& in) {{\n    bool ok = Finite(in.payload_kg);\n",
      name);
  Put(out,
      "    for (int i = 0; i < 3; ++i) {{\n      ok = ok && Finite(in.force_N[i]) && "
      "Finite(in.accel_m_s2[i]) &&\n");
  Put(out, "           Finite(in.vel_m_s[i]) && Finite(in.pos_m[i]);\n");
  if (preflight) Put(out, "      ok = ok && Finite(in.rotor_rpm_mean);\n");
  if (far) {
    Put(out,
        "      ok = ok && Finite(in.dir[i]) && Finite(in.dir_rate_1_s[i]) && "
        "Finite(in.far_accel_m_s2[i]);\n");
  }
  Put(out, "    }}\n    return ok;\n  }}\n\n");
  Put(out, "  static constexpr {} kDt = {};  // [s]\n", real, lit(h));
  Put(out, "  static constexpr {} kFilterRate = {};  // N [1/s]\n", real,
      lit(f.derivative_filter_rate));
  Put(out, "  static constexpr {} kFilterA = {};  // exp(-N dt)\n", real, lit(filter_a));
  Put(out, "  static constexpr {} kFilterB = {};  // 1 - exp(-N dt)\n", real, lit(filter_b));
  Put(out, "  static constexpr {} kWashout = {};  // omega_w [1/s]{}\n", real, lit(washout),
      washout > 0.0 ? "" : " (the force law: none)");
  if (far) {
    Put(out, "  static constexpr {} kBeamLength = {};  // L_b [m]\n", real, lit(beam_length));
  }
  if (integral) {
    const std::size_t slot = LawSettingSlots(scenario.follower.law).first;
    Put(out, "  static constexpr {} kIntegralRate = {};  // k_I [N/(m s)]\n", real,
        lit(scenario.parts.values[slot]));
    Put(out, "  static constexpr {} kIntegralLimit = {};  // u_I,max [rpm]\n", real,
        lit(scenario.parts.values[slot + 1]));
    if (model.follower.rotor_limits) {
      Put(out, "  static constexpr {} kRotorMin = {};  // [rpm]\n", real,
          lit(model.follower.rotor_min));
      Put(out, "  static constexpr {} kRotorMax = {};  // [rpm]\n", real,
          lit(model.follower.rotor_max));
    }
  }
  if (trim) {
    Put(out, "  static constexpr {} kGravity = {};  // g [m/s^2]\n", real, lit(scenario.gravity));
    Put(out, "  static constexpr {} kFourThrust = {};  // 4 kF, the design's [N/rpm^2]\n", real,
        lit(4.0 * scenario.vehicle.thrust_constant));
  }
  if (preflight) {
    Put(out,
        "  enum Routine : std::uint32_t {{ kRoutineStart = 0u, kGroundDone = 1u, kHoverDone = 2u "
        "}};\n");
    Put(out, "  // docs/model.md §13: one phase's averages, then what it learns.\n");
    Put(out, "  void Preflight(const {}_inputs& in) {{\n", name);
    Put(out,
        "    if (routine_ == kHoverDone) {{  // done: the law waits for kClimb\n      status_ = "
        "kOk;\n      return;\n    }}\n    status_ = kPreflightRunning;\n");
    Put(out,
        "    if (in.phase == kGround) {{\n      if (routine_ != kRoutineStart) return;  // tared "
        "once\n      ++count_;\n");
    Put(out,
        "      for (int i = 0; i < 3; ++i) mean_force_[i] += (in.force_N[i] - mean_force_[i]) / "
        "static_cast<{}>(count_);\n",
        real);
    Put(out, "      if (count_ < kRoutineSamples) return;\n");
    Put(out,
        "      // The tare, unloaded on the ground: the average reading becomes the offset.\n");
    Put(out, "      for (int i = 0; i < 3; ++i) force_offset_[i] = {};\n",
        routine.tare == Switch::kOn ? "mean_force_[i]" : lit(0));
    Put(out, "      routine_ = kGroundDone;\n      count_ = 0u;\n      return;\n    }}\n");
    Put(out,
        "    // The hover with the beam attached: it starts after the ground's tare.\n    if "
        "(routine_ != kGroundDone) {{\n      if (routine_ == kRoutineStart) status_ = "
        "kPreflightOrder;\n      return;\n    }}\n");
    Put(out, "    ++count_;\n    const {} n = static_cast<{}>(count_);\n", real, real);
    Put(out,
        "    for (int i = 0; i < 3; ++i) mean_accel_[i] += (in.accel_m_s2[i] - mean_accel_[i]) / "
        "n;\n");
    Put(out,
        "    mean_load_ += (in.force_N[2] - force_offset_[2] - mean_load_) / n;\n"
        "    mean_rotor_ += (in.rotor_rpm_mean - mean_rotor_) / n;\n");
    Put(out, "    if (count_ < kRoutineSamples) return;\n");
    Put(out,
        "    // The accelerometer's tare (the true acceleration is zero), the mass from the static "
        "load\n    // (M60: a level beam on pins loads the grip with m_P g / 2), the hover speed "
        "(M61).\n");
    Put(out, "    for (int i = 0; i < 3; ++i) accel_offset_[i] = {};\n",
        routine.tare == Switch::kOn ? "mean_accel_[i]" : lit(0));
    if (routine.mass_from_force == Switch::kOn) {
      Put(out, "    mass_ = -{} * mean_load_ / kGravity;\n    if (mass_ < {}) mass_ = {};\n",
          lit(2), lit(0), lit(0));
    } else {
      Put(out, "    mass_ = in.payload_kg;\n");
    }
    if (routine.hover_thrust == Switch::kOn) {
      Put(out, "    hover_ = mean_rotor_;\n");
    } else {
      Put(out, "    hover_ = std::sqrt(({} + {} * mass_) * kGravity / kFourThrust);\n",
          lit(scenario.vehicle.mass), lit(0.5));
    }
    Put(out, "    routine_ = kHoverDone;\n    status_ = kOk;\n  }}\n\n");
  }
  Put(out,
      "  {} pc_[3], vc_[3], s_[3];  // p_c [m], v_c [m/s], the derivative filter's state [N]\n",
      real);
  if (preflight) {
    Put(out,
        "  {} force_offset_[3], accel_offset_[3];  // the tares [N], [m/s^2]\n"
        "  {} mean_force_[3], mean_accel_[3], mean_load_, mean_rotor_;  // the phase's running "
        "means\n"
        "  {} mass_, hover_;  // m^_P [kg], the hover speed the inner loop adds to [rpm]\n"
        "  std::uint32_t routine_, count_;\n",
        real, real, real);
  }
  if (integral) Put(out, "  {} xi_;  // the integral of the height error [m s]\n", real);
  Put(out, "  bool started_;\n  std::uint32_t status_;\n}};\n\n");
  Put(out, "}}  // namespace generated\n}}  // namespace tandemtune\n\n#endif  // {}\n", guard);
  *text = std::move(out);
  return {};
}

}  // namespace tandemtune
