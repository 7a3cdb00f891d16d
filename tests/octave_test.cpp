// The exported .fis read and evaluated by Octave's fuzzy-logic-toolkit (readfis, evalfis), against
// the in-memory model (the .fis must be read by Octave as well as by fuzzylite).
#include <cmath>

#include "cli_fixture.hpp"
#include "tandemtune/ts_json.hpp"

namespace {

using namespace tandemtune::testing_cli;

TEST_F(Cli, OctavesFuzzyLogicToolkitEvaluatesTheFisLikeTheModel) {
  const std::string table = std::string(TANDEMTUNE_SOURCE_DIR) + "/data/table2_adaptation.csv";
  ASSERT_EQ(Tool("fit --table '" + table + "' --out m.json").code, 0);
  ASSERT_EQ(Tool("export --model m.json --fis s.fis").code, 0);
  tandemtune::TsModel model;
  ASSERT_EQ(tandemtune::ModelFromJson(Slurp(dir_ / "m.json"), &model), "");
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
      tandemtune::TsModel model;
      ASSERT_EQ(tandemtune::ModelFromJson(Slurp(dir_ / "m.json"), &model), "");
      EXPECT_NEAR(std::stod(out), model.Evaluate(2.5), 1e-9) << out;
    } else {
      EXPECT_NE(out.find("error: evalfis"), std::string::npos) << mass << ": " << out;
    }
  }
}

}  // namespace
