#include "tandemtune/controller_export.hpp"

#include <fmt/format.h>

#include <cctype>
#include <cmath>
#include <numbers>

#include "tandemtune/composition.hpp"
#include "tandemtune/exporters.hpp"
#include "tandemtune/scenario_yaml.hpp"
#include "tandemtune/version.hpp"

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
  if (std::string p = schedule_options.Check(); !p.empty()) return {"name", p.substr(6)};
  const std::string_view law = LawName(scenario);
  if (law != "force" && law != "force_washout") {
    return {"law", fmt::format("follower.law: {} has no generated form yet (force and "
                               "force_washout have)",
                               law)};
  }
  const double washout = WashoutRate(scenario);
  if (scenario.preflight.hover > 0.0) {
    return {"preflight",
            "preflight.hover: the pre-flight routine has no generated form yet "
            "(set preflight.hover = 0)"};
  }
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
  const ScheduleModel& first = set.gains.front();
  const double h = 1.0 / options.rate_hz;
  // docs/controller.md: exact zero-order hold of each linear filter over one sample.
  const double filter_a = std::exp(-f.derivative_filter_rate * h);
  const double filter_b = -std::expm1(-f.derivative_filter_rate * h);
  const double wh = washout * h;
  const double e0 = std::exp(-wh);
  const double g0 = washout > 0.0 ? -std::expm1(-wh) / washout : h;
  const double g1 =
      washout > 0.0 ? (-std::expm1(-wh) - wh * e0) / (washout * washout) : 0.5 * h * h;

  std::string guard;
  for (char c : name) guard += static_cast<char>(std::toupper(static_cast<unsigned char>(c)));
  guard = "TANDEMTUNE_GENERATED_" + guard + (single ? "_FLOAT" : "") + "_LAW_HPP_";
  std::string out;
  Put(out, "// {}: the follower's admittance law `{}`, discretised at {} Hz in {}, generated by\n",
      name, law, fmt::format("{:.17g}", options.rate_hz), real);
  Put(out, "// tandemtune {} from scenario {} (docs/controller.md). Do not edit: export again.\n",
      kVersion, ScenarioHash(scenario));
  Put(out,
      "// C++11 and later; no heap, no exceptions, no RTTI; nothing outside <cstdint>, "
      "<cstring>.\n");
  Put(out,
      "// Each linear filter advances by its exact zero-order hold with its input held over the\n");
  Put(out,
      "// sample; the outputs are the law's at the sample instant (docs/model.md §4, M22-M27).\n");
  Put(out, "#ifndef {}\n#define {}\n\n#include <cstdint>\n#include <cstring>\n\n", guard, guard);
  std::string schedules = ExportCppHeader(set, schedule_options);
  out += schedules;
  out += "\nnamespace tandemtune {\nnamespace generated {\n\n";
  Put(out,
      "/// What the follower measures at one sample, in the world frame (x forward, y left, z "
      "up).\n");
  Put(out, "struct {}_inputs {{\n", name);
  Put(out, "  {} force_N[3];     // the grip force its sensor reads, tared [N]\n", real);
  Put(out,
      "  {} accel_m_s2[3];  // its own inertial acceleration, gravity removed, as its IMU filters "
      "it [m/s^2]\n",
      real);
  Put(out, "  {} vel_m_s[3];     // its own velocity [m/s]\n", real);
  Put(out, "  {} pos_m[3];       // its own position [m]\n", real);
  Put(out, "  {} payload_kg;     // the payload mass the gains are scheduled at [kg]\n}};\n\n",
      real);
  Put(out, "/// What its inner loop takes (docs/model.md §2, M12).\n");
  Put(out, "struct {}_outputs {{\n", name);
  Put(out, "  {} roll_rad;   // phi^d, the roll target [rad]\n", real);
  Put(out, "  {} pitch_rad;  // theta^d, the pitch target [rad]\n", real);
  Put(out, "  {} yaw_rad;    // psi^d, the yaw target, always 0 [rad]\n", real);
  Put(out, "  {} rotor_rpm;  // the collective rotor-speed increment over hover [rpm]\n}};\n\n",
      real);
  Put(out, "class {} {{\n public:\n", name);
  Put(out, "  static constexpr {} kRateHz = {};  // [Hz]\n", real, lit(options.rate_hz));
  Put(out, "  /// The flags of the last step (0: ok).\n");
  Put(out, "  enum Status : std::uint32_t {{\n");
  Put(out, "    kOk = 0u,\n    kNotStarted = 1u,         // no step since reset()\n");
  Put(out,
      "    kNonFiniteInput = 2u,     // an input was NaN or infinite: outputs 0, state held\n");
  Put(out,
      "    kMassOutsideDomain = 4u   // the payload lies outside [{}, {}] kg: the schedule holds "
      "its end\n  }};\n\n",
      fmt::format("{:.17g}", first.domain_min), fmt::format("{:.17g}", first.domain_max));
  Put(out, "  {}() {{ reset(); }}\n\n", name);
  Put(out,
      "  /// Arms the law: the next step takes the follower's position as the contact point's.\n");
  Put(out,
      "  void reset() {{\n    std::memset(pc_, 0, sizeof pc_);\n    std::memset(vc_, 0, sizeof "
      "vc_);\n");
  Put(out,
      "    std::memset(s_, 0, sizeof s_);\n    started_ = false;\n    status_ = kNotStarted;\n  "
      "}}\n\n");
  Put(out, "  std::uint32_t status() const {{ return status_; }}\n\n");
  Put(out, "  {}_outputs step(const {}_inputs& in) {{\n", name, name);
  Put(out, "    {}_outputs out = {{{}, {}, {}, {}}};\n", name, lit(0), lit(0), lit(0), lit(0));
  Put(out,
      "    if (!Finite(in)) {{\n      status_ = kNonFiniteInput;\n      return out;\n    }}\n");
  Put(out, "    status_ = in.payload_kg < {} || in.payload_kg > {} ? kMassOutsideDomain : kOk;\n",
      lit(first.domain_min), lit(first.domain_max));
  Put(out,
      "    if (!started_) {{\n      for (int i = 0; i < 3; ++i) pc_[i] = in.pos_m[i];\n      "
      "started_ = true;\n    }}\n");
  Put(out, "    // M4, M27: the trim mass and the horizontal gains over it.\n");
  Put(out, "    const {} m = {} + {} * in.payload_kg;  // [kg]\n", real, lit(scenario.vehicle.mass),
      lit(0.5));
  Put(out, "    const {} kp_x = {} / m, kp_y = {} / m, kd_x = {} / m, kd_y = {} / m;\n", real,
      lit(f.p_x), lit(f.p_y), lit(f.d_x), lit(f.d_y));
  Put(out, "    const {} p_z = {};  // [rpm/N]\n", real,
      pz_gain >= 0 ? functions[static_cast<std::size_t>(pz_gain)] + "(in.payload_kg)" : lit(f.p_z));
  Put(out, "    const {} d_z = {};  // [rpm s/N]\n", real,
      dz_gain >= 0 ? functions[static_cast<std::size_t>(dz_gain)] + "(in.payload_kg)" : lit(f.d_z));
  const auto axes = [&](const Axes& a) {
    return fmt::format("{{{}, {}, {}}}", lit(a[0]), lit(a[1]), lit(a[2]));
  };
  Put(out, "    const {} virtual_mass[3] = {};  // m_v [kg]\n", real, axes(f.virtual_mass));
  Put(out, "    const {} damping[3] = {};  // c [N s/m]\n", real, axes(f.damping));
  Put(out, "    const {} stiffness[3] = {};  // K [N/m]\n", real, axes(f.stiffness));
  Put(out, "    {} e[3], e_dot[3], a_c[3];\n", real);
  Put(out, "    for (int i = 0; i < 3; ++i) {{\n");
  Put(out, "      a_c[i] = in.force_N[i] / m;  // M21 [m/s^2]\n");
  Put(out, "      // M24: the admittance force error [N]; M25: its filtered derivative [N/s].\n");
  Put(out, "      e[i] = in.force_N[i] + virtual_mass[i] * (a_c[i] - in.accel_m_s2[i]) +\n");
  Put(out,
      "             damping[i] * (vc_[i] - in.vel_m_s[i]) + stiffness[i] * (pc_[i] - "
      "in.pos_m[i]);\n");
  Put(out, "      e_dot[i] = kFilterRate * (e[i] - s_[i]);\n    }}\n");
  Put(out, "    // M26: the commands.\n");
  Put(out, "    out.roll_rad = -(kp_y * e[1] + kd_y * e_dot[1]);\n");
  Put(out, "    out.pitch_rad = kp_x * e[0] + kd_x * e_dot[0];\n");
  Put(out, "    out.rotor_rpm = p_z * e[2] + d_z * e_dot[2];\n");
  Put(out, "    // The states to the next sample, each filter's input held.\n");
  Put(out, "    for (int i = 0; i < 3; ++i) {{\n");
  if (washout > 0.0) {
    Put(out,
        "      // M22a: the contact motion leaks towards the follower's own at omega_w = {} 1/s.\n",
        fmt::format("{:.17g}", washout));
    Put(out,
        "      const {} u_p = kWashout * in.pos_m[i], u_v = a_c[i] + kWashout * in.vel_m_s[i];\n",
        real);
    Put(out, "      const {} pc = kE0 * (pc_[i] + kDt * vc_[i]) + kG0 * u_p + kG1 * u_v;\n", real);
    Put(out, "      vc_[i] = kE0 * vc_[i] + kG0 * u_v;\n      pc_[i] = pc;\n");
  } else {
    Put(out, "      // M22: the contact motion dead-reckoned from the force.\n");
    Put(out, "      pc_[i] += kDt * vc_[i] + kHalfDt2 * a_c[i];\n");
    Put(out, "      vc_[i] += kDt * a_c[i];\n");
  }
  Put(out, "      s_[i] = kFilterA * s_[i] + kFilterB * e[i];\n    }}\n    return out;\n  }}\n\n");
  Put(out, " private:\n");
  Put(out,
      "  static bool Finite({} v) {{ return v - v == v - v; }}  // false for NaN and infinities\n",
      real);
  Put(out, "  static bool Finite(const {}_inputs& in) {{\n    bool ok = Finite(in.payload_kg);\n",
      name);
  Put(out,
      "    for (int i = 0; i < 3; ++i) {{\n      ok = ok && Finite(in.force_N[i]) && "
      "Finite(in.accel_m_s2[i]) &&\n");
  Put(out,
      "           Finite(in.vel_m_s[i]) && Finite(in.pos_m[i]);\n    }}\n    return ok;\n  }}\n\n");
  Put(out, "  static constexpr {} kDt = {};  // [s]\n", real, lit(h));
  Put(out, "  static constexpr {} kFilterRate = {};  // N [1/s]\n", real,
      lit(f.derivative_filter_rate));
  Put(out, "  static constexpr {} kFilterA = {};  // exp(-N dt)\n", real, lit(filter_a));
  Put(out, "  static constexpr {} kFilterB = {};  // 1 - exp(-N dt)\n", real, lit(filter_b));
  if (washout > 0.0) {
    Put(out, "  static constexpr {} kWashout = {};  // omega_w [1/s]\n", real, lit(washout));
    Put(out, "  static constexpr {} kE0 = {};  // exp(-omega_w dt)\n", real, lit(e0));
    Put(out, "  static constexpr {} kG0 = {};  // (1 - exp(-omega_w dt)) / omega_w [s]\n", real,
        lit(g0));
    Put(out,
        "  static constexpr {} kG1 = {};  // (1 - exp(-omega_w dt) (1 + omega_w dt)) / omega_w^2 "
        "[s^2]\n",
        real, lit(g1));
  } else {
    Put(out, "  static constexpr {} kHalfDt2 = {};  // dt^2 / 2 [s^2]\n", real, lit(g1));
  }
  Put(out,
      "  {} pc_[3], vc_[3], s_[3];  // p_c [m], v_c [m/s], the derivative filter's state [N]\n",
      real);
  Put(out, "  bool started_;\n  std::uint32_t status_;\n}};\n\n");
  Put(out, "}}  // namespace generated\n}}  // namespace tandemtune\n\n#endif  // {}\n", guard);
  *text = std::move(out);
  return {};
}

}  // namespace tandemtune
