// Software in the loop (docs/controller.md): the exported controller compiled by the system's
// compiler and flown by the simulator (SimulateSampled) against the continuous law flown by
// Simulate, an independent integration of the same model. Checked: the generated code stays within
// the documented bound of the continuous law at 250 Hz; the difference shrinks as the zero-order
// hold's first order says when the rate doubles; float flies as double does; the far-end headers
// compile as strict C++11 with g++ and clang; a header that does not compile, or implements
// another law, is refused with one line.
#include "tandemtune/studies/sil.hpp"

#include <fmt/format.h>
#include <gtest/gtest.h>
#include <stdlib.h>
#include <sys/wait.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <numbers>

#include "tandemtune/core/composition.hpp"
#include "tandemtune/core/follower_law.hpp"
#include "tandemtune/core/model.hpp"
#include "tandemtune/core/scenario_yaml.hpp"
#include "tandemtune/core/text.hpp"
#include "tandemtune/studies/controller_export.hpp"

namespace tandemtune {
namespace {

namespace fs = std::filesystem;

class Sil : public ::testing::Test {
 protected:
  void SetUp() override {
    std::string pattern = (fs::temp_directory_path() / "tandemtune-sil-test-XXXXXX").string();
    ASSERT_NE(mkdtemp(pattern.data()), nullptr);
    dir_ = pattern;
  }
  void TearDown() override { fs::remove_all(dir_); }

  // A schedule of P_Z over the payload mass, linear between its two ends (a lookup table of two
  // knots), marked as tuned for the scenario's law and coupling.
  static ScheduleSet Schedule(const Scenario& s, double light, double heavy) {
    ScheduleModel m;
    m.form = ScheduleForm::kLut;
    m.domain_min = 0.25;
    m.domain_max = 5.0;
    m.coefficients = {light, heavy};
    m.output_min = std::min(light, heavy);
    m.output_max = std::max(light, heavy);
    m.provenance.law = FollowerLawNames()[static_cast<std::size_t>(s.follower.law)];
    m.provenance.coupling = CouplingNames()[static_cast<std::size_t>(s.simulation.coupling)];
    ScheduleSet set;
    set.gains.push_back(m);
    return set;
  }

  // The header of `s`'s law at `rate`, compiled and loaded.
  std::unique_ptr<CompiledController> Compiled(const Scenario& s, const ScheduleSet& set,
                                               double rate, bool single) {
    ControllerExportOptions o;
    o.rate_hz = rate;
    o.single_precision = single;
    std::string text;
    const ControllerExportProblem p = ExportController(s, set, o, &text);
    EXPECT_FALSE(p) << p.message;
    const std::string header = (dir_ / fmt::format("c_{}_{}.hpp", rate, single)).string();
    std::ofstream(header) << text;
    std::unique_ptr<CompiledController> c;
    EXPECT_EQ(CompiledController::Compile(header, "c++", dir_.string(), &c).message(), "");
    return c;
  }

  SilResult Fly(const Scenario& s, const CompiledController& c, std::vector<double> masses) {
    SilRequest r;
    r.scenario = s;
    r.masses = std::move(masses);
    r.controller = &c;
    r.threads = 2;
    r.series = false;
    SilResult result;
    EXPECT_EQ(RunSil(r, &result).message(), "");
    return result;
  }

  fs::path dir_;
};

Scenario WithRoutine();

Scenario PhysicalFarEnd() {
  Scenario s;
  EXPECT_EQ(ApplyOverride("simulation.coupling", "physical", &s).message(), "");
  EXPECT_EQ(ApplyOverride("follower.law", "far_end", &s).message(), "");
  return s;
}

TEST_F(Sil, At250HzInDoubleTheCodeFliesWithinFivePercentOrOneMillimetreOfTheContinuousLaw) {
  const std::vector<double> masses = {0.25, 1.0, 2.5, 5.0};
  for (const Scenario& s : {Scenario{}, PhysicalFarEnd()}) {
    const auto code = Compiled(s, Schedule(s, 200.0, 120.0), 250.0, false);
    ASSERT_TRUE(code);
    EXPECT_EQ(code->law(), FollowerLawNames()[static_cast<std::size_t>(s.follower.law)]);
    EXPECT_EQ(code->rate_hz(), 250.0);
    const SilResult r = Fly(s, *code, masses);
    ASSERT_EQ(r.rows.size(), masses.size());
    for (const SilRow& row : r.rows) {
      ASSERT_EQ(row.continuous_status, RunStatus::kOk);
      ASSERT_EQ(row.sil_status, RunStatus::kOk);
      const double bound = std::max(0.05 * row.err_continuous, 1e-3);
      std::printf("%s, %g kg: continuous %.4f mm, code %.4f mm\n", code->law().c_str(), row.mass,
                  1e3 * row.err_continuous, 1e3 * row.err_sil);
      EXPECT_LE(std::abs(row.err_sil - row.err_continuous), bound) << row.mass << " kg";
      // The sampled loop is not the continuous one: the hold delays the commands.
      EXPECT_NE(row.err_sil, row.err_continuous);
    }
  }
}

TEST_F(Sil, TheDifferenceHalvesWhenTheRateDoublesAsAZeroOrderHoldsFirstOrderSays) {
  for (const Scenario& s : {Scenario{}, PhysicalFarEnd()}) {
    const ScheduleSet set = Schedule(s, 200.0, 120.0);
    std::vector<double> difference;
    for (const double rate : {250.0, 500.0, 1000.0}) {
      const auto code = Compiled(s, set, rate, false);
      ASSERT_TRUE(code);
      const SilResult r = Fly(s, *code, {1.0});
      difference.push_back(std::abs(r.rows[0].err_sil - r.rows[0].err_continuous));
    }
    for (std::size_t k = 0; k + 1 < difference.size(); ++k) {
      const double ratio = difference[k] / difference[k + 1];
      std::printf("%s: difference %.4g mm -> %.4g mm, ratio %.3f\n",
                  CouplingNames()[static_cast<std::size_t>(s.simulation.coupling)].data(),
                  1e3 * difference[k], 1e3 * difference[k + 1], ratio);
      EXPECT_GT(ratio, 1.7);
      EXPECT_LT(ratio, 2.3);
    }
  }
}

TEST_F(Sil, FloatFliesAsDoubleDoesToItsRoundOff) {
  const Scenario s;
  const ScheduleSet set = Schedule(s, 200.0, 120.0);
  const auto wide = Compiled(s, set, 250.0, false), narrow = Compiled(s, set, 250.0, true);
  ASSERT_TRUE(wide && narrow);
  EXPECT_FALSE(wide->single_precision());
  EXPECT_TRUE(narrow->single_precision());
  const SilResult a = Fly(s, *wide, {0.25, 5.0}), b = Fly(s, *narrow, {0.25, 5.0});
  for (std::size_t k = 0; k < a.rows.size(); ++k) {
    EXPECT_NEAR(a.rows[k].err_sil, b.rows[k].err_sil, 2e-6) << a.rows[k].mass << " kg";
  }
}

TEST_F(Sil, TheIntegralFarEndLawFliesItsGeneratedFormAndEveryFarEndHeaderIsStrictCpp11) {
  Scenario s = PhysicalFarEnd();
  ASSERT_EQ(ApplyOverride("grip.kind", "pin", &s).message(), "");
  ASSERT_EQ(ApplyOverride("follower.law", "far_end_integral", &s).message(), "");
  ASSERT_EQ(ApplyOverride("follower.stiffness.z", "50", &s).message(), "");
  ASSERT_EQ(ApplyOverride("vehicle.rotor_min", "3000", &s).message(), "");
  ASSERT_EQ(ApplyOverride("vehicle.rotor_max", "10000", &s).message(), "");
  const ScheduleSet set = Schedule(s, 200.0, 120.0);
  const auto code = Compiled(s, set, 250.0, false);
  ASSERT_TRUE(code);
  const SilResult r = Fly(s, *code, {0.25, 5.0});
  for (const SilRow& row : r.rows) {
    ASSERT_EQ(row.sil_status, RunStatus::kOk);
    EXPECT_LE(std::abs(row.err_sil - row.err_continuous),
              std::max(0.05 * row.err_continuous, 1e-3));
  }
  // far_end and far_end_integral with rotor bounds (which bring <cmath>), float and double, as
  // the flight code's compilers take them.
  Scenario plain = PhysicalFarEnd();
  Scenario routine = WithRoutine();
  for (const Scenario* law : {&plain, &s, &routine}) {
    for (const bool single : {false, true}) {
      ControllerExportOptions o;
      o.single_precision = single;
      std::string text;
      ASSERT_FALSE(ExportController(*law, Schedule(*law, 200.0, 120.0), o, &text));
      const fs::path header = dir_ / "follower_controller.hpp";
      std::ofstream(header) << text;
      for (const char* cxx : {"g++", "clang++"}) {
        const std::string command = fmt::format(
            "{} -std=c++11 -fno-exceptions -fno-rtti -Wall -Wextra -Wconversion -Werror -pedantic "
            "-fsyntax-only -x c++ '{}'",
            cxx, header.string());
        const int status = std::system(command.c_str());
        EXPECT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0) << command;
        // The example consumer builds against each form of the header alone.
        const std::string example = fmt::format(
            "{} -std=c++11 -fno-exceptions -fno-rtti -Wall -Wextra -Wconversion -Werror -pedantic "
            "-I '{}' '{}/examples/controller/replay.cpp' -o '{}/replay'",
            cxx, dir_.string(), TANDEMTUNE_SOURCE_DIR, dir_.string());
        const int built = std::system(example.c_str());
        EXPECT_TRUE(WIFEXITED(built) && WEXITSTATUS(built) == 0) << example;
      }
    }
  }
}

// The generated far-end laws replay a recorded input sequence as the simulator's own law parts
// (FarEndLaw, FarEndIntegralLaw of follower_law.hpp) do when their states are integrated with the
// same inputs held over each sample (RK4, 400 substeps): the exact hold of the generated code is
// that integration, to round-off.
TEST_F(Sil, TheGeneratedFarEndLawsReplayInputsAsTheSimulatorsOwnLawPartsDo) {
  Scenario integral = PhysicalFarEnd();
  ASSERT_EQ(ApplyOverride("follower.law", "far_end_integral", &integral).message(), "");
  ASSERT_EQ(ApplyOverride("vehicle.rotor_min", "3000", &integral).message(), "");
  ASSERT_EQ(ApplyOverride("vehicle.rotor_max", "10000", &integral).message(), "");
  for (Scenario s : {PhysicalFarEnd(), integral}) {
    // Every axis rebuilt from the far end, so that e is the inputs' alone (the dead-reckoned axes
    // hold e over the sample: controller_test checks them against the law of docs/controller.md).
    ASSERT_EQ(ApplyOverride("follower.far_end_axes", "xyz", &s).message(), "");
    ASSERT_EQ(ApplyOverride("payload.mass", "2", &s).message(), "");
    const ScheduleSet set = Schedule(s, 200.0, 120.0);
    s.follower.p_z = set.gains[0].Evaluate(s.payload.mass);
    const Model model = BuildModel(s);
    const double rate = 250.0, h = 1.0 / rate;
    const auto code = Compiled(s, set, rate, false);
    ASSERT_TRUE(code);
    std::unique_ptr<SampledController> flown = code->Make();
    flown->Reset();
    namespace vs = vehicle_state;
    constexpr std::size_t n = dynamics::FarEndIntegralLaw::kStates;
    const bool with_integral = s.follower.law != PhysicalFarEnd().follower.law;
    double law[n] = {};
    double follower[vs::kSize] = {};
    double worst = 0.0;
    for (int k = 0; k < 1500; ++k) {
      const double t = k * h, w = 2 * std::numbers::pi;
      dynamics::Measurement<double> y;
      ControllerReadings r;
      for (int i = 0; i < 3; ++i) {
        y.force[i] = r.force[i] = 0.4 * std::sin(w * 0.7 * t + i) + 0.05 * i;
        y.accel[i] = r.accel[i] = 0.3 * std::cos(w * 0.9 * t + 2 * i);
        r.vel[i] = follower[vs::kVel + i] = 0.1 * std::sin(w * 0.3 * t - i);
        r.pos[i] = follower[vs::kPos + i] =
            (i == 0 ? -2.0 : 0.0) + 0.05 * std::sin(w * 0.2 * t + i);
        y.direction_rate[i] = r.direction_rate[i] = 0.02 * std::cos(w * 0.4 * t + i);
        y.far_accel[i] = r.far_accel[i] = 0.2 * std::sin(w * 1.1 * t + i);
      }
      y.direction[1] = r.direction[1] = 0.01 * std::sin(w * 0.5 * t);
      y.direction[2] = r.direction[2] = 0.01 * std::cos(w * 0.3 * t);
      y.direction[0] = r.direction[0] =
          std::sqrt(1.0 - y.direction[1] * y.direction[1] - y.direction[2] * y.direction[2]);
      r.payload = s.payload.mass;
      if (k == 0) dynamics::FarEndLaw::Initialize(model, law);  // p_c at the model's start
      if (k == 0) {
        for (int i = 0; i < 3; ++i) law[i] = follower[vs::kPos + i];  // as reset() arms it
      }
      const auto command = [&](const double* at, double* d) {
        return with_integral
                   ? dynamics::FarEndIntegralLaw::Command(model, y, follower, at, d, follower)
                   : dynamics::FarEndLaw::Command(model, y, follower, at, d, follower);
      };
      double d[n] = {};
      const dynamics::AttitudeCommand<double> want = command(law, d);
      const ControllerCommands got = flown->Step(r);
      for (const auto& [a, b] : {std::pair{got.roll, want.roll}, std::pair{got.pitch, want.pitch},
                                 std::pair{got.collective, want.collective}}) {
        worst = std::max(worst, std::abs(a - b) / (1.0 + std::abs(b)));
      }
      const int sub = 400;
      const double dt = h / sub;
      for (int j = 0; j < sub; ++j) {
        double k1[n] = {}, k2[n] = {}, k3[n] = {}, k4[n] = {}, at[n] = {};
        command(law, k1);
        for (std::size_t i = 0; i < n; ++i) at[i] = law[i] + 0.5 * dt * k1[i];
        command(at, k2);
        for (std::size_t i = 0; i < n; ++i) at[i] = law[i] + 0.5 * dt * k2[i];
        command(at, k3);
        for (std::size_t i = 0; i < n; ++i) at[i] = law[i] + dt * k3[i];
        command(at, k4);
        for (std::size_t i = 0; i < n; ++i)
          law[i] += dt / 6 * (k1[i] + 2 * (k2[i] + k3[i]) + k4[i]);
      }
    }
    std::printf("%s: worst difference %.3g\n", code->law().c_str(), worst);
    EXPECT_LT(worst, 1e-10) << code->law();
  }
}

// The realistic physical world with the pre-flight routine (data/scenarios/realistic_physical.yaml
// as far as `sil_test` needs it): far_end_integral on pins, rotor bounds, the routine on.
Scenario WithRoutine() {
  Scenario s = PhysicalFarEnd();
  for (const auto& [key, value] : std::initializer_list<std::pair<const char*, const char*>>{
           {"grip.kind", "pin"},
           {"follower.law", "far_end_integral"},
           {"follower.stiffness.z", "50"},
           {"vehicle.rotor_min", "3000"},
           {"vehicle.rotor_max", "10000"},
           {"preflight.hover", "10"}}) {
    EXPECT_EQ(ApplyOverride(key, value, &s).message(), "") << key;
  }
  return s;
}

// The routine's state machine in the generated code, by hand: the tare is the ground's mean, the
// mass −2 F̄_z / g of the tared hover load (M60), the hover speed the rotors' mean (M61); the law
// is silent until the climb and refuses a hover before the tare and a climb before the routine.
TEST_F(Sil, TheGeneratedRoutineTaresReadsTheMassAndLearnsTheHoverSpeed) {
  const Scenario s = WithRoutine();
  ControllerExportOptions o;
  std::string text;
  ASSERT_FALSE(ExportController(s, Schedule(s, 200.0, 120.0), o, &text));
  std::ofstream(dir_ / "follower_controller.hpp") << text;
  std::ofstream(dir_ / "routine.cpp") << R"(#include <cstdio>
#include "follower_controller.hpp"
int main() {
  using namespace tandemtune::generated;
  follower_controller c;
  follower_controller_inputs in = {};
  in.payload_kg = 3.0;
  in.dir[0] = 1.0;
  const unsigned n = follower_controller::kRoutineSamples;
  in.phase = follower_controller::kHover;  // before the tare: refused
  c.step(in);
  std::printf("%u %u\n", n, c.status());
  in.phase = follower_controller::kClimb;  // before the routine: silent
  follower_controller_outputs out = c.step(in);
  std::printf("%u %g\n", c.status(), out.rotor_rpm);
  in.phase = follower_controller::kGround;
  for (unsigned k = 0; k < n; ++k) {  // a bias of (0.1, -0.2, 0.3) N with a +-0.05 N square wave
    const double wave = k % 2 == 0 ? 0.05 : -0.05;
    in.force_N[0] = 0.1 + wave; in.force_N[1] = -0.2 + wave; in.force_N[2] = 0.3 + wave;
    out = c.step(in);
  }
  std::printf("%u %g\n", c.status(), out.rotor_rpm);
  in.phase = follower_controller::kHover;
  for (unsigned k = 0; k < n; ++k) {  // a 2.5 kg beam on two pins, the rotors at 6000 +- 10 rpm
    in.force_N[2] = 0.3 - 0.5 * 2.5 * 9.81 + (k % 2 == 0 ? 0.02 : -0.02);
    in.accel_m_s2[0] = 0.04; in.accel_m_s2[1] = -0.03; in.accel_m_s2[2] = 0.02;
    in.rotor_rpm_mean = 6000.0 + (k % 2 == 0 ? 10.0 : -10.0);
    out = c.step(in);
  }
  std::printf("%u %d %.17g %.17g %g\n", c.status(), c.routine_done() ? 1 : 0,
              c.routine_mass_kg(), c.routine_hover_rpm(), out.hover_rpm);
  return 0;
}
)";
  const std::string exe = (dir_ / "routine").string();
  ASSERT_EQ(std::system(fmt::format("c++ -std=c++11 -Wall -Wextra -Werror -I '{}' '{}' -o '{}'",
                                    dir_.string(), (dir_ / "routine.cpp").string(), exe)
                            .c_str()),
            0);
  ASSERT_EQ(std::system(fmt::format("'{}' > '{}'", exe, (dir_ / "out.txt").string()).c_str()), 0);
  std::ifstream in(dir_ / "out.txt");
  unsigned samples = 0, status = 0;
  double rpm = 0.0, mass = 0.0, hover = 0.0, hover_out = 0.0;
  int done = 0;
  in >> samples >> status;
  EXPECT_EQ(samples, 2500u);  // 10 s at 250 Hz
  EXPECT_EQ(status, 32u);     // kPreflightOrder
  in >> status >> rpm;
  EXPECT_EQ(status, 16u);  // kPreflightIncomplete
  EXPECT_EQ(rpm, 0.0);
  in >> status >> rpm;
  EXPECT_EQ(status, 8u);  // kPreflightRunning: the ground phase just ended
  EXPECT_EQ(rpm, 0.0);
  in >> status >> done >> mass >> hover >> hover_out;
  EXPECT_EQ(status, 0u);
  EXPECT_EQ(done, 1);
  // The square waves average out over an even count: the tare is 0.3 N on z, the tared load
  // −2.5 g / 2, so m̂ = 2.5 kg; the hover speed 6000 rpm (to the running means' round-off).
  EXPECT_NEAR(mass, 2.5, 1e-12);
  EXPECT_NEAR(hover, 6000.0, 1e-9);
  EXPECT_EQ(hover_out, hover);
}

// In the loop the code flies its routine before the climb (the plant keeps the sensors' offsets
// before any tare); the continuous law flies the model's routine (RunPreflight, applied to the
// sample's model). Where the routine's readings are the model's averages and nothing is noisy, the
// two agree within the rate's bound, nominal and over samples with biases, kF and mass errors.
TEST_F(Sil, TheRoutineInTheLoopAgreesWithTheModelsRoutine) {
  Scenario s = WithRoutine();
  for (const auto& [key, value] : std::initializer_list<std::pair<const char*, const char*>>{
           {"uncertainty.thrust_constant", "0.05"},
           {"disturbance.mass_estimate", "0.1"},
           {"disturbance.force_sensor.bias", "0.2"},
           {"disturbance.imu.accel_bias", "0.05"},
           {"monte_carlo.samples", "6"}}) {
    ASSERT_EQ(ApplyOverride(key, value, &s).message(), "") << key;
  }
  const auto code = Compiled(s, Schedule(s, 200.0, 120.0), 250.0, false);
  ASSERT_TRUE(code);
  EXPECT_TRUE(code->has_routine());
  const SilResult r = Fly(s, *code, {0.5, 5.0});
  for (const SilRow& row : r.rows) {
    ASSERT_EQ(row.sil_status, RunStatus::kOk);
    std::printf("%g kg: nominal %.4f / %.4f mm, p95 %.4f / %.4f mm, worst %.4f / %.4f mm\n",
                row.mass, 1e3 * row.err_continuous, 1e3 * row.err_sil, 1e3 * row.continuous_p95,
                1e3 * row.sil_p95, 1e3 * row.continuous_worst, 1e3 * row.sil_worst);
    for (const auto& [a, b] :
         {std::pair{row.err_continuous, row.err_sil}, std::pair{row.continuous_p95, row.sil_p95},
          std::pair{row.continuous_worst, row.sil_worst}}) {
      EXPECT_LE(std::abs(a - b), std::max(0.05 * a, 1e-3)) << row.mass << " kg";
    }
  }
}

TEST_F(Sil, AHeaderThatDoesNotCompileIsRefusedWithTheCompilersFirstErrorLine) {
  const fs::path bad = dir_ / "bad.hpp";
  std::ofstream(bad) << "struct follower_controller_inputs {\n  double force_N[3];\n};\n"
                        "int broken = ;\n";
  std::unique_ptr<CompiledController> c;
  const std::string p =
      CompiledController::Compile(bad.string(), "c++", dir_.string(), &c).message();
  EXPECT_TRUE(p.starts_with("does not compile (c++ exited with 1): ")) << p;
  EXPECT_NE(p.find("bad.hpp:4:"), std::string::npos) << p;
  EXPECT_NE(p.find("error"), std::string::npos) << p;
  EXPECT_EQ(p.find('\n'), std::string::npos);
  EXPECT_FALSE(c);
  EXPECT_EQ(CompiledController::Compile(bad.string(), "no-such-compiler-here", dir_.string(), &c)
                .message(),
            "cannot run the compiler no-such-compiler-here: No such file or directory");
  std::ofstream(dir_ / "plain.hpp") << "int x;\n";
  EXPECT_EQ(CompiledController::Compile((dir_ / "plain.hpp").string(), "c++", dir_.string(), &c)
                .message(),
            "is not a controller header written by " + Field("controller_export") +
                " (no <name>_inputs struct)");
  // A header of another law than the scenario's.
  const Scenario paper;
  const auto far = Compiled(PhysicalFarEnd(), Schedule(PhysicalFarEnd(), 200.0, 120.0), 250, false);
  ASSERT_TRUE(far);
  SilRequest r;
  r.scenario = paper;
  r.masses = {1.0};
  r.controller = far.get();
  SilResult result;
  EXPECT_EQ(Spellings{}.Spell(RunSil(r, &result).message()),
            "controller: the header implements follower.law far_end, the scenario's is force");
}

// The command's job in one call: a request checked field by field, a header flown into the
// folder's files and the terminal's table, a rate study refused by the law's minimum rate before
// anything is compiled.
TEST_F(Sil, TheJobChecksItsFieldsAndFliesAHeaderIntoTheFolderFilesAndTheTable) {
  const Scenario paper;
  SilJob job;
  job.masses = {1.0};
  EXPECT_EQ(Spellings{}.Spell(job.Validate().message()),
            "sil: give one of controller FILE or rates LIST");
  job.rates = {250.0};
  EXPECT_EQ(job.Validate().field(), "rates");
  job.model = Schedule(paper, 200.0, 120.0);
  job.max_step = 0.0;
  EXPECT_EQ(job.Validate().field(), "max_step");
  EXPECT_EQ(Spellings{}.Spell(job.Validate().message()), "max_step: must be in (0, 0.1] s (got 0)");
  job.max_step = 1e-3;
  job.rates = {10.0};  // below the law's minimum: refused by the export, nothing compiled
  const SilJobResult slow = RunSilJob(job);
  EXPECT_EQ(slow.status.code(), Status::Code::kInvalid);
  EXPECT_EQ(slow.status.field(), "rates");
  EXPECT_TRUE(slow.files.empty());
  std::vector<double> rates;
  EXPECT_TRUE(ParseRateList("250,500", &rates).ok());
  EXPECT_EQ(rates, (std::vector<double>{250.0, 500.0}));
  EXPECT_EQ(ParseRateList("250,-1", &rates).field(), "rates");

  std::string text;
  ASSERT_FALSE(ExportController(paper, Schedule(paper, 200.0, 120.0), {}, &text));
  const std::string header = (dir_ / "c.hpp").string();
  std::ofstream(header) << text;
  job.rates.clear();
  job.controller = header;
  job.compiler = "c++";
  job.context.threads = 2;
  const SilJobResult r = RunSilJob(job);
  ASSERT_TRUE(r.status.ok()) << r.status.message();
  ASSERT_TRUE(r.sil.has_value());
  ASSERT_EQ(r.sil->rows.size(), 1u);
  EXPECT_TRUE(r.code_ok);
  ASSERT_EQ(r.files.size(), 2u);
  EXPECT_EQ(r.files[0].first, "sil.csv");
  EXPECT_EQ(r.files[0].second, SilCsv(*r.sil));
  EXPECT_EQ(r.files[1].first, "sil_series.csv");
  ASSERT_EQ(r.console.size(), 2u);  // the heading and the one mass
  EXPECT_EQ(r.console[0], "mass [kg]  continuous [mm]       code [mm]   diff [mm]");
  EXPECT_TRUE(r.console[1].starts_with("        1  ")) << r.console[1];
  EXPECT_EQ(r.info.header, header);
  EXPECT_NE(r.info.command.find("-std=c++17"), std::string::npos) << r.info.command;
  EXPECT_EQ(r.info.rate_hz, 250.0);
  const std::string report = r.Report(DrawnFigures{{}, "", "no matplotlib"});
  EXPECT_TRUE(report.starts_with("# Software in the loop\n")) << report;
  EXPECT_TRUE(report.ends_with("No figures were drawn: no matplotlib\n")) << report;
}

}  // namespace
}  // namespace tandemtune
