// The exported .fis read and evaluated by Octave's fuzzy-logic-toolkit (readfis, evalfis), against
// the in-memory model (the .fis must be read by Octave as well as by fuzzylite).
#include <cmath>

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
