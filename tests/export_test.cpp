// The exporters of the TS gain schedule (docs/fit.md), checked against the model itself, the
// generated header compiled as strict C++11 and run, and the real fuzzylite command-line tool
// reading the .fis and .fll files.
#include <fmt/format.h>
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <limits>
#include <regex>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

#include "tandemtune/core/text.hpp"
#include "tandemtune/fit/exporters.hpp"
#include "tandemtune/fit/model_json.hpp"
#include "tandemtune/fit/schedule_model.hpp"

namespace {

namespace fs = std::filesystem;
using tandemtune::ExportCppHeader;
using tandemtune::ExportFis;
using tandemtune::ExportFll;
using tandemtune::ExportOptions;
using tandemtune::MembershipFunction;
using tandemtune::ScheduleModel;
using tandemtune::TsRule;
using Shape = MembershipFunction::Shape;

constexpr double kInf = std::numeric_limits<double>::infinity();

std::string Slurp(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

void Spit(const fs::path& path, const std::string& text) {
  std::ofstream(path, std::ios::binary) << text;
}

std::vector<std::string> Lines(const std::string& text) {
  std::vector<std::string> lines;
  std::istringstream s(text);
  for (std::string line; std::getline(s, line);) lines.push_back(line);
  return lines;
}

std::vector<std::string> Split(const std::string& line, char sep) {
  std::vector<std::string> parts;
  std::stringstream s(line);
  for (std::string p; std::getline(s, p, sep);) parts.push_back(p);
  return parts;
}

// Runs a shell command; its exit code, or -1 when it did not exit normally.
int Shell(const std::string& command) {
  const int status = std::system(command.c_str());
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

// One "%.17g" number a line, as the header driver and fuzzylite read them.
std::string NumberLines(const std::vector<double>& values) {
  std::string text;
  for (const double v : values) text += fmt::format("{:.17g}\n", v);
  return text;
}

// The article's six published rules (data/ts_rules_published.csv) on the uniform partition of
// [0, 5] kg: centres 0 … 5, half-width 1, shoulders at both ends.
ScheduleModel PublishedModel() {
  ScheduleModel model;
  model.domain_min = 0.0;
  model.domain_max = 5.0;
  std::ifstream csv(fs::path(TANDEMTUNE_SOURCE_DIR) / "data" / "ts_rules_published.csv");
  std::string line;
  std::getline(csv, line);
  EXPECT_EQ(line, "rule,label,slope_rpm_per_N_per_kg,intercept_rpm_per_N");
  while (std::getline(csv, line)) {
    if (line.empty()) continue;
    const std::vector<std::string> cells = Split(line, ',');
    EXPECT_EQ(cells.size(), 4u) << line;
    if (cells.size() != 4) continue;
    const double centre = static_cast<double>(model.rules.size());
    TsRule rule;
    rule.label = cells[1];
    rule.premise = {Shape::kTriangle, centre - 1.0, centre, centre + 1.0};
    rule.slope = std::stod(cells[2]);
    rule.intercept = std::stod(cells[3]);
    model.rules.push_back(rule);
  }
  EXPECT_EQ(model.rules.size(), 6u);
  if (model.rules.size() >= 2) {
    MembershipFunction& left = model.rules.front().premise;
    left = {Shape::kLeftShoulder, left.b, left.b, left.c};
    MembershipFunction& right = model.rules.back().premise;
    right = {Shape::kRightShoulder, right.a, right.b, right.b};
  }
  model.fit.points = 21;
  model.fit.rmse = 0.337;
  model.fit.membership = "partition";
  model.provenance.table_file = "data/ts_rules_published.csv (the article's published rules)";
  return model;
}

// Four rules on [0.5, 4.5] kg with uneven triangles that overlap but are no partition of unity
// (feet not at the neighbours' centres), so that one to three rules fire and the weights do not
// sum to one; the raised middle rule gives the schedule a maximum between two breakpoints.
ScheduleModel HandMadeModel() {
  ScheduleModel model;
  model.domain_min = 0.5;
  model.domain_max = 4.5;
  model.rules = {
      {"Light", {Shape::kLeftShoulder, 0.5, 0.5, 2.3}, -12.5, 212.25},
      {"Mid_1", {Shape::kTriangle, 0.9, 1.7, 3.6}, -20.75, 260.125},
      {"Mid_2", {Shape::kTriangle, 2.2, 3.1, 4.1}, -15.3, 160.8},
      {"Heavy", {Shape::kRightShoulder, 3.3, 4.5, 4.5}, -8.875, 137.0},
  };
  model.fit.points = 17;
  model.fit.rmse = 0.25;
  model.fit.loo_rmse = 0.5;
  model.fit.max_abs_error = 0.75;
  model.fit.membership = "free";
  model.provenance.table_file = "hand-made test model";
  return model;
}

struct NamedModel {
  std::string name;
  ScheduleModel model;
};

std::vector<NamedModel> TestModels() {
  return {{"published", PublishedModel()}, {"hand_made", HandMadeModel()}};
}

// n masses evenly across the domain, both ends included.
std::vector<double> AcrossTheDomain(const ScheduleModel& m, int n) {
  std::vector<double> masses;
  for (int i = 0; i < n; ++i) {
    masses.push_back(m.domain_min + (m.domain_max - m.domain_min) * i / (n - 1));
  }
  return masses;
}

// n masses strictly inside the domain.
std::vector<double> InsideTheDomain(const ScheduleModel& m, int n) {
  std::vector<double> masses;
  for (int i = 1; i <= n; ++i) {
    masses.push_back(m.domain_min + (m.domain_max - m.domain_min) * i / (n + 1));
  }
  return masses;
}

// Reads one number a line; fails the test on anything else.
void ReadNumbers(const fs::path& path, std::vector<double>* values) {
  ASSERT_TRUE(fs::exists(path)) << path;
  values->clear();
  for (const std::string& line : Lines(Slurp(path))) {
    char* end = nullptr;
    values->push_back(std::strtod(line.c_str(), &end));
    ASSERT_EQ(*end, '\0') << "not a number: '" << line << "' in " << path;
  }
}

class TempDirTest : public ::testing::Test {
 protected:
  void SetUp() override {
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    dir_ = fs::temp_directory_path() / fmt::format("tandemtune_export_{}_{}_{}", ::getpid(),
                                                   info->test_suite_name(), info->name());
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }

  // Writes the model's header with a driver (two translation units, so a missing `inline` fails
  // to link) into `sub`, compiles it with exactly the flags docs/fit.md names (and `extra`) and
  // asserts it compiled. The driver prints the schedule at each mass of a file, in the header's
  // precision (a float header's outputs widened to double).
  void CompileHeader(const ScheduleModel& model, const std::string& sub,
                     const ExportOptions& options = {}, const std::string& extra = "") {
    const fs::path dir = dir_ / sub;
    fs::create_directories(dir);
    Spit(dir / "schedule.hpp", ExportCppHeader(model, options));
    const std::string real = options.single_precision ? "float" : "double";
    const std::string f = "tandemtune::generated::" + options.name;
    Spit(dir / "driver.cpp",
         "#include <cstdio>\n"
         "#include <cstdlib>\n"
         "#include \"schedule.hpp\"\n"
         "#include \"schedule.hpp\"  // the include guard makes a second inclusion harmless\n" +
             real + " FromOtherUnit(" + real +
             " mass);\n"
             "static_assert(noexcept(" +
             f +
             "(1)), \"the schedule is noexcept\");\n"
             "int main(int argc, char** argv) {\n"
             "  if (argc != 3) return 2;\n"
             "  std::FILE* in = std::fopen(argv[1], \"r\");\n"
             "  std::FILE* out = std::fopen(argv[2], \"w\");\n"
             "  if (in == nullptr || out == nullptr) return 2;\n"
             "  char line[128];\n"
             "  while (std::fgets(line, sizeof line, in) != nullptr) {\n"
             "    const " +
             real + " mass = static_cast<" + real +
             ">(std::strtod(line, nullptr));\n"
             "    const " +
             real + " pz = " + f +
             "(mass);\n"
             "    const " +
             real +
             " other = FromOtherUnit(mass);\n"
             "    if (!(pz == other) && !(pz != pz && other != other)) return 3;\n"
             "    std::fprintf(out, \"%.17g\\n\", static_cast<double>(pz));\n"
             "  }\n"
             "  std::fclose(in);\n"
             "  return std::fclose(out) == 0 ? 0 : 4;\n"
             "}\n");
    Spit(dir / "other.cpp", "#include \"schedule.hpp\"\n" + real + " FromOtherUnit(" + real +
                                " mass);\n" + real + " FromOtherUnit(" + real + " mass) { return " +
                                f + "(mass); }\n");
    const int code = Shell(fmt::format(
        "cd '{}' && '{}' -std=c++11 -Wall -Wextra -Werror -pedantic -fno-exceptions {} driver.cpp "
        "other.cpp -o driver > compile.log 2>&1",
        dir.string(), TANDEMTUNE_CXX_COMPILER, extra));
    ASSERT_EQ(code, 0) << Slurp(dir / "compile.log") << "\n--- header ---\n"
                       << ExportCppHeader(model, options);
    EXPECT_EQ(Slurp(dir / "compile.log"), "");  // not even a note
  }

  // pz_opt at each mass, from the driver CompileHeader built in `sub`.
  void RunHeader(const std::string& sub, const std::vector<double>& masses,
                 std::vector<double>* pz) {
    const fs::path dir = dir_ / sub;
    Spit(dir / "masses.txt", NumberLines(masses));
    ASSERT_EQ(Shell(fmt::format("cd '{}' && ./driver masses.txt pz.txt", dir.string())), 0);
    ASSERT_NO_FATAL_FAILURE(ReadNumbers(dir / "pz.txt", pz));
    ASSERT_EQ(pz->size(), masses.size());
  }

  // fuzzylite's output at each mass for `engine` in format `format` ("fis" or "fll"). fuzzylite
  // exits 0 even when it cannot parse the engine, so the output itself is checked: one line per
  // input, each the input (12 decimals) and a finite output.
  void RunFuzzylite(const std::string& engine, const std::string& format,
                    const std::vector<double>& masses, std::vector<double>* outputs) {
    const fs::path dir = dir_ / ("fuzzylite_" + format);
    fs::remove_all(dir);
    fs::create_directories(dir);
    Spit(dir / ("m." + format), engine);
    Spit(dir / "in.txt", NumberLines(masses));
    const std::string binary =
        Shell("command -v fuzzylite > /dev/null 2>&1") == 0 ? "fuzzylite" : "/usr/bin/fuzzylite";
    const int code = Shell(fmt::format(
        "cd '{}' && {} -i m.{} -if {} -of fld -d in.txt -o out.fld -dheader false -dinputs true "
        "-decimals 12 > stdout.txt 2> stderr.txt < /dev/null",
        dir.string(), binary, format, format));
    const std::string log = Slurp(dir / "stdout.txt") + Slurp(dir / "stderr.txt");
    EXPECT_EQ(code, 0) << log;
    ASSERT_TRUE(fs::exists(dir / "out.fld")) << "fuzzylite wrote no output:\n" << log;
    const std::vector<std::string> lines = Lines(Slurp(dir / "out.fld"));
    ASSERT_EQ(lines.size(), masses.size()) << "fuzzylite's output is incomplete:\n" << log;
    outputs->clear();
    for (std::size_t i = 0; i < lines.size(); ++i) {
      std::istringstream row(lines[i]);
      std::vector<std::string> cells;
      for (std::string cell; row >> cell;) cells.push_back(cell);
      ASSERT_EQ(cells.size(), 2u) << "line " << i + 1 << ": '" << lines[i] << "'";
      char* end = nullptr;
      const double input = std::strtod(cells[0].c_str(), &end);
      ASSERT_EQ(*end, '\0') << lines[i];
      const double output = std::strtod(cells[1].c_str(), &end);
      ASSERT_EQ(*end, '\0') << lines[i];
      ASSERT_TRUE(std::isfinite(input) && std::isfinite(output))
          << "line " << i + 1 << ": " << lines[i];
      EXPECT_NEAR(input, masses[i], 1e-12) << "line " << i + 1;  // the rows are in input order
      outputs->push_back(output);
    }
  }

  // fuzzylite reading `format` agrees with the compiled header within 1e-9 rpm/N at ~200 masses
  // inside each test model's domain; returns the worst difference.
  void ExpectFuzzyliteAgreesWithTheHeader(const std::string& format) {
    double worst = 0.0;
    for (const NamedModel& nm : TestModels()) {
      SCOPED_TRACE(nm.name);
      const std::vector<double> masses = InsideTheDomain(nm.model, 200);
      // fuzzylite 6.0 fires a rule only when its degree exceeds 1e-6, so within ~1e-6 kg of a
      // membership function's foot it leaves out a rule the model keeps (an error up to ~1e-4
      // rpm/N). The masses keep away from every breakpoint.
      for (const TsRule& r : nm.model.rules) {
        for (const double v : {r.premise.a, r.premise.b, r.premise.c}) {
          for (const double x : masses) ASSERT_GT(std::abs(x - v), 1e-4) << x << " near " << v;
        }
      }
      std::vector<double> header, fuzzy;
      ASSERT_NO_FATAL_FAILURE(CompileHeader(nm.model, nm.name));
      ASSERT_NO_FATAL_FAILURE(RunHeader(nm.name, masses, &header));
      const std::string engine = format == "fis" ? ExportFis(nm.model) : ExportFll(nm.model);
      ASSERT_NO_FATAL_FAILURE(RunFuzzylite(engine, format, masses, &fuzzy));
      for (std::size_t i = 0; i < masses.size(); ++i) {
        EXPECT_NEAR(fuzzy[i], header[i], 1e-9) << "mP = " << masses[i];
        worst = std::max(worst, std::abs(fuzzy[i] - header[i]));
      }
    }
    RecordProperty("worst_fuzzylite_vs_header", fmt::format("{:.3g}", worst));
    std::printf("worst |fuzzylite (%s) - header| = %.3g rpm/N\n", format.c_str(), worst);
  }

  fs::path dir_;
};

class CppHeader : public TempDirTest {};
class Fuzzylite : public TempDirTest {};

// The lines of one section ("[System]", "[Input1]", …) of a .fis text, without the header line.
std::vector<std::string> FisSection(const std::string& fis, const std::string& section) {
  std::vector<std::string> lines;
  bool inside = false;
  for (const std::string& line : Lines(fis)) {
    if (!line.empty() && line[0] == '[') {
      inside = line == section;
      continue;
    }
    if (inside && !line.empty()) lines.push_back(line);
  }
  return lines;
}

// The two numbers of "Range=[lo hi]" or "  range: lo hi".
std::pair<double, double> ParseRange(std::string text) {
  for (char& c : text) {
    if (c == '[' || c == ']') c = ' ';
  }
  std::istringstream s(text);
  double lo = std::nan(""), hi = std::nan("");
  s >> lo >> hi;
  return {lo, hi};
}

TEST(ExportModels, ThePublishedAndTheHandMadeModelPassTheModelCheck) {
  for (const NamedModel& nm : TestModels()) {
    EXPECT_EQ(nm.model.Check().message(), "") << nm.name;
  }
  // The hand-made model is no partition of unity: its weights sum to more than one at 1.7 kg and
  // to less than one at 2.25 kg, where three rules fire.
  const ScheduleModel m = HandMadeModel();
  const auto total = [&m](double x) {
    double sum = 0.0;
    for (const TsRule& r : m.rules) sum += r.premise.Degree(x);
    return sum;
  };
  EXPECT_GT(total(1.7), 1.2);
  EXPECT_LT(total(2.25), 0.9);
  EXPECT_EQ(std::count_if(m.rules.begin(), m.rules.end(),
                          [](const TsRule& r) { return r.premise.Degree(2.25) > 0.0; }),
            3);
}

TEST_F(CppHeader, CompiledAsStrictCpp11ItMatchesEvaluateAcrossTheDomain) {
  double worst = 0.0;
  for (const NamedModel& nm : TestModels()) {
    SCOPED_TRACE(nm.name);
    const std::vector<double> masses = AcrossTheDomain(nm.model, 1000);
    std::vector<double> pz;
    ASSERT_NO_FATAL_FAILURE(CompileHeader(nm.model, nm.name));
    ASSERT_NO_FATAL_FAILURE(RunHeader(nm.name, masses, &pz));
    for (std::size_t i = 0; i < masses.size(); ++i) {
      const double expected = nm.model.Evaluate(masses[i]);
      EXPECT_NEAR(pz[i], expected, 1e-12) << "mP = " << masses[i];
      worst = std::max(worst, std::abs(pz[i] - expected));
    }
  }
  RecordProperty("worst_header_vs_model", fmt::format("{:.3g}", worst));
  std::printf("worst |header - Evaluate| over the domain = %.3g rpm/N\n", worst);
}

TEST_F(CppHeader, ClampsMassesOutsideTheDomainAndReturnsTheDocumentedValueForNan) {
  for (const NamedModel& nm : TestModels()) {
    SCOPED_TRACE(nm.name);
    const ScheduleModel& m = nm.model;
    const std::vector<double> below = {m.domain_min - 1e-9, m.domain_min - 0.25, -3.0, -1e300,
                                       -kInf};
    const std::vector<double> above = {m.domain_max + 1e-9, m.domain_max + 0.25, 1e300, kInf};
    std::vector<double> masses = {m.domain_min, m.domain_max, std::nan("")};
    masses.insert(masses.end(), below.begin(), below.end());
    masses.insert(masses.end(), above.begin(), above.end());
    std::vector<double> pz;
    ASSERT_NO_FATAL_FAILURE(CompileHeader(m, nm.name));
    ASSERT_NO_FATAL_FAILURE(RunHeader(nm.name, masses, &pz));
    const double at_min = pz[0], at_max = pz[1];
    EXPECT_NEAR(at_min, m.Evaluate(m.domain_min), 1e-12);
    EXPECT_NEAR(at_max, m.Evaluate(m.domain_max), 1e-12);
    EXPECT_NE(at_min, at_max);
    EXPECT_EQ(pz[2], m.NanOutput());  // printed with 17 digits: exact
    for (std::size_t i = 0; i < below.size(); ++i) {
      EXPECT_EQ(pz[3 + i], at_min) << "mP = " << below[i];
    }
    for (std::size_t i = 0; i < above.size(); ++i) {
      EXPECT_EQ(pz[3 + below.size() + i], at_max) << "mP = " << above[i];
    }
  }
}

// Two schedules in one program: each header's name sets its function, its namespace and its include
// guard, so both include and link together.
TEST_F(CppHeader, TwoSchedulesWithDifferentNamesIncludeAndLinkInOneProgram) {
  const ScheduleModel a = PublishedModel(), b = HandMadeModel();
  ExportOptions dz;
  dz.name = "dz_schedule";
  Spit(dir_ / "pz.hpp", ExportCppHeader(a));
  Spit(dir_ / "dz.hpp", ExportCppHeader(b, dz));
  Spit(dir_ / "both.cpp",
       "#include <cstdio>\n#include \"pz.hpp\"\n#include \"dz.hpp\"\n"
       "double Other();\n"
       "int main() {\n"
       "  std::printf(\"%.17g %.17g %.17g\\n\", tandemtune::generated::pz_schedule(2.0),\n"
       "              tandemtune::generated::dz_schedule(2.0), Other());\n"
       "  return 0;\n}\n");
  Spit(dir_ / "other.cpp",
       "#include \"dz.hpp\"\n#include \"pz.hpp\"\n"
       "double Other();\n"
       "double Other() { return tandemtune::generated::pz_schedule(3.0); }\n");
  ASSERT_EQ(Shell(fmt::format("cd '{}' && '{}' -std=c++11 -Wall -Wextra -Werror -pedantic "
                              "-fno-exceptions both.cpp other.cpp -o both > log.txt 2>&1 && "
                              "./both > out.txt",
                              dir_.string(), TANDEMTUNE_CXX_COMPILER)),
            0)
      << Slurp(dir_ / "log.txt");
  std::istringstream out(Slurp(dir_ / "out.txt"));
  double pz = 0, d = 0, other = 0;
  out >> pz >> d >> other;
  EXPECT_EQ(pz, a.Evaluate(2.0));
  EXPECT_EQ(d, b.Evaluate(2.0));
  EXPECT_EQ(other, a.Evaluate(3.0));
  EXPECT_NE(ExportCppHeader(b, dz).find("#ifndef TANDEMTUNE_GENERATED_DZ_SCHEDULE_HPP_"),
            std::string::npos);
  EXPECT_NE(ExportFll(b, dz).find("Engine: dz_schedule\n"), std::string::npos);
  EXPECT_NE(ExportFis(b, dz).find("Name='dz_schedule'\n"), std::string::npos);
}

// -ffast-math lets the compiler assume there is no NaN, so an `x != x` test disappears; the
// header tests the bits, so a NaN mass still gets the documented value.
TEST_F(CppHeader, TheNanAnswerSurvivesFastMath) {
  const ScheduleModel m = PublishedModel();
  ASSERT_NO_FATAL_FAILURE(CompileHeader(m, "fast", {}, "-O2 -ffast-math"));
  std::vector<double> pz;
  ASSERT_NO_FATAL_FAILURE(RunHeader("fast", {std::nan(""), 2.5, -1.0}, &pz));
  EXPECT_EQ(pz[0], m.NanOutput());
  EXPECT_NEAR(pz[1], m.Evaluate(2.5), 1e-9);
  EXPECT_EQ(pz[2], m.Evaluate(m.domain_min));
}

// The single-precision variant, for flight computers without doubles: float arithmetic
// throughout, within float rounding of the model, the same clamping and NaN answer.
TEST_F(CppHeader, TheFloatVariantFollowsTheModelWithinFloatRounding) {
  ExportOptions single;
  single.single_precision = true;
  for (const NamedModel& nm : TestModels()) {
    SCOPED_TRACE(nm.name);
    const std::string header = ExportCppHeader(nm.model, single);
    EXPECT_NE(header.find("inline float pz_schedule(float payload_mass_kg) noexcept {"),
              std::string::npos);
    for (const std::string& line : Lines(header)) {
      if (!line.starts_with("//")) {
        EXPECT_EQ(line.find("double"), std::string::npos) << line;
      }
    }
    ASSERT_NO_FATAL_FAILURE(CompileHeader(nm.model, nm.name + "_float", single));
    std::vector<double> masses = AcrossTheDomain(nm.model, 400);
    masses.push_back(nm.model.domain_max + 3.0);
    masses.push_back(std::nan(""));
    std::vector<double> pz;
    ASSERT_NO_FATAL_FAILURE(RunHeader(nm.name + "_float", masses, &pz));
    for (std::size_t i = 0; i < masses.size(); ++i) {
      const double expected = nm.model.Evaluate(masses[i]);
      EXPECT_NEAR(pz[i], expected, 2e-6 * std::abs(expected)) << "mP = " << masses[i];
    }
  }
}

// Out of the domain the header and the .fll clamp alike (fuzzylite locks the input range); the
// .fis agrees inside the domain, and its readers' behaviour outside is documented (docs/fit.md).
TEST_F(Fuzzylite, BelowInsideAndAboveTheDomainTheHeaderAndTheFllAgree) {
  const ScheduleModel m = HandMadeModel();
  const std::vector<double> masses = {m.domain_min - 2.0, m.domain_min - 0.1, 1.23, 2.71,
                                      m.domain_max + 0.1, m.domain_max + 5.0};
  std::vector<double> header, fll, fis;
  ASSERT_NO_FATAL_FAILURE(CompileHeader(m, "clamp"));
  ASSERT_NO_FATAL_FAILURE(RunHeader("clamp", masses, &header));
  ASSERT_NO_FATAL_FAILURE(RunFuzzylite(ExportFll(m), "fll", masses, &fll));
  for (std::size_t i = 0; i < masses.size(); ++i) {
    const double clamped = std::min(std::max(masses[i], m.domain_min), m.domain_max);
    EXPECT_NEAR(header[i], m.Evaluate(clamped), 1e-12) << masses[i];
    EXPECT_NEAR(fll[i], header[i], 1e-9) << masses[i];
  }
  ASSERT_NO_FATAL_FAILURE(RunFuzzylite(ExportFis(m), "fis", {1.23, 2.71}, &fis));
  EXPECT_NEAR(fis[0], header[2], 1e-9);
  EXPECT_NEAR(fis[1], header[3], 1e-9);
  EXPECT_NE(ExportFll(m).find("  lock-range: true\n"), std::string::npos);
  EXPECT_NE(ExportFis(m).find("% Clamp the input to the Range of [Input1] before evaluating"),
            std::string::npos);
}

TEST(ExportOptionsCheck, RefusesNamesThatAreNoIdentifierOrAreReserved) {
  ExportOptions o;
  const tandemtune::Spellings bare = {};  // the fields as the library names them
  EXPECT_EQ(o.Validate().message(), "");
  o.name = "2fast";
  EXPECT_EQ(bare.Spell(o.Validate().message()),
            "name: must be a C identifier of at most 64 characters (got '2fast')");
  o.name = "_Hidden";
  EXPECT_EQ(bare.Spell(o.Validate().message()),
            "name: names with a leading '_' or a '__' are reserved in C++ (got '_Hidden')");
  o.name = "namespace";
  EXPECT_EQ(bare.Spell(o.Validate().message()),
            "name: 'namespace' is a C++ keyword or a namespace it uses");
  o.name = "a-b";
  EXPECT_NE(o.Validate().message(), "");
}

TEST(CppHeaderText, DocumentsDomainUnitNanValueRulesFitAndSource) {
  const ScheduleModel m = HandMadeModel();
  const std::string h = ExportCppHeader(m);
  const auto has = [&h](const std::string& s) {
    EXPECT_NE(h.find(s), std::string::npos) << "missing: " << s << "\n" << h;
  };
  has("Takagi-Sugeno");
  has("Input:  payload.mass [kg], domain [0.5, 4.5]");
  has("clamped");
  has("Output: follower.p_z [rpm/N]");
  has(fmt::format("a NaN input returns {:.17g} [rpm/N]", m.NanOutput()));
  has("survives -ffast-math");
  has("Rules:  4,");
  has("RMSE 0.25 [rpm/N], leave-one-out RMSE 0.5, max |error| 0.75");
  has("over 17 points; membership functions: free.");
  has("Provenance: fitted by tandemtune (not recorded) to the table hand-made test model");
  has("#ifndef TANDEMTUNE_GENERATED_PZ_SCHEDULE_HPP_");
  has("namespace tandemtune {\nnamespace generated {\nnamespace pz_schedule_detail {\n");
  has("inline double pz_schedule(double payload_mass_kg) noexcept {");
  has("constexpr double kRule2Slope = -20.75;");
  // Self-contained: the only includes are two standard headers.
  std::size_t includes = 0;
  for (std::size_t at = h.find("#include"); at != std::string::npos;
       at = h.find("#include", at + 1)) {
    ++includes;
  }
  EXPECT_EQ(includes, 2u);
  has("#include <cstdint>\n#include <cstring>\n");
  EXPECT_EQ(h.find("new "), std::string::npos);
  EXPECT_EQ(h.find("throw"), std::string::npos);
  EXPECT_EQ(h.find(" != x"), std::string::npos);  // no NaN test that -ffast-math removes
}

TEST(Exporters, GiveByteIdenticalTextForTheSameModelAndForAnEqualCopy) {
  for (const NamedModel& nm : TestModels()) {
    SCOPED_TRACE(nm.name);
    const ScheduleModel copy = nm.model;
    const ScheduleModel rebuilt = nm.name == "published" ? PublishedModel() : HandMadeModel();
    ASSERT_EQ(copy, nm.model);
    ASSERT_EQ(rebuilt, nm.model);
    using Exporter = std::string (*)(const ScheduleModel&, const ExportOptions&);
    for (const Exporter e :
         std::initializer_list<Exporter>{&ExportCppHeader, &ExportFis, &ExportFll}) {
      const std::string first = e(nm.model, {});
      ASSERT_GT(first.size(), 200u);
      EXPECT_EQ(e(nm.model, {}), first);
      EXPECT_EQ(e(copy, {}), first);
      EXPECT_EQ(e(rebuilt, {}), first);
      EXPECT_EQ(first.back(), '\n');
      EXPECT_EQ(first.find('\r'), std::string::npos);
    }
  }
  // …and a different model gives different text.
  EXPECT_NE(ExportFis(PublishedModel()), ExportFis(HandMadeModel()));
}

TEST(FisText, HasMatlabsSystemKeysInOrderShouldersAsTrapmfAndInteriorRulesAsTrimf) {
  const std::string fis = ExportFis(PublishedModel());
  const std::vector<std::string> lines = Lines(fis);
  ASSERT_FALSE(lines.empty());
  std::size_t first = 0;
  // The description, the provenance (4 lines) and what the caller must do: clamp the input and
  // the output, answer NaN (2 lines).
  while (first < lines.size() && lines[first].starts_with("%")) ++first;
  ASSERT_EQ(first, 9u);
  EXPECT_EQ(lines[first], "[System]");
  EXPECT_EQ(FisSection(fis, "[System]"),
            (std::vector<std::string>{"Name='pz_schedule'", "Type='sugeno'", "Version=2.0",
                                      "NumInputs=1", "NumOutputs=1", "NumRules=6",
                                      "AndMethod='prod'", "OrMethod='probor'", "ImpMethod='prod'",
                                      "AggMethod='sum'", "DefuzzMethod='wtaver'"}));
  EXPECT_EQ(
      FisSection(fis, "[Input1]"),
      (std::vector<std::string>{"Name='payload_mass'", "Range=[0 5]", "NumMFs=6",
                                "MF1='VLW':'trapmf',[-2 -1 0 1]", "MF2='LOW':'trimf',[0 1 2]",
                                "MF3='RED':'trimf',[1 2 3]", "MF4='INC':'trimf',[2 3 4]",
                                "MF5='BIG':'trimf',[3 4 5]", "MF6='VBG':'trapmf',[4 5 6 7]"}));
  const std::vector<std::string> output = FisSection(fis, "[Output1]");
  ASSERT_EQ(output.size(), 9u);
  EXPECT_EQ(output[0], "Name='pz_opt'");
  EXPECT_EQ(output[2], "NumMFs=6");
  EXPECT_EQ(output[3], fmt::format("MF1='VLW':'linear',[{:.17g} {:.17g}]", 59.06, 210.16));
  EXPECT_EQ(output[8], fmt::format("MF6='VBG':'linear',[{:.17g} {:.17g}]", 102.1, -415.88));
  EXPECT_EQ(FisSection(fis, "[Rules]"),
            (std::vector<std::string>{"1, 1 (1) : 1", "2, 2 (1) : 1", "3, 3 (1) : 1",
                                      "4, 4 (1) : 1", "5, 5 (1) : 1", "6, 6 (1) : 1"}));
  // Uneven shoulders: the trapezoid's extra side lies one width outside the domain.
  const std::vector<std::string> hand = FisSection(ExportFis(HandMadeModel()), "[Input1]");
  ASSERT_EQ(hand.size(), 7u);
  EXPECT_EQ(hand[3], fmt::format("MF1='Light':'trapmf',[{:.17g} {:.17g} 0.5 2.2999999999999998]",
                                 0.5 - 2 * (2.3 - 0.5), 0.5 - (2.3 - 0.5)));
  EXPECT_EQ(hand[4], "MF2='Mid_1':'trimf',[0.90000000000000002 1.7 3.6000000000000001]");
  EXPECT_EQ(hand[6], fmt::format("MF4='Heavy':'trapmf',[3.2999999999999998 4.5 {:.17g} {:.17g}]",
                                 4.5 + (4.5 - 3.3), 4.5 + 2 * (4.5 - 3.3)));
}

TEST(FisAndFllText, OutputRangeEnclosesTheScheduleAndNamesAreIdentifiers) {
  const std::regex identifier("[A-Za-z_][A-Za-z0-9_]*");
  for (const NamedModel& nm : TestModels()) {
    SCOPED_TRACE(nm.name);
    const std::string fis = ExportFis(nm.model), fll = ExportFll(nm.model);
    const std::vector<std::string> output = FisSection(fis, "[Output1]");
    ASSERT_GE(output.size(), 2u);
    ASSERT_EQ(output[1].rfind("Range=", 0), 0u) << output[1];
    const auto [lo, hi] = ParseRange(output[1].substr(6));
    ASSERT_LT(lo, hi);
    const std::size_t at = fll.find("range:", fll.find("OutputVariable:"));
    ASSERT_NE(at, std::string::npos);
    const auto [fll_lo, fll_hi] = ParseRange(fll.substr(6 + at, fll.find('\n', at) - at - 6));
    EXPECT_EQ(fll_lo, lo);
    EXPECT_EQ(fll_hi, hi);
    // The range is the schedule's own: it encloses every output and is attained (a sampled
    // extreme lies within the sampling error of a smooth maximum, well under 1e-3).
    const double slack = 1e-12 * std::max(std::abs(lo), std::abs(hi));
    double seen_lo = kInf, seen_hi = -kInf;
    for (const double x : AcrossTheDomain(nm.model, 1000)) {
      const double y = nm.model.Evaluate(x);
      EXPECT_GE(y, lo - slack) << "mP = " << x;
      EXPECT_LE(y, hi + slack) << "mP = " << x;
      seen_lo = std::min(seen_lo, y);
      seen_hi = std::max(seen_hi, y);
    }
    EXPECT_LT(seen_lo - lo, 1e-3);
    EXPECT_LT(hi - seen_hi, 1e-3);
    for (const std::string& line : Lines(fis)) {
      static const std::regex named("(?:Name|MF[0-9]+)='([^']*)'.*");
      std::smatch match;
      if (std::regex_match(line, match, named)) {
        EXPECT_TRUE(std::regex_match(match[1].str(), identifier)) << line;
      }
    }
  }
}

TEST_F(Fuzzylite, ReadsTheFisFileAndAgreesWithTheHeaderInsideTheDomain) {
  ExpectFuzzyliteAgreesWithTheHeader("fis");
}

TEST_F(Fuzzylite, ReadsTheFllFileAndAgreesWithTheHeaderInsideTheDomain) {
  ExpectFuzzyliteAgreesWithTheHeader("fll");
}

// Labels that fuzzylite would read as part of a rule, or that repeat, get distinct term names.
TEST_F(Fuzzylite, StillAgreesWhenLabelsAreRuleKeywordsOrRepeat) {
  ScheduleModel m = HandMadeModel();
  m.rules[0].label = "if";
  m.rules[1].label = "very";
  m.rules[2].label = "very";
  m.rules[3].label = "pz_opt";
  ASSERT_EQ(m.Check().message(), "");
  const std::string fis = ExportFis(m);
  EXPECT_NE(fis.find("MF1='if_':'trapmf'"), std::string::npos) << fis;
  EXPECT_NE(fis.find("MF2='very_':'trimf'"), std::string::npos) << fis;
  EXPECT_NE(fis.find("MF3='very__':'trimf'"), std::string::npos) << fis;
  EXPECT_NE(fis.find("MF4='pz_opt_':'trapmf'"), std::string::npos) << fis;
  const std::vector<double> masses = InsideTheDomain(m, 50);
  for (const std::string format : {"fis", "fll"}) {
    SCOPED_TRACE(format);
    std::vector<double> fuzzy;
    ASSERT_NO_FATAL_FAILURE(
        RunFuzzylite(format == "fis" ? fis : ExportFll(m), format, masses, &fuzzy));
    for (std::size_t i = 0; i < masses.size(); ++i) {
      EXPECT_NEAR(fuzzy[i], m.Evaluate(masses[i]), 1e-9) << "mP = " << masses[i];
    }
  }
}

// ---- The other forms and sets of several gains (docs/fit.md) --------------------------------

using tandemtune::AnalyticLaw;
using tandemtune::FisUnsupported;
using tandemtune::ScheduleForm;
using tandemtune::ScheduleSet;

ScheduleModel FormModel(ScheduleForm form, std::vector<double> coefficients) {
  ScheduleModel m;
  m.domain_min = 0.5;
  m.domain_max = 4.5;
  m.form = form;
  m.coefficients = std::move(coefficients);
  if (form == ScheduleForm::kAnalytic) m.law = AnalyticLaw{0.95, 1.4e-7, 9.81, 1.0, 0.5};
  m.fit.points = 9;
  m.fit.termination = "linear least squares";
  return m;
}

struct NamedSet {
  std::string name;
  ScheduleSet set;
};

// Every form alone, and two sets of two gains: TS with a lookup table, polynomial with the law.
std::vector<NamedSet> FormSets() {
  const ScheduleModel analytic = FormModel(ScheduleForm::kAnalytic, {});
  const ScheduleModel poly0 = FormModel(ScheduleForm::kPoly, {120.0});
  const ScheduleModel poly2 = FormModel(ScheduleForm::kPoly, {150.0, -30.0, 5.0});
  const ScheduleModel poly5 = FormModel(ScheduleForm::kPoly, {150.0, -30.0, 5.0, 2.0, -1.0, 0.5});
  const ScheduleModel lut2 = FormModel(ScheduleForm::kLut, {200.0, 110.0});
  ScheduleModel lut5 = FormModel(ScheduleForm::kLut, {0.4, 1.1, 0.9, 1.6, 1.2});
  ScheduleModel poly1 = FormModel(ScheduleForm::kPoly, {1.0, 0.25});
  for (ScheduleModel* m : {&lut5, &poly1}) {
    m->output_key = "follower.d_z";
    m->output_unit = "rpm*s/N";
  }
  return {{"analytic", {{analytic}}},
          {"poly0", {{poly0}}},
          {"poly2", {{poly2}}},
          {"poly5", {{poly5}}},
          {"lut2", {{lut2}}},
          {"lut5", {{lut5}}},
          {"ts_and_lut", {{HandMadeModel(), lut5}}},
          {"poly_and_law", {{analytic, poly1}}}};
}

// Masses inside the domain [0.5, 4.5], at least 1e-4 kg from every knot and breakpoint (fuzzylite
// fires a rule only above a degree of 1e-6).
std::vector<double> OffTheBreakpoints(int n) {
  std::vector<double> masses;
  for (int i = 0; i < n; ++i) masses.push_back(0.5 + 4.0 * (i + 0.37) / n);
  return masses;
}

class Forms : public TempDirTest {
 protected:
  // Compiles the set's header with a driver that prints every gain's function at each mass, one
  // line per mass, and runs it; rows[i][g] is gain g at masses[i].
  void RunSetHeader(const ScheduleSet& set, const std::string& sub, const std::vector<double>& x,
                    std::vector<std::vector<double>>* rows,
                    const ExportOptions& options = {"gains", false}) {
    const fs::path dir = dir_ / sub;
    fs::create_directories(dir);
    Spit(dir / "schedule.hpp", ExportCppHeader(set, options));
    std::string calls;
    for (const ScheduleModel& m : set.gains) {
      std::string f = "gains";
      if (set.gains.size() > 1) f += m.output_key == "follower.p_z" ? "_pz" : "_d_z";
      calls += "    std::fprintf(out, \"%.17g \", tandemtune::generated::" + f + "(mass));\n";
    }
    Spit(dir / "driver.cpp",
         "#include <cstdio>\n#include <cstdlib>\n#include \"schedule.hpp\"\n"
         "int main(int argc, char** argv) {\n"
         "  if (argc != 3) return 2;\n"
         "  std::FILE* in = std::fopen(argv[1], \"r\");\n"
         "  std::FILE* out = std::fopen(argv[2], \"w\");\n"
         "  if (in == nullptr || out == nullptr) return 2;\n"
         "  char line[128];\n"
         "  while (std::fgets(line, sizeof line, in) != nullptr) {\n"
         "    const double mass = std::strtod(line, nullptr);\n" +
             calls +
             "    std::fprintf(out, \"\\n\");\n"
             "  }\n"
             "  std::fclose(in);\n"
             "  return std::fclose(out) == 0 ? 0 : 4;\n"
             "}\n");
    const int code = Shell(fmt::format(
        "cd '{}' && '{}' -std=c++11 -Wall -Wextra -Werror -pedantic -fno-exceptions driver.cpp "
        "-o driver > compile.log 2>&1",
        dir.string(), TANDEMTUNE_CXX_COMPILER));
    ASSERT_EQ(code, 0) << Slurp(dir / "compile.log") << "\n--- header ---\n"
                       << ExportCppHeader(set, options);
    EXPECT_EQ(Slurp(dir / "compile.log"), "");
    Spit(dir / "masses.txt", NumberLines(x));
    ASSERT_EQ(Shell(fmt::format("cd '{}' && ./driver masses.txt out.txt", dir.string())), 0);
    rows->clear();
    for (const std::string& line : Lines(Slurp(dir / "out.txt"))) {
      std::istringstream row(line);
      std::vector<double> values;
      for (double v; row >> v;) values.push_back(v);
      ASSERT_EQ(values.size(), set.gains.size()) << line;
      rows->push_back(values);
    }
    ASSERT_EQ(rows->size(), x.size());
  }

  // fuzzylite's outputs at each mass for an engine of `outputs` output variables.
  void RunFuzzyliteRows(const std::string& engine, const std::string& format,
                        const std::vector<double>& x, std::size_t outputs,
                        std::vector<std::vector<double>>* rows) {
    const fs::path dir = dir_ / ("fuzzylite_" + format);
    fs::remove_all(dir);
    fs::create_directories(dir);
    Spit(dir / ("m." + format), engine);
    Spit(dir / "in.txt", NumberLines(x));
    const int code = Shell(fmt::format(
        "cd '{}' && fuzzylite -i m.{} -if {} -of fld -d in.txt -o out.fld -dheader false "
        "-dinputs true -decimals 12 > log.txt 2>&1 < /dev/null",
        dir.string(), format, format));
    const std::string log = Slurp(dir / "log.txt");
    EXPECT_EQ(code, 0) << log;
    ASSERT_TRUE(fs::exists(dir / "out.fld")) << log;
    rows->clear();
    for (const std::string& line : Lines(Slurp(dir / "out.fld"))) {
      std::istringstream row(line);
      std::vector<double> values;  // strtod, as the stream reads no "nan" (a NaN input's)
      for (std::string cell; row >> cell;) values.push_back(std::strtod(cell.c_str(), nullptr));
      ASSERT_EQ(values.size(), outputs + 1) << "'" << line << "'\n" << log;
      if (std::isnan(x[rows->size()])) {
        ASSERT_TRUE(std::isnan(values[0])) << line;
      } else {
        ASSERT_NEAR(values[0], x[rows->size()], 1e-12);
      }
      values.erase(values.begin());
      for (double v : values) ASSERT_TRUE(std::isfinite(v)) << line << "\n" << log;
      rows->push_back(values);
    }
    ASSERT_EQ(rows->size(), x.size()) << log;
  }
};

// The header repeats ScheduleModel::Evaluate's operations in order: the same doubles, for every
// form, inside and outside the domain, and for each gain of a set.
TEST_F(Forms, TheHeaderReturnsTheModelsDoublesForEveryFormAndEveryGain) {
  std::vector<double> x = OffTheBreakpoints(97);
  for (double v : {-3.0, 0.0, 0.5, 1.5, 2.5, 3.5, 4.5, 7.0}) x.push_back(v);  // ends and knots
  for (const NamedSet& ns : FormSets()) {
    SCOPED_TRACE(ns.name);
    ASSERT_EQ(ns.set.Check().message(), "");
    std::vector<std::vector<double>> rows;
    ASSERT_NO_FATAL_FAILURE(RunSetHeader(ns.set, ns.name, x, &rows));
    for (std::size_t i = 0; i < x.size(); ++i) {
      for (std::size_t g = 0; g < ns.set.gains.size(); ++g) {
        EXPECT_EQ(rows[i][g], ns.set.gains[g].Evaluate(x[i])) << "x = " << x[i] << ", gain " << g;
      }
    }
  }
}

// fuzzylite reads the .fll of every form and set, and the .fis of those the format can carry, and
// agrees with the header within 1e-9 (the .fis refuses the others with one line).
TEST_F(Forms, FuzzyliteReadsEveryFormAndSeveralOutputsLikeTheHeader) {
  const std::vector<double> x = OffTheBreakpoints(60);
  double worst = 0.0;
  for (const NamedSet& ns : FormSets()) {
    SCOPED_TRACE(ns.name);
    std::vector<std::vector<double>> header;
    ASSERT_NO_FATAL_FAILURE(RunSetHeader(ns.set, ns.name, x, &header));
    const bool fis = FisUnsupported(ns.set).ok();
    EXPECT_EQ(fis, ns.name != "analytic" && ns.name != "poly5" && ns.name != "poly_and_law");
    for (const std::string format : {"fll", "fis"}) {
      if (format == "fis" && !fis) continue;
      const std::string engine = format == "fll" ? ExportFll(ns.set, {"gains", false})
                                                 : ExportFis(ns.set, {"gains", false});
      std::vector<std::vector<double>> fuzzy;
      ASSERT_NO_FATAL_FAILURE(RunFuzzyliteRows(engine, format, x, ns.set.gains.size(), &fuzzy));
      for (std::size_t i = 0; i < x.size(); ++i) {
        for (std::size_t g = 0; g < ns.set.gains.size(); ++g) {
          const double scale = std::max(1.0, std::abs(header[i][g]));
          EXPECT_NEAR(fuzzy[i][g], header[i][g], 1e-9 * scale) << format << " x = " << x[i];
          worst = std::max(worst, std::abs(fuzzy[i][g] - header[i][g]) / scale);
        }
      }
    }
  }
  std::printf("worst relative |fuzzylite - header| over the forms and sets: %.3g\n", worst);
}

TEST(FormsText, TheFisRefusesWhatItCannotCarryAndASetNamesEachFunctionAndOutput) {
  const std::vector<NamedSet> sets = FormSets();
  const auto find = [&](const std::string& name) {
    for (const NamedSet& ns : sets) {
      if (ns.name == name) return ns.set;
    }
    return ScheduleSet{};
  };
  // The library names the other exports by their fields; the CLI spells them --header, --fll.
  const tandemtune::Spellings flags = {{"header", "--header"}, {"fll", "--fll"}};
  EXPECT_EQ(flags.Spell(FisUnsupported(find("analytic")).message()),
            "the .fis format has only constant and linear rules, and the analytic schedule of "
            "follower.p_z is none; export it as --header or --fll");
  EXPECT_EQ(flags.Spell(FisUnsupported(find("poly5")).message()),
            "the .fis format has only constant and linear rules, and the poly:5 schedule of "
            "follower.p_z is none; export it as --header or --fll");
  const ScheduleSet two = find("ts_and_lut");
  const std::string header = ExportCppHeader(two, {"gains", false});
  EXPECT_NE(header.find("inline double gains_pz(double payload_mass_kg) noexcept {"),
            std::string::npos);
  EXPECT_NE(header.find("inline double gains_d_z(double payload_mass_kg) noexcept {"),
            std::string::npos);
  const std::string fis = ExportFis(two, {"gains", false});
  EXPECT_NE(fis.find("NumOutputs=2\nNumRules=9\n"), std::string::npos) << fis;
  EXPECT_NE(fis.find("[Output2]\nName='d_z_opt'\n"), std::string::npos) << fis;
  EXPECT_NE(fis.find("\n5, 0 1 (1) : 1\n"), std::string::npos) << fis;  // the lut's first knot
  ScheduleSet repeated = two;
  repeated.gains[1].output_key = "follower.p_z";
  EXPECT_EQ(repeated.Check().message(), "outputs[1]: the gain follower.p_z repeats");
  ScheduleSet other_domain = two;
  other_domain.gains[1].domain_max = 5.0;
  EXPECT_EQ(other_domain.Check().message(),
            "outputs[1]: every gain must share the first's input and domain");
}

// ---- The output range, the NaN policy and the provenance (docs/fit.md) ------------------------

using tandemtune::ModelFromJson;
using tandemtune::ModelToJson;
using tandemtune::NanOutputArg;
using tandemtune::ParseNanOutputText;
using tandemtune::SetFromJson;
using tandemtune::SetNanOutputs;
using tandemtune::SetToJson;
using tandemtune::TsProvenance;

// A D_Z schedule that leaves the gain range of its table, [1, 12] rpm*s/N, inside its domain
// [0, 5] kg: 11 at 0 kg, 11 + 3.55 mP - 2.3 mP^2 up to 2.5 kg, so 12.2 at 0.5 kg (above the table's
// largest gain, 12), then down to 0 at 5 kg (below its smallest, 1). Clamped, it gives 12 at
// 0.5 kg and 1 at 5 kg. It is not monotone: its value at the lower end (11, the NaN answer) is
// neither its largest nor its smallest.
ScheduleModel DzOutsideItsTable() {
  ScheduleModel m;
  m.output_key = "follower.d_z";
  m.output_unit = "rpm*s/N";
  m.domain_min = 0.0;
  m.domain_max = 5.0;
  m.output_min = 1.0;
  m.output_max = 12.0;
  m.rules = {{"Light", {Shape::kLeftShoulder, 0.0, 0.0, 2.5}, 4.75, 11.0},
             {"Mid", {Shape::kTriangle, 0.0, 2.5, 5.0}, -1.0, 8.0},
             {"Heavy", {Shape::kRightShoulder, 2.5, 5.0, 5.0}, -2.0, 10.0}};
  m.fit.points = 13;
  m.fit.rmse = 0.25;
  m.fit.membership = "partition";
  m.provenance.table_file = "hand-made D_Z test model";
  return m;
}

// The model without its output range: the form's own values, unclamped.
ScheduleModel Unclamped(ScheduleModel m) {
  m.output_min = -kInf;
  m.output_max = kInf;
  return m;
}

// Each gain's output range set to the middle 60 % of what its form gives over the domain, so that
// the clamp acts at both ends inside the domain (a constant schedule keeps its one value).
ScheduleSet WithNarrowRanges(ScheduleSet set) {
  for (ScheduleModel& m : set.gains) {
    double lo = kInf, hi = -kInf;
    for (const double x : AcrossTheDomain(Unclamped(m), 2001)) {
      lo = std::min(lo, Unclamped(m).Evaluate(x));
      hi = std::max(hi, Unclamped(m).Evaluate(x));
    }
    m.output_min = lo + 0.2 * (hi - lo);
    m.output_max = hi - 0.2 * (hi - lo);
  }
  return set;
}

// The clamped sets: every form and set of FormSets() with a narrow range, and the D_Z schedule.
std::vector<NamedSet> ClampedSets() {
  std::vector<NamedSet> sets;
  for (const NamedSet& ns : FormSets()) sets.push_back({ns.name, WithNarrowRanges(ns.set)});
  sets.push_back({"d_z", ScheduleSet{{DzOutsideItsTable()}}});
  return sets;
}

// The set called `name` among `sets`.
ScheduleSet Named(const std::vector<NamedSet>& sets, const std::string& name) {
  for (const NamedSet& ns : sets) {
    if (ns.name == name) return ns.set;
  }
  ADD_FAILURE() << "no set " << name;
  return {};
}

TEST(OutputRange, EvaluateClampsTheOutputToTheTablesGainRangeInEveryForm) {
  const ScheduleModel dz = DzOutsideItsTable();
  ASSERT_EQ(dz.Check().message(), "");
  const ScheduleModel raw = Unclamped(dz);
  EXPECT_NEAR(raw.Evaluate(0.5), 12.2, 1e-12);  // above the table's largest gain
  EXPECT_EQ(dz.Evaluate(0.5), 12.0);
  EXPECT_NEAR(raw.Evaluate(5.0), 0.0, 1e-12);  // below its smallest
  EXPECT_EQ(dz.Evaluate(5.0), 1.0);
  EXPECT_EQ(dz.Evaluate(9.0), 1.0);                // the input clamped to 5 kg, then the output
  EXPECT_EQ(dz.Evaluate(2.5), raw.Evaluate(2.5));  // inside the range: untouched
  for (const NamedSet& ns : ClampedSets()) {
    SCOPED_TRACE(ns.name);
    ASSERT_EQ(ns.set.Check().message(), "");
    for (const ScheduleModel& m : ns.set.gains) {
      const ScheduleModel form = Unclamped(m);
      int above = 0, below = 0;
      std::vector<double> x = AcrossTheDomain(m, 1001);
      for (const double v : {-1e300, m.domain_min - 1.0, m.domain_max + 1.0, kInf}) x.push_back(v);
      for (const double v : x) {
        const double y = form.Evaluate(v);
        above += y > m.output_max;
        below += y < m.output_min;
        EXPECT_EQ(m.Evaluate(v), std::min(std::max(y, m.output_min), m.output_max)) << v;
      }
      if (m.output_min < m.output_max) {  // the constant poly:0 has nothing to clamp
        EXPECT_GT(above, 0);
        EXPECT_GT(below, 0);
      }
    }
  }
}

TEST(OutputRange, IsNotRecordedOrAFiniteIntervalAndCheckRefusesAnyOther) {
  ScheduleModel m = DzOutsideItsTable();
  m.output_min = 13.0;
  EXPECT_EQ(m.Check().message(), "output range [13, 12] is inverted: its min lies above its max");
  m.output_min = -kInf;
  EXPECT_EQ(m.Check().message(),
            "output range [-inf, 12] must be finite at both ends (or not recorded: -inf and inf)");
  m.output_min = std::nan("");
  EXPECT_EQ(m.Check().message(),
            "output range [nan, 12] must be finite at both ends (or not recorded: -inf and inf)");
  m.output_min = 12.0;  // a table whose gains are all 12
  EXPECT_EQ(m.Check().message(), "");
  EXPECT_EQ(m.Evaluate(3.0), 12.0);
  m = Unclamped(m);
  EXPECT_EQ(m.Check().message(), "");
  ScheduleModel pz = HandMadeModel();
  pz.domain_min = 0.0;
  pz.domain_max = 5.0;
  pz.rules.front().premise = {Shape::kLeftShoulder, 0.0, 0.0, 2.3};
  pz.rules.back().premise = {Shape::kRightShoulder, 3.3, 5.0, 5.0};
  ScheduleSet set{{pz, DzOutsideItsTable()}};
  ASSERT_EQ(set.Check().message(), "");
  set.gains[1].output_max = 0.5;
  EXPECT_EQ(set.Check().message(),
            "outputs[1]: output range [1, 0.5] is inverted: its min lies above its max");
}

// The header returns Evaluate's doubles for a clamped schedule of every form, NaN included; the
// .fll locks its output range to the table's gain range, so fuzzylite clamps as the header does
// and answers NaN with its default; the .fis carries the range, which its caller must clamp to.
TEST_F(Forms, TheHeaderAndTheFllClampTheOutputAsEvaluateDoesAndTheFisCallerCan) {
  std::vector<double> x = OffTheBreakpoints(97);
  for (double v : {-3.0, 0.0, 0.5, 1.5, 2.5, 3.5, 4.5, 5.0, 7.0, std::nan("")}) x.push_back(v);
  std::vector<double> off = OffTheBreakpoints(60);
  std::vector<double> with_nan = off;
  with_nan.push_back(std::nan(""));
  for (const NamedSet& ns : ClampedSets()) {
    SCOPED_TRACE(ns.name);
    const std::size_t n = ns.set.gains.size();
    std::vector<std::vector<double>> rows;
    ASSERT_NO_FATAL_FAILURE(RunSetHeader(ns.set, ns.name, x, &rows));
    for (std::size_t i = 0; i < x.size(); ++i) {
      for (std::size_t g = 0; g < n; ++g) {
        EXPECT_EQ(rows[i][g], ns.set.gains[g].Evaluate(x[i])) << "x = " << x[i] << ", gain " << g;
      }
    }
    const std::string fll = ExportFll(ns.set, {"gains", false});
    const std::string fis = FisUnsupported(ns.set).ok() ? ExportFis(ns.set, {"gains", false}) : "";
    for (std::size_t g = 0; g < n; ++g) {
      const ScheduleModel& m = ns.set.gains[g];
      const std::string range = fmt::format("{:.17g} {:.17g}", m.output_min, m.output_max);
      EXPECT_NE(fll.find(fmt::format("  range: {}\n  lock-range: true\n", range)),
                std::string::npos)
          << fll;
      EXPECT_NE(fll.find(fmt::format("  default: {:.17g}\n", m.Evaluate(m.domain_min))),
                std::string::npos);
      if (!fis.empty()) {
        EXPECT_EQ(FisSection(fis, fmt::format("[Output{}]", g + 1))[1],
                  fmt::format("Range=[{}]", range));
      }
    }
    std::vector<std::vector<double>> fuzzy;
    ASSERT_NO_FATAL_FAILURE(RunFuzzyliteRows(fll, "fll", with_nan, n, &fuzzy));
    for (std::size_t i = 0; i < with_nan.size(); ++i) {
      for (std::size_t g = 0; g < n; ++g) {
        const double expected = ns.set.gains[g].Evaluate(with_nan[i]);
        EXPECT_NEAR(fuzzy[i][g], expected, 1e-9 * std::max(1.0, std::abs(expected)))
            << "fll, x = " << with_nan[i] << ", gain " << g;
      }
    }
    if (fis.empty()) continue;
    EXPECT_NE(fis.find(n == 1 ? "% Clamp the output to the Range of [Output1] after evaluating: "
                                "this format cannot either.\n"
                              : "% Clamp each output to the Range of its [OutputN] after "
                                "evaluating: this format cannot either.\n"),
              std::string::npos)
        << fis;
    ASSERT_NO_FATAL_FAILURE(RunFuzzyliteRows(fis, "fis", off, n, &fuzzy));
    for (std::size_t i = 0; i < off.size(); ++i) {
      for (std::size_t g = 0; g < n; ++g) {
        const ScheduleModel& m = ns.set.gains[g];
        const double clamped = std::min(std::max(fuzzy[i][g], m.output_min), m.output_max);
        EXPECT_NEAR(clamped, m.Evaluate(off[i]), 1e-9 * std::max(1.0, std::abs(clamped)))
            << "fis, x = " << off[i] << ", gain " << g;
      }
    }
  }
  // The D_Z schedule where it leaves its table's range: fuzzylite's .fll gives the bounds.
  const ScheduleModel dz = DzOutsideItsTable();
  std::vector<std::vector<double>> bounds;
  ASSERT_NO_FATAL_FAILURE(
      RunFuzzyliteRows(ExportFll(dz, {"gains", false}), "fll", {0.5, 0.77, 4.8}, 1, &bounds));
  EXPECT_NEAR(bounds[0][0], 12.0, 1e-12);
  EXPECT_NEAR(bounds[1][0], 12.0, 1e-12);
  EXPECT_NEAR(bounds[2][0], 1.0, 1e-12);
}

// The D_Z schedule's header in double (bit for bit, -ffast-math too) and in float (within float
// rounding) clamps its output, and says so.
TEST_F(CppHeader, ClampsTheOutputToTheTablesGainRangeInDoubleAndFloat) {
  const ScheduleModel dz = DzOutsideItsTable();
  ExportOptions options;
  options.name = "d_z_schedule";
  const std::vector<double> masses = {0.0, 0.5, 0.77, 1.0, 2.5, 4.8, 5.0, -1.0, 9.0, std::nan("")};
  std::vector<double> out;
  ASSERT_NO_FATAL_FAILURE(CompileHeader(dz, "double", options));
  ASSERT_NO_FATAL_FAILURE(RunHeader("double", masses, &out));
  for (std::size_t i = 0; i < masses.size(); ++i) EXPECT_EQ(out[i], dz.Evaluate(masses[i]));
  EXPECT_EQ(out[1], 12.0);
  EXPECT_EQ(out[6], 1.0);
  EXPECT_EQ(out[9], 11.0);  // NaN: the lower end's
  ASSERT_NO_FATAL_FAILURE(CompileHeader(dz, "fast", options, "-O2 -ffast-math"));
  ASSERT_NO_FATAL_FAILURE(RunHeader("fast", masses, &out));
  for (std::size_t i = 0; i < masses.size(); ++i) {
    EXPECT_NEAR(out[i], dz.Evaluate(masses[i]), 1e-9) << masses[i];
  }
  options.single_precision = true;
  ASSERT_NO_FATAL_FAILURE(CompileHeader(dz, "float", options));
  ASSERT_NO_FATAL_FAILURE(RunHeader("float", masses, &out));
  for (std::size_t i = 0; i < masses.size(); ++i) {
    EXPECT_NEAR(out[i], dz.Evaluate(masses[i]), 2e-6 * std::abs(dz.Evaluate(masses[i])))
        << masses[i];
  }
  const std::string h = ExportCppHeader(dz, {"d_z_schedule", false});
  EXPECT_NE(h.find("// Output: follower.d_z [rpm*s/N].\n"
                   "//         Clamped to the gain range of the table it was fitted to:\n"
                   "//         [1, 12].\n"),
            std::string::npos)
      << h;
  EXPECT_NE(h.find("constexpr double kOutputMin = 1.0;  // [rpm*s/N]\n"
                   "constexpr double kOutputMax = 12.0;  // [rpm*s/N]\n"),
            std::string::npos);
  EXPECT_NE(ExportCppHeader(Unclamped(dz))
                .find("//         Not clamped: the model records no gain range of its table.\n"),
            std::string::npos);
  EXPECT_EQ(ExportCppHeader(Unclamped(dz)).find("ClampOutput"), std::string::npos);
}

// One NaN policy for every schedule: the clamped output at the domain's lower end, the gain the
// schedule gives the lightest payload it was fitted to; not the top end's, not the smallest gain.
TEST(NanPolicy, ANanInputGetsTheClampedOutputAtTheLowerEndOfTheDomain) {
  const ScheduleModel dz = DzOutsideItsTable();
  EXPECT_EQ(dz.NanOutput(), 11.0);
  EXPECT_EQ(dz.Evaluate(std::nan("")), 11.0);
  EXPECT_NE(dz.Evaluate(std::nan("")), dz.Evaluate(dz.domain_max));
  ScheduleModel high = dz;  // starts above the range: the NaN answer is clamped too
  high.rules.front().intercept = 14.0;
  ASSERT_EQ(high.Check().message(), "");
  EXPECT_EQ(high.Evaluate(std::nan("")), 12.0);
  for (const NamedSet& ns : ClampedSets()) {
    for (const ScheduleModel& m : ns.set.gains) {
      EXPECT_EQ(m.Evaluate(std::nan("")), m.Evaluate(m.domain_min)) << ns.name;
      EXPECT_EQ(Unclamped(m).Evaluate(std::nan("")), Unclamped(m).Evaluate(m.domain_min));
    }
  }
  // The files say why, with the value.
  const std::string h = ExportCppHeader(dz, {"d_z_schedule", false});
  EXPECT_NE(h.find("// NaN:    a NaN input returns 11 [rpm*s/N]: the output at the domain's lower "
                   "end,\n//         the gain the schedule gives the lightest payload it was "
                   "fitted to.\n"),
            std::string::npos)
      << h;
  EXPECT_NE(h.find("constexpr double kNanOutput = 11.0;"), std::string::npos);
  EXPECT_NE(ExportFis(dz, {"d_z_schedule", false})
                .find("% A NaN input is the caller's to catch: return 11 [rpm*s/N] for d_z_opt "
                      "(follower.d_z):\n%   the output at the domain's lower end, the gain the "
                      "schedule gives the lightest payload it was fitted to.\n"),
            std::string::npos);
  EXPECT_NE(ExportFll(dz, {"d_z_schedule", false}).find("  default: 11\n"), std::string::npos);
}

// A value given to the export for a NaN input (export --nan-output, Python's nan_output) is what
// the header returns, the .fll's default and fuzzylite's answer, for that gain only.
TEST_F(Forms, ANanOutputGivenToTheExportIsWhatTheHeaderAndTheFllReturn) {
  ScheduleSet set = Named(ClampedSets(), "ts_and_lut");
  ASSERT_EQ(set.gains.size(), 2u);
  ExportOptions options{"gains", false};
  const double dz = 0.5 * (set.gains[1].output_min + set.gains[1].output_max);
  ASSERT_EQ(SetNanOutputs(set, {{"follower.d_z", dz}}, "--nan-output", &options).message(), "");
  const std::vector<double> x = {std::nan(""), 1.3};
  std::vector<std::vector<double>> rows;
  ASSERT_NO_FATAL_FAILURE(RunSetHeader(set, "given", x, &rows, options));
  EXPECT_EQ(rows[0][0], set.gains[0].NanOutput());
  EXPECT_EQ(rows[0][1], dz);
  EXPECT_EQ(rows[1][0], set.gains[0].Evaluate(1.3));
  EXPECT_EQ(rows[1][1], set.gains[1].Evaluate(1.3));
  const std::string fll = ExportFll(set, options);
  EXPECT_NE(fll.find(fmt::format("  default: {:.17g}\n", dz)), std::string::npos) << fll;
  EXPECT_NE(fll.find(fmt::format("  default: {:.17g}\n", set.gains[0].NanOutput())),
            std::string::npos);
  std::vector<std::vector<double>> fuzzy;
  ASSERT_NO_FATAL_FAILURE(RunFuzzyliteRows(fll, "fll", x, 2, &fuzzy));
  EXPECT_NEAR(fuzzy[0][0], set.gains[0].NanOutput(), 1e-9);
  EXPECT_NEAR(fuzzy[0][1], dz, 1e-9);
  const std::string h = ExportCppHeader(set, options);
  EXPECT_NE(h.find(fmt::format("// NaN:    a NaN input returns {:.17g} [rpm*s/N]: the value the "
                               "export was given for it.\n",
                               dz)),
            std::string::npos)
      << h;
  EXPECT_NE(ExportFis(set, options).find("the value the export was given for it."),
            std::string::npos);
}

TEST(NanOutputOption, IsCheckedAgainstTheModelsGainsAndTheirRanges) {
  const ScheduleSet one{{DzOutsideItsTable()}};
  ExportOptions o;
  EXPECT_EQ(SetNanOutputs(one, {{"", 3.5}}, "--nan-output", &o).message(), "");
  EXPECT_EQ(o.nan_output, (std::vector<std::pair<std::string, double>>{{"follower.d_z", 3.5}}));
  EXPECT_EQ(o.NanOutputFor(one.gains[0]), 3.5);
  EXPECT_EQ(SetNanOutputs(one, {{"follower.d_z", 12.0}}, "--nan-output", &o).message(),
            "");  // the ends
  EXPECT_EQ(SetNanOutputs(one, {{"", 1.0}}, "--nan-output", &o).message(), "");
  EXPECT_EQ(SetNanOutputs(one, {{"", 12.5}}, "--nan-output", &o).message(),
            "--nan-output: follower.d_z = 12.5 lies outside the gain range of the table it was "
            "fitted to, [1, 12] rpm*s/N");
  EXPECT_EQ(SetNanOutputs(one, {{"", 0.5}}, "nan_output", &o).message(),
            "nan_output: follower.d_z = 0.5 lies outside the gain range of the table it was "
            "fitted to, [1, 12] rpm*s/N");
  EXPECT_EQ(o.nan_output, (std::vector<std::pair<std::string, double>>{{"follower.d_z", 1.0}}));
  EXPECT_EQ(SetNanOutputs(one, {{"", std::nan("")}}, "--nan-output", &o).message(),
            "--nan-output: follower.d_z must be a finite number (got nan)");
  EXPECT_EQ(SetNanOutputs(one, {{"", kInf}}, "--nan-output", &o).message(),
            "--nan-output: follower.d_z must be a finite number (got inf)");
  EXPECT_EQ(SetNanOutputs(one, {{"follower.p_z", 100.0}}, "nan_output", &o).message(),
            "nan_output: the model has no gain 'follower.p_z' (its gains: follower.d_z)");
  EXPECT_EQ(SetNanOutputs(one, {{"", 3.0}, {"follower.d_z", 4.0}}, "--nan-output", &o).message(),
            "--nan-output: follower.d_z is given twice");
  const ScheduleSet two = Named(FormSets(), "ts_and_lut");  // no range recorded: any finite value
  EXPECT_EQ(SetNanOutputs(two, {{"", 3.0}}, "--nan-output", &o).message(),
            "--nan-output: the model has 2 gains (follower.p_z, follower.d_z); name the gain each "
            "value is for");
  EXPECT_EQ(SetNanOutputs(two, {{"follower.d_z", -1e6}, {"follower.p_z", 1e6}}, "--nan-output", &o)
                .message(),
            "");
  EXPECT_EQ(o.NanOutputFor(two.gains[0]), 1e6);
  EXPECT_EQ(o.NanOutputFor(two.gains[1]), -1e6);
  EXPECT_EQ(SetNanOutputs(two, {}, "--nan-output", &o).message(), "");
  EXPECT_TRUE(o.nan_output.empty());
  EXPECT_EQ(o.NanOutputFor(two.gains[1]), two.gains[1].NanOutput());

  NanOutputArg a;
  EXPECT_EQ(ParseNanOutputText("12.5", &a).message(), "");
  EXPECT_EQ(a.key, "");
  EXPECT_EQ(a.value, 12.5);
  EXPECT_EQ(ParseNanOutputText("follower.d_z=+3", &a).message(), "");
  EXPECT_EQ(a.key, "follower.d_z");
  EXPECT_EQ(a.value, 3.0);
  for (const char* bad : {"abc", "=3", "follower.d_z=", "3 ", "", "1,5"}) {
    EXPECT_EQ(ParseNanOutputText(bad, &a).message(),
              fmt::format("expected VALUE or KEY=VALUE with VALUE a number (got '{}')", bad));
  }
  EXPECT_EQ(ParseNanOutputText("1e999", &a).message(), "'1e999' is out of the range of a double");
  EXPECT_EQ(ParseNanOutputText("nan", &a).message(),
            "");  // refused by SetNanOutputs, which names the gain
}

// Every file's comments name what the schedule was tuned on and the acceptance outcome, within
// each format's comment rules.
TEST(ProvenanceLines, NameTheCouplingLawGripMetricObjectiveAndAcceptanceInEveryFormat) {
  ScheduleModel m = DzOutsideItsTable();
  TsProvenance& p = m.provenance;
  p.tool_version = "0.1.0";
  p.table_file = "table.csv";
  p.table_hash = "0123456789abcdef";
  p.scenario_file = "scenario.yaml";
  p.scenario_hash = "fedcba9876543210";
  p.metric = "iae";
  p.coupling = "physical";
  p.law = "far_end";
  p.grip = "rigid";
  p.objective = "quantile 0.95";
  p.acceptance =
      "FAILED at 2 of 5 masses inside the schedule's domain: at 4 kg: peak |Err_z| 0.127 m > "
      "acceptance.max_error 0.1 m";
  const auto expect_lines = [&](const std::vector<std::string>& lines) {
    for (const auto& [text, marker] :
         {std::pair{ExportCppHeader(m, {"d_z_schedule", false}), std::string("// ")},
          std::pair{ExportFis(m, {"d_z_schedule", false}), std::string("% ")},
          std::pair{ExportFll(m, {"d_z_schedule", false}), std::string("# ")}}) {
      std::string block;
      for (const std::string& line : lines) block += marker + line + "\n";
      EXPECT_NE(text.find(block), std::string::npos) << "missing:\n" << block << "in:\n" << text;
    }
  };
  expect_lines(
      {"Provenance: fitted by tandemtune 0.1.0 to the table table.csv (hash 0123456789abcdef)",
       "            for the scenario scenario.yaml (hash fedcba9876543210), tuning metric iae",
       "            tuned on: coupling physical, grip rigid, follower law far_end, objective "
       "quantile 0.95",
       "            acceptance: FAILED at 2 of 5 masses inside the schedule's domain: at 4 kg: "
       "peak |Err_z| 0.127 m > acceptance.max_error 0.1 m"});
  p.coupling = "paper";
  p.grip = "";
  p.law = "force";
  p.objective = "nominal";
  p.acceptance = "";
  expect_lines({"            tuned on: coupling paper, follower law force, objective nominal",
                "            acceptance: not validated"});
  m.provenance = TsProvenance{};
  expect_lines({"            for a scenario not recorded (fit was given no scenario)",
                "            tuned on: coupling (not recorded), follower law (not recorded), "
                "objective (not recorded)",
                "            acceptance: not validated"});
  // Text that would break out of a comment stays inside it: each leading line is a comment.
  m.provenance.acceptance = "passed\n#include <cstdlib>\r\\";
  m.provenance.law =
      "force?"
      "?/";  // a trigraph, written apart so this file holds none
  const std::string h = ExportCppHeader(m, {"d_z_schedule", false});
  for (const std::string& line : Lines(h.substr(0, h.find("#ifndef")))) {
    EXPECT_TRUE(line.starts_with("//")) << line;
  }
  EXPECT_NE(h.find("//             acceptance: passed #include <cstdlib> /\n"), std::string::npos)
      << h;
  EXPECT_EQ(h.find("??"), std::string::npos);
  const std::string fis = ExportFis(m, {"d_z_schedule", false});
  for (const std::string& line : Lines(fis.substr(0, fis.find("[System]")))) {
    EXPECT_TRUE(line.starts_with("%")) << line;
  }
  const std::string fll = ExportFll(m, {"d_z_schedule", false});
  for (const std::string& line : Lines(fll.substr(0, fll.find("Engine:")))) {
    EXPECT_TRUE(line.starts_with("#")) << line;
  }
}

// A version 2 model file as tandemtune wrote it before the output range and what the schedule
// was tuned on were recorded.
const char* const kOldVersion2File = R"({
  "fit": {
    "iterations": 12,
    "loo_method": "refit",
    "loo_rmse": 0.5,
    "max_abs_error": 0.75,
    "membership": "partition",
    "points": 6,
    "rmse": 0.25,
    "starts": 21,
    "termination": "CONVERGENCE"
  },
  "format": "tandemtune-ts-model",
  "input": {
    "domain": [
      0.0,
      5.0
    ],
    "key": "payload.mass",
    "unit": "kg"
  },
  "output": {
    "key": "follower.p_z",
    "unit": "rpm/N"
  },
  "provenance": {
    "metric": "peak_abs",
    "scenario": {
      "file": "scenario.yaml",
      "hash": "a70de9fb46e693ab"
    },
    "table": {
      "file": "table.csv",
      "hash": "088e80da17224917"
    },
    "tool": "0.1.0"
  },
  "rules": [
    {
      "intercept": 210.5,
      "label": "R1",
      "premise": {
        "a": 0.0,
        "b": 0.0,
        "c": 5.0,
        "shape": "left_shoulder"
      },
      "slope": -20.0
    },
    {
      "intercept": 300.0,
      "label": "R2",
      "premise": {
        "a": 0.0,
        "b": 5.0,
        "c": 5.0,
        "shape": "right_shoulder"
      },
      "slope": -37.25
    }
  ],
  "version": 2
}
)";

// The five provenance fields as the writer inserts them, empty, into an older file's provenance.
std::string WithEmptyNewProvenance(std::string text, const std::string& indent) {
  const std::string at = "\"provenance\": {\n";
  const std::size_t where = text.find(at);
  EXPECT_NE(where, std::string::npos);
  std::string added;
  for (const char* key : {"acceptance", "coupling", "grip", "law"}) {
    added += fmt::format("{}\"{}\": \"\",\n", indent, key);
  }
  text.insert(where + at.size(), added);
  const std::string metric = "\"metric\": \"peak_abs\",\n";
  const std::string metric_empty = "\"metric\": \"\",\n";
  const std::size_t m =
      text.find(metric) != std::string::npos ? text.find(metric) : text.find(metric_empty);
  EXPECT_NE(m, std::string::npos);
  const std::size_t end = text.find('\n', m) + 1;
  text.insert(end, indent + "\"objective\": \"\",\n");
  return text;
}

TEST(ModelFile, AnOlderFileWithoutTheNewFieldsReadsBehavesAsBeforeAndKeepsItsBytes) {
  ScheduleModel m;
  ASSERT_EQ(ModelFromJson(kOldVersion2File, &m).message(), "");
  EXPECT_EQ(m.output_min, -kInf);
  EXPECT_EQ(m.output_max, kInf);
  EXPECT_EQ(m.provenance.coupling, "");
  EXPECT_EQ(m.provenance.law, "");
  EXPECT_EQ(m.provenance.grip, "");
  EXPECT_EQ(m.provenance.objective, "");
  EXPECT_EQ(m.provenance.acceptance, "");
  EXPECT_EQ(m.provenance.metric, "peak_abs");
  // Not clamped: the weighted average of the two lines, 210.5 at 0 kg to 113.75 at 5 kg.
  EXPECT_EQ(m.Evaluate(0.0), 210.5);
  EXPECT_EQ(m.Evaluate(5.0), 113.75);
  EXPECT_EQ(m.Evaluate(2.5), 0.5 * (210.5 - 50.0) + 0.5 * (300.0 - 93.125));
  // Written back: every byte of the older file, the five provenance fields added (empty).
  EXPECT_EQ(ModelToJson(m), WithEmptyNewProvenance(kOldVersion2File, "    "));
  // The older files of the fuzzing corpus (version 1, and version 3 of several gains and forms)
  // read too, without a range; version 3 keeps its bytes the same way.
  for (const char* name : {"model.json", "two_gains.json", "lut.json", "poly.json"}) {
    SCOPED_TRACE(name);
    const std::string text =
        Slurp(fs::path(TANDEMTUNE_SOURCE_DIR) / "tests" / "fuzz_corpus" / "model" / name);
    ScheduleSet set;
    ASSERT_EQ(SetFromJson(text, &set).message(), "");
    for (const ScheduleModel& g : set.gains) {
      EXPECT_EQ(g.output_min, -kInf);
      EXPECT_EQ(g.output_max, kInf);
      EXPECT_EQ(g.provenance.acceptance, "");
    }
    if (std::string(name) == "two_gains.json") {
      EXPECT_EQ(SetToJson(set), WithEmptyNewProvenance(text, "    "));
    }
  }
}

TEST(ModelFile, TheRangeAndTheProvenanceRoundTripAndABadRangeIsRefused) {
  ScheduleModel m = DzOutsideItsTable();
  m.provenance.coupling = "physical";
  m.provenance.law = "position";
  m.provenance.grip = "pin";
  m.provenance.objective = "quantile 0.95";
  m.provenance.acceptance = "passed at all 48 masses inside the schedule's domain";
  const std::string text = ModelToJson(m);
  EXPECT_NE(text.find("  \"output\": {\n    \"key\": \"follower.d_z\",\n    \"range\": [\n      "
                      "1.0,\n      12.0\n    ],\n    \"unit\": \"rpm*s/N\"\n  },\n"),
            std::string::npos)
      << text;
  EXPECT_NE(text.find("\"acceptance\": \"passed at all 48 masses inside the schedule's domain\""),
            std::string::npos);
  ScheduleModel back;
  ASSERT_EQ(ModelFromJson(text, &back).message(), "");
  EXPECT_EQ(back, m);
  EXPECT_EQ(ModelToJson(back), text);
  // Version 3: a range per gain, the provenance once.
  ScheduleSet set = Named(ClampedSets(), "ts_and_lut");
  for (ScheduleModel& g : set.gains) g.provenance = m.provenance;
  ScheduleSet set_back;
  ASSERT_EQ(SetFromJson(SetToJson(set), &set_back).message(), "");
  EXPECT_EQ(set_back, set);
  // Refused: an inverted range, or one that is not two finite numbers.
  const std::string range = "[\n      1.0,\n      12.0\n    ]";
  const auto with_range = [&](const std::string& replacement) {
    std::string t = text;
    return t.replace(t.find(range), range.size(), replacement);
  };
  EXPECT_EQ(ModelFromJson(with_range("[12.0, 1.0]"), &back).message(),
            "output.range: min must not lie above max (got [12, 1])");
  for (const char* bad : {"[null, 12.0]", "[1.0]", "\"1 12\"", "[1.0, 12.0, 13.0]"}) {
    EXPECT_EQ(ModelFromJson(with_range(bad), &back).message(),
              "output.range: expected [min, max], two finite numbers")
        << bad;
  }
  std::string v3 = SetToJson(set);
  const std::size_t second = v3.find("\"range\": [", v3.find("\"range\": [") + 1);
  v3.replace(v3.find('[', second), v3.find(']', second) - v3.find('[', second) + 1, "[5, 4]");
  EXPECT_EQ(SetFromJson(v3, &set_back).message(),
            "outputs[1].range: min must not lie above max (got [5, 4])");
  EXPECT_EQ(back, m);  // unchanged by the refusals
}

}  // namespace
