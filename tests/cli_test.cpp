// The CLI end to end in a temporary folder: outputs, exit codes, exact error lines, and that a bad
// input writes nothing and leaves an existing output as it was (docs/reliability.md).
#include <cmath>

#include "cli_fixture.hpp"

namespace {

using namespace tandemtune::testing_cli;
namespace fs = std::filesystem;

TEST_F(Cli, SimulateWritesTheTimeSeriesAndPrintsTheMetrics) {
  const Result r = Tool("simulate --out run.csv");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.out.find("status          ok"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("peak |Err_z|"), std::string::npos);
  EXPECT_NE(r.out.find("integrator rk4_dense (step 0.03 s)"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("500 steps, 2001 right-hand-side evaluations"), std::string::npos);
  std::istringstream csv(Slurp(dir_ / "run.csv"));
  std::string header;
  std::getline(csv, header);
  EXPECT_EQ(header,
            "t_s,leader_x_m,leader_y_m,leader_z_m,follower_x_m,follower_y_m,follower_z_m,"
            "leader_vx_mps,leader_vy_mps,leader_vz_mps,follower_vx_mps,follower_vy_mps,"
            "follower_vz_mps,leader_roll_rad,leader_pitch_rad,leader_yaw_rad,follower_roll_rad,"
            "follower_pitch_rad,follower_yaw_rad,contact_force_x_N,contact_force_y_N,"
            "contact_force_z_N,err_z_m,leader_rotor1_rpm,leader_rotor2_rpm,leader_rotor3_rpm,"
            "leader_rotor4_rpm,follower_rotor1_rpm,follower_rotor2_rpm,follower_rotor3_rpm,"
            "follower_rotor4_rpm");
  const std::size_t columns = Split(header, ',').size();
  std::size_t rows = 0;
  double peak = 0.0;
  for (std::string line; std::getline(csv, line); ++rows) {
    const std::vector<std::string> cells = Split(line, ',');
    ASSERT_EQ(cells.size(), columns) << line;
    const double t = std::stod(cells[0]);
    EXPECT_NEAR(t, 0.004 * static_cast<double>(rows), 1e-12);
    const double err = std::stod(cells[22]);
    EXPECT_EQ(err, std::stod(cells[3]) - std::stod(cells[6]));  // err_z = z_L − z_F
    if (rows > 0) peak = std::max(peak, std::abs(err));
  }
  EXPECT_EQ(rows, 3751u);  // t = 0 … 15 s every 4 ms
  // The printed peak is the CSV's peak.
  const std::size_t at = r.out.find("peak |Err_z|");
  EXPECT_NEAR(std::stod(r.out.substr(at + 16)), peak, 1e-9);
  EXPECT_EQ(Files(), std::vector<std::string>{"run.csv"});  // no temporary left behind
}

TEST_F(Cli, MassGainAndIntegratorFlagsReachTheRun) {
  const Result rk4 = Tool("simulate --mass 5 --pz 120");
  const Result cvode = Tool("simulate --mass 5 --pz 120 --integrator cvode");
  ASSERT_EQ(rk4.code, 0) << rk4.err;
  ASSERT_EQ(cvode.code, 0) << cvode.err;
  EXPECT_NE(rk4.out.find("mP = 5 kg, P_Z = 120 rpm/N"), std::string::npos);
  EXPECT_NE(cvode.out.find("integrator cvode (Adams"), std::string::npos);
  const Result light = Tool("simulate --mass 0.5 --pz 120");
  EXPECT_NE(light.out.find("mP = 0.5 kg"), std::string::npos);
  EXPECT_NE(light.out.substr(light.out.find("peak")), rk4.out.substr(rk4.out.find("peak")));
}

TEST_F(Cli, ScenarioPrintsYamlThatReadsBackToTheSameScenario) {
  const Result printed = Tool("scenario");
  ASSERT_EQ(printed.code, 0) << printed.err;
  Spit(dir_ / "s.yaml", printed.out);
  const Result again = Tool("scenario --scenario s.yaml");
  ASSERT_EQ(again.code, 0) << again.err;
  EXPECT_EQ(again.out, printed.out);
  // A file run and the embedded default give the same run.
  const std::string from_file = Tool("simulate --scenario s.yaml").out;
  const std::string embedded = Tool("simulate").out;
  const auto metrics = [](const std::string& out) {
    return out.substr(0, out.find("integrator  "));
  };
  EXPECT_EQ(metrics(from_file), metrics(embedded));
}

TEST_F(Cli, SchemaDocumentMatchesTheCode) {
  const Result schema = Tool("scenario --schema");
  ASSERT_EQ(schema.code, 0);
  const std::string doc = Slurp(fs::path(TANDEMTUNE_SOURCE_DIR) / "docs" / "scenario.md");
  EXPECT_NE(doc.find(schema.out), std::string::npos)
      << "docs/scenario.md is out of date: regenerate its table with `tandemtune scenario "
         "--schema`";
}

struct BadCall {
  const char* args;
  const char* setup_file;  // written as bad.yaml first, if not null
  const char* error_line;  // the exact single line on stderr
};

void PrintTo(const BadCall& c, std::ostream* os) {
  *os << "'" << c.args << "'";
}

class CliRejects : public Cli, public ::testing::WithParamInterface<BadCall> {};

TEST_P(CliRejects, WithExitCode2OneLineAndNothingWritten) {
  const BadCall& c = GetParam();
  if (c.setup_file != nullptr) Spit(dir_ / "bad.yaml", c.setup_file);
  Spit(dir_ / "run.csv", "previous result\n");
  const std::vector<std::string> before = Files();
  const Result r = Tool(std::string(c.args));
  EXPECT_EQ(r.code, 2);
  EXPECT_EQ(r.err, std::string(c.error_line) + "\n");
  EXPECT_EQ(Files(), before);
  EXPECT_EQ(Slurp(dir_ / "run.csv"), "previous result\n");
}

INSTANTIATE_TEST_SUITE_P(
    BadInputs, CliRejects,
    ::testing::Values(
        BadCall{"simulate --scenario missing.yaml --out run.csv", nullptr,
                "tandemtune: error: missing.yaml: cannot read: No such file or directory"},
        BadCall{"simulate --scenario . --out run.csv", nullptr,
                "tandemtune: error: .: is a folder, not a file"},
        BadCall{"simulate --scenario bad.yaml --out run.csv", "follower: {p_z: 1\n",
                "tandemtune: error: bad.yaml: line 2: malformed YAML: end of map flow not found"},
        BadCall{"simulate --scenario bad.yaml --out run.csv", "follower:\n  pz: 1\n",
                "tandemtune: error: bad.yaml: line 2: follower.pz: unknown key"},
        BadCall{
            "simulate --scenario bad.yaml --out run.csv", "payload:\n  mass: heavy\n",
            "tandemtune: error: bad.yaml: line 2: payload.mass: expected a number, got 'heavy'"},
        BadCall{"simulate --scenario bad.yaml --out run.csv", "payload:\n  mass: -1\n",
                "tandemtune: error: bad.yaml: line 2: payload.mass: must be in [0, 200] (got -1)"},
        BadCall{"simulate --scenario bad.yaml --out run.csv", "simulation:\n  horizon: 0.004\n",
                "tandemtune: error: bad.yaml: simulation.output_step: must be smaller than "
                "simulation.horizon = 0.004 (got 0.004)"},
        BadCall{"simulate --mass -1 --out run.csv", nullptr,
                "tandemtune: error: --mass: must be in [0, 200] (got -1)"},
        // The pre-flight routine: a key out of its range, a step the coupling cannot do.
        BadCall{"simulate --set preflight.hover=700 --out run.csv", nullptr,
                "tandemtune: error: --set preflight.hover: must be in [0, 600] (got 700)"},
        BadCall{"simulate --set preflight.hover=10 --out run.csv", nullptr,
                "tandemtune: error: scenario: preflight.mass_from_force: needs a grip that carries "
                "the beam (simulation.coupling = physical); set it off or preflight.hover = 0"},
        // A grip so soft that the beam's weight alone stretches it past the divergence limit.
        BadCall{"simulate --set simulation.coupling=physical --set grip.stiffness=10 --out run.csv",
                nullptr,
                "tandemtune: error: scenario: grip.stiffness: the beam's weight alone stretches "
                "each grip by 2.453 m at payload.mass = 5 kg, beyond "
                "simulation.divergence_stretch = 0.5 m (got 10 N/m)"},
        // A rotor that never responds kept the leader on the ground and the run "ok".
        BadCall{"simulate --set vehicle.rotor_time_constant=1e300 --out run.csv", nullptr,
                "tandemtune: error: --set vehicle.rotor_time_constant: must be in [1e-4, 2] (got "
                "1e+300)"},
        // The physical coupling's beam and grips (docs/model.md §9).
        BadCall{"simulate --set grip.stiffness=-1 --out run.csv", nullptr,
                "tandemtune: error: --set grip.stiffness: must be in (0, 1e7] (got -1)"},
        BadCall{"simulate --set grip.damping=1e9 --out run.csv", nullptr,
                "tandemtune: error: --set grip.damping: must be in [0, 1e5] (got 1000000000)"},
        BadCall{"simulate --set grip.kind=welded --out run.csv", nullptr,
                "tandemtune: error: --set grip.kind: must be one of pin | rigid (got 'welded')"},
        BadCall{"simulate --set grip.rot_stiffness=-5 --out run.csv", nullptr,
                "tandemtune: error: --set grip.rot_stiffness: must be in [0, 1e6] (got -5)"},
        BadCall{"simulate --set payload.radius=0 --out run.csv", nullptr,
                "tandemtune: error: --set payload.radius: must be in [1e-4, 5] (got 0)"},
        BadCall{"simulate --set simulation.coupling=physical --mass 0.05 --out run.csv", nullptr,
                "tandemtune: error: scenario: payload.mass: must be >= 0.1 kg for "
                "simulation.coupling = physical, where the beam is a body of its own (got 0.05)"},
        BadCall{
            "simulate --set simulation.coupling=physical --set payload.radius=1.5 --out run.csv",
            nullptr,
            "tandemtune: error: scenario: payload.radius: must be below half of "
            "payload.beam_length = 2 (got 1.5)"},
        BadCall{"simulate --set follower.law=far_end --out run.csv", nullptr,
                "tandemtune: error: scenario: follower.law: far_end needs simulation.coupling = "
                "physical (it reads the beam's direction at the grip)"},
        BadCall{"simulate --set follower.far_end_axes=w --out run.csv", nullptr,
                "tandemtune: error: --set follower.far_end_axes: must be one of x | y | z | xy | "
                "xz | yz | xyz (got 'w')"},
        BadCall{"simulate --mass nan --out run.csv", nullptr,
                "tandemtune: error: --mass: must be a finite number (got nan)"},
        BadCall{"simulate --pz inf --out run.csv", nullptr,
                "tandemtune: error: --pz: must be a finite number (got inf)"},
        BadCall{"simulate --pz 0 --out run.csv", nullptr,
                "tandemtune: error: --pz: must be in (0, 1e9] (got 0)"},
        BadCall{"simulate --pz abc --out run.csv", nullptr,
                "tandemtune: error: --pz: expected a number, got 'abc'"},
        BadCall{"simulate --integrator euler --out run.csv", nullptr,
                "tandemtune: error: --integrator: must be one of rk4 | cvode | rk4_dense | auto | "
                "dp5 | dopri5 | dirk (got "
                "'euler')"},
        BadCall{"simulate --set simulation.rk4_step=-1 --out run.csv", nullptr,
                "tandemtune: error: --set simulation.rk4_step: must be in [1e-12, 100] (got -1)"},
        BadCall{"simulate --set follower.pz=1 --out run.csv", nullptr,
                "tandemtune: error: --set follower.pz: unknown parameter"},
        BadCall{"simulate --set follower.p_z --out run.csv", nullptr,
                "tandemtune: error: --set: expected key=value, got 'follower.p_z'"},
        BadCall{"simulate --set simulation.horizon=0.002 --out run.csv", nullptr,
                "tandemtune: error: scenario: simulation.output_step: must be smaller than "
                "simulation.horizon = 0.002 (got 0.004)"},
        BadCall{"simulate --out nowhere/run.csv", nullptr,
                "tandemtune: error: --out: folder nowhere does not exist"},
        BadCall{"simulate --scenario bad.yaml --out bad.yaml", "payload:\n  mass: 1\n",
                "tandemtune: error: --out: bad.yaml is also the input --scenario; choose another "
                "output"},
        BadCall{"simulate --bogus", nullptr,
                "tandemtune: error: The following argument was not expected: --bogus "
                "(see tandemtune --help)"},
        BadCall{"", nullptr,
                "tandemtune: error: A subcommand is required (see tandemtune --help)"}));

TEST_F(Cli, ADivergedRunExitsWith3AndSaysWhy) {
  // A leader told to chase a target 400 m away with a stiff gain flips over: the closed loop's own
  // divergence, at the same time whatever the integrator. Unstable at hover, the loop is
  // integrated by the reference itself on the default path.
  const std::string flip = "simulate --set manoeuvre.target.x=400 --set leader.kp.x=100";
  const Result r = Tool(flip + " --out run.csv");
  EXPECT_EQ(r.code, 3);
  EXPECT_NE(r.out.find("integrator cvode (BDF, autodiff Jacobian, sparse LU, rtol 1e-09"),
            std::string::npos)
      << r.out;
  EXPECT_NE(r.out.find("status          diverged at t = 0.088 s"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("peak |Err_z|    nan m"), std::string::npos);
  EXPECT_NE(Tool(flip + " --integrator rk4_dense").out.find("diverged at t = 0.088 s"),
            std::string::npos);
  EXPECT_EQ(Split(Slurp(dir_ / "run.csv"), '\n').size(), 1u + 23u);  // t = 0 … 0.088 s
}

// A numerical failure is not a physical one: where a fixed step the user chose lies outside RK4's
// stability region at hover, the run is retried at half the step until it is not, and reports
// CVODE's numbers; where no step down to 1/32 of it is stable, the status says so and names the
// remedy. The default path chooses a stable step, or BDF, from the start.
TEST_F(Cli, AnUnstableFastPathIsRetriedAtSmallerStepsNotReportedAsDiverged) {
  const Result fast =
      Tool("simulate --mass 8 --set follower.damping.z=1000 --integrator rk4_dense --out run.csv");
  ASSERT_EQ(fast.code, 0) << fast.out;
  EXPECT_NE(fast.out.find("status          ok"), std::string::npos) << fast.out;
  EXPECT_NE(fast.out.find("(step 0.03 s, unstable there: the step halved 1 times, to 0.015 s)"),
            std::string::npos)
      << fast.out;
  const Result automatic = Tool("simulate --mass 8 --set follower.damping.z=1000");
  EXPECT_NE(automatic.out.find("integrator rk4_dense (step 0.01358695652173913 s)\n"),
            std::string::npos)
      << automatic.out;
  const Result cvode = Tool("simulate --mass 8 --set follower.damping.z=1000 --integrator cvode");
  const auto peak = [](const std::string& out) {
    return std::stod(out.substr(out.find("peak |Err_z|") + 16));
  };
  EXPECT_NEAR(peak(fast.out), peak(cvode.out), 1e-6);
  EXPECT_EQ(Split(Slurp(dir_ / "run.csv"), '\n').size(), 1u + 3751u);  // only the retry's samples
  EXPECT_NEAR(peak(automatic.out), peak(cvode.out), 1e-6);
  const Result failed = Tool("simulate --pz 1e8 --integrator rk4_dense");
  EXPECT_EQ(failed.code, 3);
  EXPECT_NE(failed.out.find("status          integration_failed at t = 0 s: the fixed-step "
                            "integrator is unstable at every step down to 1/32 of the configured "
                            "one; use simulation.integrator: cvode"),
            std::string::npos)
      << failed.out;
  EXPECT_NE(Tool("simulate --pz 1e8 --integrator cvode").out.find("status          ok"),
            std::string::npos);
  EXPECT_NE(Tool("simulate --pz 1e8").out.find("status          ok"), std::string::npos);
}

}  // namespace
