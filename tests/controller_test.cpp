// The follower's law exported as flight code (docs/controller.md): the example flight-code program
// (examples/controller/replay.cpp) compiled against the generated header alone, as strict C++11 by
// g++ and clang, in double and float, replays an input sequence; its outputs are
// checked against an independent discretisation written here from docs/model.md (M21-M26) — the
// law's states integrated under held inputs by RK4 at 400 substeps a sample — and its bad inputs.
#include <fmt/format.h>
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <numbers>

#include "cli_fixture.hpp"
#include "tandemtune/core/scenario_yaml.hpp"
#include "tandemtune/core/text.hpp"
#include "tandemtune/engine/fit_schedule.hpp"
#include "tandemtune/fit/exporters.hpp"
#include "tandemtune/fit/model_json.hpp"
#include "tandemtune/studies/controller_export.hpp"
#include "tandemtune/studies/export.hpp"

namespace tandemtune::testing_cli {
namespace {

int Shell(const std::string& command) {
  const int status = std::system(command.c_str());
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

// One sample's inputs: force, acceleration, velocity, position (3 each) and the payload mass.
struct Sample {
  double f[3], a[3], v[3], p[3], mass;
};

std::vector<Sample> InputSequence(std::size_t n, double h) {
  std::vector<Sample> out(n);
  for (std::size_t k = 0; k < n; ++k) {
    const double t = static_cast<double>(k) * h;
    Sample& s = out[k];
    for (int i = 0; i < 3; ++i) {
      s.f[i] = 0.4 * std::sin(2 * std::numbers::pi * 0.7 * t + i) + 0.05 * i;
      s.a[i] = 0.3 * std::cos(2 * std::numbers::pi * 0.9 * t + 2 * i);
      s.v[i] = 0.1 * std::sin(2 * std::numbers::pi * 0.3 * t - i);
      s.p[i] = (i == 0 ? -2.0 : 0.0) + 0.05 * std::sin(2 * std::numbers::pi * 0.2 * t + i);
    }
    s.mass = 2.5 + 2.0 * std::sin(2 * std::numbers::pi * 0.05 * t);
  }
  return out;
}

// The law from docs/model.md, its states integrated with the inputs held over each sample.
std::vector<std::array<double, 4>> Reference(const Scenario& sc, const ScheduleSet& set,
                                             double washout, double h,
                                             const std::vector<Sample>& in) {
  const FollowerParams& f = sc.follower;
  double pc[3], vc[3] = {0, 0, 0}, s[3] = {0, 0, 0};
  for (int i = 0; i < 3; ++i) pc[i] = in[0].p[i];
  std::vector<std::array<double, 4>> out;
  for (const Sample& x : in) {
    const double m = sc.vehicle.mass + 0.5 * x.mass;
    double e[3], ed[3], ac[3];
    for (int i = 0; i < 3; ++i) {
      ac[i] = x.f[i] / m;
      e[i] = x.f[i] + f.virtual_mass[i] * (ac[i] - x.a[i]) + f.damping[i] * (vc[i] - x.v[i]) +
             f.stiffness[i] * (pc[i] - x.p[i]);
      ed[i] = f.derivative_filter_rate * (e[i] - s[i]);
    }
    double pz = f.p_z, dz = f.d_z;
    for (const ScheduleModel& g : set.gains) {
      (g.output_key == "follower.p_z" ? pz : dz) = g.Evaluate(x.mass);
    }
    out.push_back({-(f.p_y / m * e[1] + f.d_y / m * ed[1]), f.p_x / m * e[0] + f.d_x / m * ed[0],
                   0.0, pz * e[2] + dz * ed[2]});
    const int sub = 400;
    const double dt = h / sub;
    for (int i = 0; i < 3; ++i) {
      // y = (p_c, v_c, s): ṗ = v − ω (p − p_F), v̇ = a_c − ω (v − v_F), ṡ = N (e − s), the
      // inputs and the sample's e held (docs/controller.md).
      const auto rhs = [&](const double y[3], double dy[3]) {
        dy[0] = y[1] - washout * (y[0] - x.p[i]);
        dy[1] = ac[i] - washout * (y[1] - x.v[i]);
        dy[2] = f.derivative_filter_rate * (e[i] - y[2]);
      };
      double y[3] = {pc[i], vc[i], s[i]};
      for (int k = 0; k < sub; ++k) {
        double k1[3], k2[3], k3[3], k4[3], t[3];
        rhs(y, k1);
        for (int j = 0; j < 3; ++j) t[j] = y[j] + 0.5 * dt * k1[j];
        rhs(t, k2);
        for (int j = 0; j < 3; ++j) t[j] = y[j] + 0.5 * dt * k2[j];
        rhs(t, k3);
        for (int j = 0; j < 3; ++j) t[j] = y[j] + dt * k3[j];
        rhs(t, k4);
        for (int j = 0; j < 3; ++j) y[j] += dt / 6 * (k1[j] + 2 * k2[j] + 2 * k3[j] + k4[j]);
      }
      pc[i] = y[0], vc[i] = y[1], s[i] = y[2];
    }
  }
  return out;
}

class Controller : public Cli {
 protected:
  // The schedule of a small table of the default scenario, fitted by the tool.
  ScheduleSet Fitted() {
    EXPECT_EQ(Tool("table --masses 0:0.25:5 --pz 100:20:220 --out t.csv").code, 0);
    const Result scenario = Tool("scenario");
    EXPECT_EQ(scenario.code, 0);
    Spit(dir_ / "s.yaml", scenario.out);  // so that the model records the law it was tuned for
    EXPECT_EQ(Tool("fit --table t.csv --keep-at-bound --scenario s.yaml --out m.json").code, 0);
    ScheduleSet set;
    EXPECT_EQ(SetFromJson(Slurp(dir_ / "m.json"), &set).message(), "");
    return set;
  }
};

TEST_F(Controller, TheGeneratedLawIsTheModelsDiscretisedExactlyInDoubleAndCloselyInFloat) {
  const ScheduleSet set = Fitted();
  const double h = 1.0 / 250;
  const std::vector<Sample> in = InputSequence(1500, h);
  // The readings as the example program (examples/controller/replay.cpp) reads them.
  std::string text =
      "force_x_N,force_y_N,force_z_N,accel_x_m_s2,accel_y_m_s2,accel_z_m_s2,"
      "vel_x_m_s,vel_y_m_s,vel_z_m_s,pos_x_m,pos_y_m,pos_z_m,payload_kg\n";
  for (const Sample& x : in) {
    for (const double* p : {x.f, x.a, x.v, x.p}) {
      text += fmt::format("{:.17g},{:.17g},{:.17g},", p[0], p[1], p[2]);
    }
    text += fmt::format("{:.17g}\n", x.mass);
  }
  Spit(dir_ / "in.csv", text);
  const std::string example =
      (fs::path(TANDEMTUNE_SOURCE_DIR) / "examples" / "controller" / "replay.cpp").string();
  for (const double washout : {0.0, 0.5}) {
    Scenario sc;
    if (washout > 0) {
      ASSERT_EQ(ApplyOverride("follower.law", "force_washout", &sc).message(), "");
    }
    // The replay compares the discretisations: the schedule stands in for one tuned for the law.
    ScheduleSet tuned = set;
    for (ScheduleModel& g : tuned.gains) g.provenance.law = washout > 0 ? "force_washout" : "force";
    const auto reference = Reference(sc, tuned, washout, h, in);
    for (const bool single : {false, true}) {
      ControllerExportOptions o;
      o.rate_hz = 250;
      o.single_precision = single;
      std::string law;
      ASSERT_FALSE(ExportController(sc, tuned, o, &law));
      Spit(dir_ / "follower_controller.hpp", law);
      for (const std::string& cxx :
           {std::string(TANDEMTUNE_CXX_COMPILER), std::string("clang++")}) {
        const std::string exe = (dir_ / "replay").string();
        // Against the header alone: no tandemtune include path, no library.
        ASSERT_EQ(Shell(fmt::format("{} -std=c++11 -fno-exceptions -fno-rtti -Wall -Wextra "
                                    "-Wconversion -Werror -pedantic -I '{}' '{}' -o '{}'",
                                    cxx, dir_.string(), example, exe)),
                  0)
            << cxx;
        ASSERT_EQ(Shell(fmt::format("'{}' < '{}' > '{}'", exe, (dir_ / "in.csv").string(),
                                    (dir_ / "out.csv").string())),
                  0);
        const std::vector<std::string> lines = Split(Slurp(dir_ / "out.csv"), '\n');
        ASSERT_EQ(lines.size(), in.size() + 1);
        EXPECT_EQ(lines[0], "roll_rad,pitch_rad,yaw_rad,rotor_rpm,status");
        double worst = 0.0;
        for (std::size_t k = 0; k < in.size(); ++k) {
          const std::vector<std::string> v = Split(lines[k + 1], ',');
          ASSERT_EQ(v.size(), 5u);
          EXPECT_EQ(v[4], "0") << "status at sample " << k;
          for (std::size_t j = 0; j < 4; ++j) {
            const double want = reference[k][j];
            worst = std::max(worst, std::abs(std::stod(v[j]) - want) / (1.0 + std::abs(want)));
          }
        }
        // Double: the exact hold against RK4 at 400 substeps, to round-off; float: its epsilon
        // over 1500 samples of dead reckoning.
        std::printf("%s %s, washout %g: worst difference %.3g\n", cxx.c_str(),
                    single ? "float" : "double", washout, worst);
        EXPECT_LT(worst, single ? 2e-4 : 1e-10)
            << cxx << (single ? " float" : " double") << ", washout " << washout;
      }
    }
  }
}

TEST_F(Controller, EveryRefusalNamesItsInputAndWritesNothing) {
  Fitted();
  const std::pair<const char*, const char*> cases[] = {
      {"export --model m.json --controller c.hpp --rate 10",
       "tandemtune: error: --rate: must be above 15.92 Hz, where the law's fastest filter (50 1/s) "
       "stays below the Nyquist frequency, and at most 1e6 (got 10)\n"},
      {"export --model m.json --controller c.hpp --set follower.law=position",
       "tandemtune: error: --scenario: follower.law: position has no generated form (force, "
       "force_washout, far_end and far_end_integral have)\n"},
      {"export --model m.json --controller c.hpp --set follower.law=force_washout",
       "tandemtune: error: --model: the schedule was tuned for follower.law force, the scenario's "
       "is force_washout\n"},
      {"export --model m.json --controller c.hpp --set simulation.coupling=physical",
       "tandemtune: error: --model: the schedule was tuned on simulation.coupling paper, the "
       "scenario's is physical\n"},
      {"export --model m.json --controller c.hpp --name 2x",
       "tandemtune: error: --name: must be a C identifier of at most 64 characters (got '2x')\n"},
      {"export --model m.json --header h.hpp --set follower.p_z=100",
       "tandemtune: error: --set: only with --controller\n"},
  };
  ExpectRefused(cases);
  EXPECT_FALSE(fs::exists(dir_ / "c.hpp"));
  EXPECT_FALSE(fs::exists(dir_ / "h.hpp"));
  // Slower than two samples per time constant of the fastest filter: a warning, and the file.
  const Result slow = Tool("export --model m.json --controller c.hpp --rate 60");
  EXPECT_EQ(slow.code, 0);
  EXPECT_EQ(slow.err,
            "tandemtune: warning: --rate 60 Hz leaves the law's fastest filter fewer than two "
            "samples per time constant; 100 Hz or more keeps its discretisation close to the "
            "continuous law (docs/controller.md)\n");
  EXPECT_TRUE(fs::exists(dir_ / "c.hpp"));
}

TEST_F(Controller, SilFliesTheHeaderAndWritesItsFolderOrRefusesWithOneLine) {
  Fitted();
  ASSERT_EQ(Tool("export --model m.json --controller c.hpp --rate 250").code, 0);
  const Result ok = Tool("sil --controller c.hpp --masses 1,5 --samples 3 --out o --no-figures");
  ASSERT_EQ(ok.code, 0) << ok.err;
  const std::vector<std::string> rows = Split(Slurp(dir_ / "o" / "sil.csv"), '\n');
  ASSERT_GE(rows.size(), 3u);
  EXPECT_EQ(rows[0],
            "mass_kg,continuous_status,sil_status,err_continuous_m,err_sil_m,difference_m,"
            "relative_difference,samples,err_continuous_p50_m,err_continuous_p95_m,"
            "err_continuous_worst_m,err_sil_p50_m,err_sil_p95_m,err_sil_worst_m");
  EXPECT_TRUE(rows[1].starts_with("1,ok,ok,")) << rows[1];
  EXPECT_EQ(Split(Slurp(dir_ / "o" / "sil_series.csv"), '\n')[0],
            "t_s,mass_kg,err_z_continuous_m,err_z_sil_m");
  const std::string report = Slurp(dir_ / "o" / "report.md");
  EXPECT_NE(report.find("-std=c++17 -O2 -fPIC -shared -o sil_controller_0.so sil_controller_0.cpp"),
            std::string::npos)
      << report;

  Spit(dir_ / "bad.hpp", "struct follower_controller_inputs { double force_N[3]; };\nint x = ;\n");
  const Result bad = Tool("sil --controller bad.hpp --masses 1 --out b");
  EXPECT_EQ(bad.code, 2);
  EXPECT_TRUE(bad.err.starts_with("tandemtune: error: --controller: bad.hpp: does not compile ("))
      << bad.err;
  EXPECT_NE(bad.err.find("bad.hpp:2:"), std::string::npos) << bad.err;
  EXPECT_EQ(std::count(bad.err.begin(), bad.err.end(), '\n'), 1) << bad.err;
  EXPECT_FALSE(fs::exists(dir_ / "b"));
  const std::pair<const char*, const char*> cases[] = {
      {"sil --masses 1 --out b",
       "tandemtune: error: sil: give one of --controller FILE or --rates LIST\n"},
      {"sil --rates 250 --out b",
       "tandemtune: error: --rates: needs --model (the schedule to export)\n"},
      {"sil --rates 250,x --model m.json --out b",
       "tandemtune: error: --rates: expected rates in Hz separated by commas (got 'x')\n"},
      {"sil --rates 10 --model m.json --out b",
       "tandemtune: error: --rates: must be above 15.92 Hz, where the law's fastest filter (50 "
       "1/s) stays below the Nyquist frequency, and at most 1e6 (got 10)\n"},
      {"sil --controller c.hpp --set follower.law=force_washout --masses 1 --out b",
       "tandemtune: error: --controller: the header implements follower.law force, the "
       "scenario's is force_washout\n"},
      {"sil --controller c.hpp --max-step 0 --out b",
       "tandemtune: error: --max-step: must be in (0, 0.1] s (got 0)\n"},
  };
  ExpectRefused(cases);
  EXPECT_FALSE(fs::exists(dir_ / "b"));
}

// `export` as one call: what to export and the name checked by field before the model is looked
// at; the files asked for, in their order, named by the schedule; the acceptance summary and a rate
// the law refuses named by their fields.
TEST(ExportJob, ChecksItsFieldsAndReturnsTheFilesAskedForInOrder) {
  const Scenario scenario;
  FitScheduleRequest fit;
  fit.table_file = "t.csv";
  fit.table_text = "mass_kg,pz_opt_rpm_per_N\n1,170\n2,150\n3,135\n4,125\n";
  fit.scenario = &scenario;
  ASSERT_TRUE(ParseFormSpec("poly:1", &fit.form).ok());
  FitScheduleResult fitted = FitSchedule(fit);
  ASSERT_TRUE(fitted.status.ok()) << fitted.status.message();

  ExportJob job;
  job.model = fitted.set;
  job.model_file = "m.json";
  EXPECT_EQ(Spellings{}.Spell(job.Validate().message()),
            "export: give at least one of header, fis, fll, controller");
  job.fll = job.header = job.controller = true;
  job.name = "2x";
  EXPECT_EQ(job.Validate().field(), "name");
  job.name.reset();
  const ExportJobResult r = RunExportJob(job);
  ASSERT_TRUE(r.status.ok()) << r.status.message();
  ASSERT_EQ(r.files.size(), 3u);
  EXPECT_EQ(r.files[0].first, "controller");
  EXPECT_EQ(r.files[1].first, "header");
  EXPECT_EQ(r.files[2].first, "fll");
  ExportOptions options;
  options.name = "pz_schedule";
  EXPECT_EQ(r.files[1].second, ExportCppHeader(fitted.set, options));
  EXPECT_TRUE(r.warnings.empty());

  job.rate_hz = 10.0;
  EXPECT_EQ(RunExportJob(job).status.field(), "rate_hz");
  job.rate_hz = 60.0;  // allowed, but slower than two samples per time constant: a warning
  const ExportJobResult slow = RunExportJob(job);
  ASSERT_TRUE(slow.status.ok());
  ASSERT_EQ(slow.warnings.size(), 1u);
  EXPECT_TRUE(Spellings{}.Spell(slow.warnings[0]).starts_with("rate_hz 60 Hz leaves"));
  job.acceptance_file = "v.json";
  job.acceptance_text = "{}";
  EXPECT_EQ(RunExportJob(job).status.field(), "acceptance");
}

}  // namespace
}  // namespace tandemtune::testing_cli
