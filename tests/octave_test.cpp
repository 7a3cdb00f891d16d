// The exported .fis read and evaluated by Octave's fuzzy-logic-toolkit (readfis, evalfis), against
// the in-memory model (the .fis must be read by Octave as well as by fuzzylite).
#include <algorithm>
#include <cmath>
#include <complex>
#include <cstdio>
#include <numbers>

#include "cli_fixture.hpp"
#include "tandemtune/fit/model_json.hpp"

namespace {

using namespace tandemtune::testing_cli;

TEST_F(Cli, OctavesFuzzyLogicToolkitEvaluatesTheFisLikeTheModel) {
  const std::string table = std::string(TANDEMTUNE_SOURCE_DIR) + "/data/table2_adaptation.csv";
  ASSERT_EQ(Tool("fit --table '" + table + "' --out m.json").code, 0);
  ASSERT_EQ(Tool("export --model m.json --fis s.fis").code, 0);
  tandemtune::ScheduleModel model;
  ASSERT_EQ(tandemtune::ModelFromJson(Slurp(dir_ / "m.json"), &model).message(), "");
  std::string masses;
  std::vector<double> x;
  for (int i = 0; i < 50; ++i) {
    x.push_back(0.013 + 0.0997 * i);  // inside [0, 5], off the breakpoints
    masses += (i ? "; " : "") + std::to_string(x.back());
  }
  const std::string script = "pkg load fuzzy-logic-toolkit; fis = readfis('s.fis'); y = evalfis([" +
                             masses + "], fis); printf('%.12f\\n', y);";
  Spit(dir_ / "eval.m", script);
  const std::string cmd =
      "cd '" + dir_.string() +
      "' && octave-cli --no-gui --quiet --no-init-file eval.m > octave.txt 2> /dev/null";
  std::system(cmd.c_str());
  const std::vector<std::string> lines = Split(Slurp(dir_ / "octave.txt"), '\n');
  ASSERT_GE(lines.size(), x.size()) << "Octave printed: " << Slurp(dir_ / "octave.txt");
  double worst = 0.0;
  for (std::size_t i = 0; i < x.size(); ++i) {
    const double y = std::stod(lines[i]);
    worst = std::max(worst, std::abs(y - model.Evaluate(x[i])));
  }
  EXPECT_LT(worst, 1e-9);
  std::printf("Octave evalfis vs model: worst |difference| %.3e rpm/N\n", worst);
}

// Outside its Range Octave's evalfis refuses the input instead of clamping it: the behaviour
// docs/fit.md documents for the .fis (the header and the .fll clamp; export_test checks those).
TEST_F(Cli, OctaveRefusesAMassOutsideTheFisRangeAsDocumented) {
  const std::string table = std::string(TANDEMTUNE_SOURCE_DIR) + "/data/table2_adaptation.csv";
  ASSERT_EQ(Tool("fit --table '" + table + "' --out m.json").code, 0);
  ASSERT_EQ(Tool("export --model m.json --fis s.fis").code, 0);
  for (const char* mass : {"-0.5", "2.5", "6"}) {
    Spit(dir_ / "check_range.m",
         std::string("pkg load fuzzy-logic-toolkit; fis = readfis('s.fis'); y = "
                     "evalfis([") +
             mass + "], fis); printf('%.12f\\n', y);");
    const std::string cmd =
        "cd '" + dir_.string() +
        "' && octave-cli --no-gui --quiet --no-init-file check_range.m > octave.txt "
        "2>&1";
    std::system(cmd.c_str());
    const std::string out = Slurp(dir_ / "octave.txt");
    if (std::string(mass) == "2.5") {
      tandemtune::ScheduleModel model;
      ASSERT_EQ(tandemtune::ModelFromJson(Slurp(dir_ / "m.json"), &model).message(), "");
      EXPECT_NEAR(std::stod(out), model.Evaluate(2.5), 1e-9) << out;
    } else {
      EXPECT_NE(out.find("error: evalfis"), std::string::npos) << mass << ": " << out;
    }
  }
}

// A model of two gains (a two-gain table fitted by fit, one TS model per gain) and a lookup table:
// Octave evaluates the .fis of several outputs, whose rules act on one output each, like the
// model.
TEST_F(Cli, OctaveEvaluatesATwoOutputFisLikeTheModel) {
  ASSERT_EQ(Tool("table --masses 0:1:5 --gain follower.p_z=60:30:210 --gain follower.d_z=0:1:3 "
                 "--out two.csv")
                .code,
            0);
  for (const std::string form : {"ts", "lut:3"}) {
    SCOPED_TRACE(form);
    ASSERT_EQ(
        Tool("fit --table two.csv --keep-at-bound --rules 2 --form " + form + " --out m.json").code,
        0);
    ASSERT_EQ(Tool("export --model m.json --fis s.fis").code, 0);
    tandemtune::ScheduleSet set;
    ASSERT_EQ(tandemtune::SetFromJson(Slurp(dir_ / "m.json"), &set).message(), "");
    ASSERT_EQ(set.gains.size(), 2u);
    EXPECT_EQ(set.gains[1].output_key, "follower.d_z");
    std::string masses;
    std::vector<double> x;
    for (int i = 0; i < 40; ++i) {
      x.push_back(0.013 + 0.1237 * i);
      masses += (i ? "; " : "") + std::to_string(x.back());
    }
    Spit(dir_ / "eval.m", "pkg load fuzzy-logic-toolkit; fis = readfis('s.fis'); y = evalfis([" +
                              masses + "], fis); printf('%.12f %.12f\\n', y');");
    const std::string cmd =
        "cd '" + dir_.string() +
        "' && octave-cli --no-gui --quiet --no-init-file eval.m > octave.txt 2> /dev/null";
    std::system(cmd.c_str());
    const std::vector<std::string> lines = Split(Slurp(dir_ / "octave.txt"), '\n');
    ASSERT_GE(lines.size(), x.size()) << "Octave printed: " << Slurp(dir_ / "octave.txt");
    double worst = 0.0;
    for (std::size_t i = 0; i < x.size(); ++i) {
      double pz = 0.0, dz = 0.0;
      ASSERT_EQ(std::sscanf(lines[i].c_str(), "%lf %lf", &pz, &dz), 2) << lines[i];
      worst = std::max(worst, std::abs(pz - set.gains[0].Evaluate(x[i])));
      worst = std::max(worst, std::abs(dz - set.gains[1].Evaluate(x[i])));
    }
    EXPECT_LT(worst, 1e-9);
    std::printf("Octave evalfis vs model, two outputs (%s): worst |difference| %.3e\n",
                form.c_str(), worst);
  }
}

}  // namespace

namespace {

std::size_t Column(const std::vector<std::string>& header, const std::string& name) {
  const std::size_t at = ColumnIndex(header, name);
  EXPECT_NE(at, header.size()) << name;
  return at;
}

void ExpectRelative(double ours, double octave, double tolerance, const std::string& what) {
  EXPECT_LE(std::abs(ours - octave), tolerance * std::abs(octave))
      << what << ": ours " << ours << ", Octave's " << octave;
}

}  // namespace

// The margins of `analyze --margins` and the broken loop's response of `analyze --bode open:LOOP`
// against Octave's control package, from the loops `--linear-out` wrote: Octave breaks the loop
// itself from A, B, C, D, takes freqresp() of it, reduces it (minreal) and takes margin() and
// norm(S, inf). Six points: the paper coupling's x loop (whose gain margin is finite) and the
// physical coupling's vertical loop, at 1, 2.5 and 5 kg.
TEST_F(Cli, OctavesControlPackageGivesTheSameMarginsAndFrequencyResponses) {
  struct Case {
    const char* name;
    const char* sets;
    const char* loop;
    int octave_break;  // breaks(k) in the script
    bool peaks;        // S without a pole on the imaginary axis, so that Octave's norm is finite
  };
  const Case cases[] = {
      {"paper", "", "follower_x", 2, true},
      {"physical",
       "--set simulation.coupling=physical --set follower.law=far_end --set grip.kind=pin ",
       "follower_z", 1, false},
  };
  int points = 0;
  double worst_margin = 0.0, worst_response = 0.0;
  for (const Case& c : cases) {
    SCOPED_TRACE(c.name);
    const std::string base = std::string("analyze ") + c.sets + "--masses 1,2.5,5 --pz 140 ";
    ASSERT_EQ(Tool(base + "--margins " + c.loop + " --out m.csv --linear-out loops.m").code, 0);
    ASSERT_EQ(Tool(base + "--bode open:" + c.loop +
                   " --frequencies 0.05:50:25 --bode-out b.csv --out a.csv")
                  .code,
              0);
    const std::string script =
        std::string("source('loops.m');\n") + "b = breaks(" + std::to_string(c.octave_break) +
        "); i = b.input; j = b.output;\n"
        "w = logspace(log10(0.05), log10(50), 25);\n"
        "for k = 1:numel(loops)\n"
        "  P = loops{k};\n"
        "  Lfull = -ss(P.A - P.B(:, i) * P.C(j, :), P.B(:, i), P.C(j, :), 0);\n"
        "  L = minreal(Lfull, 1e-9);\n"
        "  [gm, pm, wgm, wpm] = margin(L);\n"
        "  ms = norm(feedback(1, L), inf, 1e-12); mt = norm(feedback(L, 1), inf, 1e-12);\n"
        "  printf('margins %.17g %.17g %.17g %.17g %.17g %.17g\\n', gm, wgm, pm, wpm, ms, mt);\n"
        "  H = squeeze(freqresp(Lfull, w));\n"
        "  printf('response %.17g %.17g\\n', [real(H(:)) imag(H(:))]');\n"
        "end\n";
    Spit(dir_ / "check.m", script);
    const std::string cmd = "cd '" + dir_.string() +
                            "' && octave-cli --no-gui --quiet --no-init-file check.m > octave.txt "
                            "2> octave.err";
    ASSERT_EQ(std::system(cmd.c_str()), 0) << Slurp(dir_ / "octave.err");
    std::vector<std::vector<double>> margins;
    std::vector<std::complex<double>> responses;
    for (const std::string& line : Split(Slurp(dir_ / "octave.txt"), '\n')) {
      const std::vector<std::string> f = Split(line, ' ');
      if (f.size() == 7 && f[0] == "margins") {
        margins.push_back({});
        for (std::size_t k = 1; k < 7; ++k) margins.back().push_back(std::stod(f[k]));
      } else if (f.size() == 3 && f[0] == "response") {
        responses.emplace_back(std::stod(f[1]), std::stod(f[2]));
      }
    }
    const auto rows = CsvRows(Slurp(dir_ / "m.csv"));
    ASSERT_EQ(margins.size(), 3u) << Slurp(dir_ / "octave.txt");
    ASSERT_EQ(rows.size(), 4u);
    const auto& h = rows[0];
    for (std::size_t k = 0; k < 3; ++k) {
      const auto& r = rows[k + 1];
      const auto at = [&](const char* name) { return std::stod(r[Column(h, name)]); };
      const std::vector<double>& o = margins[k];
      // Octave's margin() reports the upward gain margin where there is one (-1 < Re L < 0).
      const std::pair<double, double> pairs[] = {{at("gm_up"), o[0]},
                                                 {at("w_gm_up_rad_s"), o[1]},
                                                 {at("pm_deg"), o[2]},
                                                 {at("w_pm_rad_s"), o[3]}};
      for (const auto& [ours, theirs] : pairs) {
        ExpectRelative(ours, theirs, 1e-6, std::string(c.name) + " row " + r[0]);
        worst_margin = std::max(worst_margin, std::abs(ours - theirs) / std::abs(theirs));
      }
      // The delay margin is the phase margin over its crossover.
      EXPECT_NEAR(at("delay_margin_s"), at("pm_deg") * std::numbers::pi / 180.0 / at("w_pm_rad_s"),
                  1e-12);
      if (c.peaks) {
        ExpectRelative(at("ms"), o[4], 1e-6, "Ms");
        ExpectRelative(at("mt"), o[5], 1e-6, "Mt");
      }
      ++points;
    }
    const auto bode = CsvRows(Slurp(dir_ / "b.csv"));
    ASSERT_EQ(bode.size(), 1u + 3u * 25u);
    ASSERT_EQ(responses.size(), 3u * 25u);
    const std::size_t mag = Column(bode[0], "magnitude"), phase = Column(bode[0], "phase_deg");
    for (std::size_t k = 0; k < responses.size(); ++k) {
      const double m = std::stod(bode[k + 1][mag]), p = std::stod(bode[k + 1][phase]);
      const std::complex<double> ours = std::polar(m, p * std::numbers::pi / 180.0);
      const double e = std::abs(ours - responses[k]) / std::abs(responses[k]);
      EXPECT_LE(e, 1e-6) << c.name << " response " << k;
      worst_response = std::max(worst_response, e);
    }
  }
  EXPECT_EQ(points, 6);
  std::printf(
      "Octave margin/norm vs analyze: worst relative difference %.2e on %d points; "
      "freqresp vs --bode open: %.2e\n",
      worst_margin, points, worst_response);
}
