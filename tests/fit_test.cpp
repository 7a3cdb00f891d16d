// The TS model, its Ceres fitter and its JSON file, fitted to the article's Table 2.
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "file_text.hpp"
#include "tandemtune/core/text.hpp"
#include "tandemtune/engine/csv_tables.hpp"
#include "tandemtune/engine/fit_schedule.hpp"
#include "tandemtune/fit/form_fit.hpp"
#include "tandemtune/fit/model_json.hpp"
#include "tandemtune/fit/ts_fit.hpp"

namespace tandemtune {
namespace {

std::string Slurp(const std::string& relative) {
  return testing_cli::Slurp(std::filesystem::path(TANDEMTUNE_SOURCE_DIR) / relative);
}

AdaptationTable ArticleTable() {
  AdaptationTable t;
  EXPECT_EQ(ParseAdaptationTable(Slurp("data/table2_adaptation.csv"), &t).message(), "");
  return t;
}

double Rmse(const ScheduleModel& m, const AdaptationTable& t) {
  double sum = 0.0;
  for (std::size_t k = 0; k < t.by.size(); ++k) {
    const double e = m.Evaluate(t.by[k]) - t.gains[k];
    sum += e * e;
  }
  return std::sqrt(sum / static_cast<double>(t.by.size()));
}

// The article's six rules (eq. 21 with slope and intercept swapped back, docs/model.md §8) on
// triangles centred at 0, 1, …, 5 kg with half-width 1 kg.
ScheduleModel PublishedModel() {
  ScheduleModel m;
  m.domain_min = 0.0;
  m.domain_max = 5.0;
  std::istringstream csv(Slurp("data/ts_rules_published.csv"));
  std::string line;
  std::getline(csv, line);
  using Shape = MembershipFunction::Shape;
  for (int i = 0; std::getline(csv, line); ++i) {
    std::stringstream cells(line);
    std::string rule, label, slope, intercept;
    std::getline(cells, rule, ',');
    std::getline(cells, label, ',');
    std::getline(cells, slope, ',');
    std::getline(cells, intercept, ',');
    TsRule r;
    r.label = label;
    r.slope = std::stod(slope);
    r.intercept = std::stod(intercept);
    r.premise = {
        i == 0 ? Shape::kLeftShoulder : (i == 5 ? Shape::kRightShoulder : Shape::kTriangle),
        i == 0 ? 0.0 : i - 1.0, static_cast<double>(i), i == 5 ? 5.0 : i + 1.0};
    m.rules.push_back(r);
  }
  return m;
}

TEST(ScheduleModel, PublishedRulesReproduceTable2WithTheKnownError) {
  const ScheduleModel m = PublishedModel();
  ASSERT_EQ(m.rules.size(), 6u);
  EXPECT_EQ(m.Check().message(), "");
  EXPECT_NEAR(Rmse(m, ArticleTable()), 1.11, 0.01);
  // At the rule centres the weighted average is the rule's own line.
  EXPECT_NEAR(m.Evaluate(2.0), 90.50 * 2.0 - 34.73, 1e-12);
}

TEST(ScheduleModel, ClampsItsInputAndHasADocumentedValueForNaN) {
  const ScheduleModel m = PublishedModel();
  EXPECT_EQ(m.Evaluate(-3.0), m.Evaluate(0.0));
  EXPECT_EQ(m.Evaluate(1e300), m.Evaluate(5.0));
  EXPECT_EQ(m.Evaluate(INFINITY), m.Evaluate(5.0));
  EXPECT_EQ(m.Evaluate(-INFINITY), m.Evaluate(0.0));
  EXPECT_EQ(m.Evaluate(NAN), m.NanOutput());
  EXPECT_EQ(m.NanOutput(), m.Evaluate(0.0));  // the lower end of the domain (docs/fit.md)
}

TEST(ScheduleModel, CheckRefusesMalformedModels) {
  ScheduleModel m = PublishedModel();
  m.rules[2].premise = {MembershipFunction::Shape::kTriangle, 0.2, 0.5,
                        3.0};  // centre below rule 2
  EXPECT_EQ(m.Check().message(), "rule 3 (RED): centre must lie above the previous rule's");
  m = PublishedModel();
  m.rules[3].premise.a = 3.0;  // starts where the previous rule has died out: a gap
  EXPECT_EQ(m.Check().message(), "rule 4 (INC): leaves a gap without a firing rule after rule 3");
  m = PublishedModel();
  m.rules[1].label = "2low";
  EXPECT_EQ(m.Check().message(), "rule 2 (2low): label must match [A-Za-z_][A-Za-z0-9_]*");
  m = PublishedModel();
  m.rules[5].slope = NAN;
  EXPECT_EQ(m.Check().message(), "rule 6 (VBG): a parameter is not a finite number");
}

// The fit as `fit` runs it: the smoothing weight checked by field before the table is read, a
// table's problem naming the table, the schedule per gain.
TEST(FitSchedule, ChecksTheRequestByFieldAndNamesTheTable) {
  FitScheduleRequest request;
  request.table_file = "t.csv";
  request.table_text = "mass_kg,pz_opt_rpm_per_N\n0,210\n1,170\n";
  request.options.smoothing = -1.0;
  EXPECT_EQ(request.Validate().field(), "smoothing");
  // One check: the options' own, which their Validate ends with.
  EXPECT_EQ(request.Validate().message(), request.options.ValidateSmoothing().message());
  EXPECT_EQ(request.options.Validate(100).message(), request.Validate().message());
  EXPECT_EQ(Spellings{}.Spell(FitSchedule(request).status.message()),
            "smoothing: must be >= 0 (got -1)");
  request.options.smoothing = 0.0;
  EXPECT_TRUE(request.Validate().ok());
  const FitScheduleResult r = FitSchedule(request);
  EXPECT_EQ(r.status.code(), Status::Code::kInvalid);
  EXPECT_EQ(r.status.message(), "t.csv: needs at least 3 usable rows (has 2)");
  request.table_text += "2,150\n3,140\n";
  request.options.rules = 2;
  const FitScheduleResult ok = FitSchedule(request);
  ASSERT_TRUE(ok.status.ok()) << ok.status.message();
  ASSERT_EQ(ok.set.gains.size(), 1u);
  EXPECT_EQ(ok.set.gains[0].output_key, "follower.p_z");
}

TEST(TsFit, BeatsTheArticlesAnfisOnTable2) {
  const AdaptationTable t = ArticleTable();
  ScheduleModel m;
  TsFitOptions options;
  options.provenance.table_file = "data/table2_adaptation.csv";
  ASSERT_EQ(FitTsModel(t.by, t.gains, options, &m).message(), "");
  EXPECT_EQ(m.rules.size(), 6u);
  EXPECT_EQ(m.Check().message(), "");
  EXPECT_LE(m.fit.rmse, 0.30);  // the article's ANFIS: 0.337
  EXPECT_NEAR(m.fit.rmse, Rmse(m, t), 1e-12);
  EXPECT_GE(m.fit.max_abs_error, m.fit.rmse);
  EXPECT_TRUE(std::isfinite(m.fit.loo_rmse));
  EXPECT_GT(m.fit.loo_rmse, m.fit.rmse);  // held-out points are harder
  EXPECT_EQ(m.fit.points, 21);
  EXPECT_EQ(m.fit.starts, 21);
  EXPECT_EQ(m.fit.termination, "CONVERGENCE");
  EXPECT_EQ(m.domain_min, 0.0);
  EXPECT_EQ(m.domain_max, 5.0);
  std::printf("Table 2, 6 rules: RMSE %.4f, max |error| %.4f, LOO RMSE %.4f rpm/N\n", m.fit.rmse,
              m.fit.max_abs_error, m.fit.loo_rmse);
}

TEST(TsFit, IsDeterministicAndRoundTripsThroughJsonExactly) {
  const AdaptationTable t = ArticleTable();
  TsFitOptions options;
  options.loo = LooMethod::kOff;
  options.restarts = 3;
  ScheduleModel a, b;
  ASSERT_EQ(FitTsModel(t.by, t.gains, options, &a).message(), "");
  ASSERT_EQ(FitTsModel(t.by, t.gains, options, &b).message(), "");
  EXPECT_EQ(ModelToJson(a), ModelToJson(b));
  options.loo = LooMethod::kRefit;
  ASSERT_EQ(FitTsModel(t.by, t.gains, options, &a).message(), "");
  ScheduleModel read;
  ASSERT_EQ(ModelFromJson(ModelToJson(a), &read).message(), "");
  EXPECT_TRUE(read == a);
  EXPECT_EQ(ModelToJson(read), ModelToJson(a));
  for (double x = 0.0; x <= 5.0; x += 0.01) EXPECT_EQ(read.Evaluate(x), a.Evaluate(x));
}

// The closed-form leave-one-out against the same thing done by brute force: with the
// premises of the fitted model fixed, each point left out, the consequents refitted by least
// squares on the others, and the left-out point predicted.
TEST(TsFit, PressLeaveOneOutEqualsRefittingTheConsequentsWithoutEachPoint) {
  const AdaptationTable t = ArticleTable();
  TsFitOptions options;
  options.loo = LooMethod::kPress;
  options.smoothing = 0.0;  // the brute force below has no penalty either (the ridge is ~1e-10)
  options.restarts = 2;
  ScheduleModel m;
  ASSERT_EQ(FitTsModel(t.by, t.gains, options, &m).message(), "");
  EXPECT_EQ(m.fit.loo_method, "press");
  const std::size_t n = t.by.size(), rules = m.rules.size();
  // The fit's ridge, 1e-10 of the mean diagonal of AᵀA over all points, held fixed (docs/fit.md).
  Eigen::MatrixXd full(static_cast<Eigen::Index>(n), static_cast<Eigen::Index>(2 * rules));
  double sum = 0.0;
  for (std::size_t left = 0; left < n; ++left) {
    Eigen::MatrixXd a(static_cast<Eigen::Index>(n - 1), static_cast<Eigen::Index>(2 * rules));
    Eigen::VectorXd y(static_cast<Eigen::Index>(n - 1));
    auto row = [&](double x, Eigen::Index r, Eigen::MatrixXd& into) {
      double total = 0.0;
      for (const TsRule& rule : m.rules) total += rule.premise.Degree(x);
      for (std::size_t i = 0; i < rules; ++i) {
        const double w = m.rules[i].premise.Degree(x) / total;
        into(r, static_cast<Eigen::Index>(2 * i)) = w * x;
        into(r, static_cast<Eigen::Index>(2 * i + 1)) = w;
      }
    };
    Eigen::Index r = 0;
    for (std::size_t k = 0; k < n; ++k) {
      row(t.by[k], static_cast<Eigen::Index>(k), full);
      if (k == left) continue;
      row(t.by[k], r, a);
      y[r++] = t.gains[k];
    }
    const double ridge = 1e-10 * (full.transpose() * full).diagonal().mean();
    Eigen::MatrixXd normal = a.transpose() * a;
    normal.diagonal().array() += ridge;
    const Eigen::VectorXd theta = normal.ldlt().solve(a.transpose() * y);
    Eigen::MatrixXd at(1, static_cast<Eigen::Index>(2 * rules));
    row(t.by[left], 0, at);
    const double e = (at * theta)(0) - t.gains[left];
    sum += e * e;
  }
  const double brute = std::sqrt(sum / static_cast<double>(n));
  EXPECT_NEAR(m.fit.loo_rmse, brute, 1e-9 * brute);
  // kAuto refits small tables and uses the closed form above its threshold.
  options.loo = LooMethod::kAuto;
  ASSERT_EQ(FitTsModel(t.by, t.gains, options, &m).message(), "");
  EXPECT_EQ(m.fit.loo_method, "refit");
  options.loo_refit_max_points = 20;
  ASSERT_EQ(FitTsModel(t.by, t.gains, options, &m).message(), "");
  EXPECT_EQ(m.fit.loo_method, "press");
}

TEST(TsFit, ReportsProgressAfterEveryStartAndFold) {
  const AdaptationTable t = ArticleTable();
  TsFitOptions options;
  options.restarts = 3;
  options.loo = LooMethod::kRefit;
  std::vector<std::size_t> seen;
  std::size_t total = 0;
  options.progress = [&](std::size_t done, std::size_t of) {
    seen.push_back(done);
    total = of;
  };
  ScheduleModel m;
  ASSERT_EQ(FitTsModel(t.by, t.gains, options, &m).message(), "");
  EXPECT_EQ(total, 4u + 2u * 21u);  // 4 starts, then 2 starts for each of the 21 folds
  ASSERT_EQ(seen.size(), total);
  EXPECT_EQ(seen.back(), total);
}

TEST(ScheduleModel, AModelWhoseOutputWouldOverflowIsInvalid) {
  ScheduleModel m = PublishedModel();
  ASSERT_EQ(m.Check().message(), "");
  m.rules[2].slope = 1e308;
  EXPECT_EQ(m.Check().message(),
            "rule 3 (RED): slope * mP + intercept overflows at mP = 5 kg; the schedule cannot be "
            "evaluated or exported faithfully");
  m = PublishedModel();
  m.rules[1].intercept = 1e308;  // finite, but two such terms overflow a sum
  EXPECT_NE(m.Check().message(), "");
}

TEST(TsFit, BothMembershipModesGiveValidModelsForSeveralRuleCounts) {
  const AdaptationTable t = ArticleTable();
  for (MembershipMode mode : {MembershipMode::kPartition, MembershipMode::kFree}) {
    for (int rules : {2, 3, 6, 10}) {
      TsFitOptions options;
      options.rules = rules;
      options.membership = mode;
      options.restarts = 2;
      options.loo = LooMethod::kOff;
      ScheduleModel m;
      ASSERT_EQ(FitTsModel(t.by, t.gains, options, &m).message(), "") << rules;
      EXPECT_EQ(m.Check().message(), "") << rules;
      EXPECT_EQ(m.rules.size(), static_cast<std::size_t>(rules));
      EXPECT_LT(m.fit.rmse, 6.0) << ToString(mode) << " " << rules;
    }
  }
}

TEST(TsFit, RefusesBadOptionsAndData) {
  const std::vector<double> x = {0, 1, 2, 3, 4}, y = {5, 4, 3, 2, 1};
  TsFitOptions options;
  ScheduleModel m;
  const Spellings bare = {};  // the fields as the library names them
  EXPECT_EQ(bare.Spell(FitTsModel(x, y, options, &m).message()),
            "rules: 6 rules need at least 12 points (2 per rule), the table has 5");
  options.rules = 13;
  EXPECT_EQ(bare.Spell(FitTsModel(x, y, options, &m).message()),
            "rules: must be from 2 to 12 (got 13)");
  options.rules = 2;
  EXPECT_EQ(
      FitTsModel(std::vector<double>{0, 2, 1}, std::vector<double>{1, 2, 3}, options, &m).message(),
      "point 3: masses must be strictly ascending");
  EXPECT_EQ(FitTsModel(std::vector<double>{0, 1}, std::vector<double>{1, 2}, options, &m).message(),
            "needs at least 3 points (has 2)");
}

TEST(ModelJson, RefusesOtherFormatsVersionsAndShapes) {
  ScheduleModel m = PublishedModel();
  const std::string good = ModelToJson(m);
  ScheduleModel read;
  ASSERT_EQ(ModelFromJson(good, &read).message(), "");
  auto replaced = [&](const std::string& from, const std::string& to) {
    std::string text = good;
    const std::size_t at = text.find(from);
    EXPECT_NE(at, std::string::npos) << from;
    return text.replace(at, from.size(), to);
  };
  EXPECT_EQ(ModelFromJson(replaced("\"version\": 2", "\"version\": 4"), &read).message(),
            "version: this tandemtune reads versions 1 to 3, the file has version 4");
  EXPECT_EQ(ModelFromJson(replaced("tandemtune-ts-model", "other"), &read).message(),
            "format: expected 'tandemtune-schedule' or 'tandemtune-ts-model', got 'other'");
  EXPECT_EQ(ModelFromJson(replaced("\"slope\"", "\"slop\""), &read).message(),
            "rules[0].slope: missing");
  EXPECT_EQ(
      ModelFromJson(replaced("\"shape\": \"triangle\"", "\"shape\": \"gauss\""), &read).message(),
      "rules[1].premise.shape: expected left_shoulder, triangle or right_shoulder");
  EXPECT_EQ(ModelFromJson("{\"format\": ", &read).message(), "malformed JSON at byte 12");
  EXPECT_EQ(ModelFromJson("[1, 2]", &read).message(), "model: expected an object");
  EXPECT_EQ(ModelFromJson("{\"format\": 1e999}", &read).message(),
            "malformed JSON: a number is out of range");
  EXPECT_EQ(ModelFromJson(replaced("\"version\": 2", "\"version\": 99999999999"), &read).message(),
            "version: expected a whole number");
  EXPECT_EQ(ModelFromJson(std::string(100, '[') + std::string(100, ']'), &read).message(),
            "nested too deeply for a model (more than 16 levels)");
  EXPECT_EQ(ModelFromJson("{\"format\": \"[[[[[[[[[[[[[[[[[[[[\"}", &read).message(),
            "format: expected 'tandemtune-schedule' or 'tandemtune-ts-model', got "
            "'[[[[[[[[[[[[[[[[[[[['");
}

}  // namespace
}  // namespace tandemtune

// ---- The linear forms (docs/fit.md) ------------------------------------------------------------

namespace forms {

using tandemtune::AnalyticLaw;
using tandemtune::FitLinearForm;
using tandemtune::FormSpec;
using tandemtune::ScheduleForm;
using tandemtune::ScheduleModel;
using tandemtune::ScheduleSet;

std::vector<double> Masses(int n) {
  std::vector<double> x;
  for (int i = 0; i < n; ++i) x.push_back(5.0 * i / (n - 1));
  return x;
}

// Data that a form holds exactly is fitted exactly, and a perturbed point's exact leave-one-out
// error (PRESS) equals refitting without it.
TEST(LinearForms, RecoverDataTheyHoldExactlyAndPressEqualsRefitting) {
  const std::vector<double> x = Masses(21);
  const AnalyticLaw law{1.0, 1.4e-7, 9.81, 1.0, 0.5};
  struct Case {
    FormSpec spec;
    std::function<double(double)> truth;
  };
  const std::vector<Case> cases = {
      {{ScheduleForm::kPoly, 3},
       [](double m) { return 150 - 8 * m + 1.5 * m * m - 0.1 * m * m * m; }},
      {{ScheduleForm::kLut, 6},
       [](double m) {  // knots at 0, 1, …, 5
         const double v[] = {210, 180, 150, 140, 120, 112};
         const int j = std::min(4, static_cast<int>(m));
         return v[j] + (m - j) * (v[j + 1] - v[j]);
       }},
      {{ScheduleForm::kAnalytic, 0},
       [&](double m) { return 0.93 / (4 * std::sqrt(1.4e-7 * 9.81 * (1.0 + 0.5 * m))); }},
  };
  for (const Case& c : cases) {
    SCOPED_TRACE(tandemtune::ToString(c.spec));
    std::vector<double> y;
    for (double m : x) y.push_back(c.truth(m));
    ScheduleModel model;
    ASSERT_EQ(FitLinearForm(x, y, c.spec, law, &model).message(), "");
    EXPECT_EQ(model.Spec(), c.spec);
    EXPECT_LT(model.fit.rmse, 1e-9);
    for (double m : {0.0, 0.77, 2.5, 4.31, 5.0}) EXPECT_NEAR(model.Evaluate(m), c.truth(m), 1e-9);
    if (c.spec.form == ScheduleForm::kAnalytic) {
      EXPECT_NEAR(model.law.kappa, 0.93, 1e-12);
    }
    // PRESS against refitting each point out, on perturbed data (the polynomial's space does not
    // depend on the domain, so leaving out an end changes nothing but the points).
    if (c.spec.form == ScheduleForm::kLut) continue;  // the next test, on fixed knots
    for (std::size_t i = 0; i < y.size(); ++i) y[i] += (i % 3 == 0 ? 1.0 : -0.5) * (i % 5);
    ASSERT_EQ(FitLinearForm(x, y, c.spec, law, &model).message(), "");
    double press = 0.0;
    for (std::size_t k = 0; k < x.size(); ++k) {
      std::vector<double> xs, ys;
      for (std::size_t i = 0; i < x.size(); ++i) {
        if (i != k) xs.push_back(x[i]), ys.push_back(y[i]);
      }
      ScheduleModel out;
      ASSERT_EQ(FitLinearForm(xs, ys, c.spec, law, &out).message(), "");
      out.domain_min = x.front();  // evaluated at the left-out point, not clamped
      out.domain_max = x.back();
      if (c.spec.form == ScheduleForm::kPoly) {  // the same polynomial on the full domain's u
        Eigen::MatrixXd a(xs.size(), c.spec.n + 1);
        Eigen::VectorXd b(xs.size());
        std::vector<double> phi(c.spec.n + 1);
        for (std::size_t i = 0; i < xs.size(); ++i) {
          tandemtune::FormBasis(model, xs[i], phi);
          for (int j = 0; j <= c.spec.n; ++j) a(i, j) = phi[j];
          b(i) = ys[i];
        }
        const Eigen::VectorXd t = a.colPivHouseholderQr().solve(b);
        out = model;
        out.coefficients.assign(t.data(), t.data() + t.size());
      }
      press += std::pow(out.Evaluate(x[k]) - y[k], 2);
    }
    EXPECT_NEAR(std::sqrt(press / x.size()), model.fit.loo_rmse, 1e-9);
    EXPECT_EQ(model.fit.loo_method, "press");
  }
}

// The exact PRESS of the lookup table against refitting on the same knots, every point out.
TEST(LinearForms, LookupTablePressEqualsRefittingOnTheSameKnots) {
  const std::vector<double> x = Masses(16);
  std::vector<double> y;
  for (std::size_t i = 0; i < x.size(); ++i) y.push_back(200 - 17 * x[i] + ((i * 7) % 5) * 0.6);
  ScheduleModel model;
  ASSERT_EQ(FitLinearForm(x, y, {ScheduleForm::kLut, 4}, {}, &model).message(), "");
  double press = 0.0;
  for (std::size_t k = 0; k < x.size(); ++k) {
    Eigen::MatrixXd a(x.size() - 1, 4);
    Eigen::VectorXd b(x.size() - 1);
    std::vector<double> phi(4);
    for (std::size_t i = 0, row = 0; i < x.size(); ++i) {
      if (i == k) continue;
      tandemtune::FormBasis(model, x[i], phi);
      for (int j = 0; j < 4; ++j) a(row, j) = phi[j];
      b(row++) = y[i];
    }
    const Eigen::VectorXd t = a.colPivHouseholderQr().solve(b);
    ScheduleModel refit = model;
    refit.coefficients.assign(t.data(), t.data() + 4);
    press += std::pow(refit.Evaluate(x[k]) - y[k], 2);
  }
  EXPECT_NEAR(std::sqrt(press / x.size()), model.fit.loo_rmse, 1e-10);
}

// Every form and a set of two gains read back exactly from the model file; one ts gain is still
// the version 2 file.
TEST(LinearForms, ModelFilesOfEveryFormAndOfTwoGainsReadBackExactly) {
  const std::vector<double> x = Masses(11);
  std::vector<double> y;
  for (double m : x) y.push_back(200 - 20 * m + m * m);
  ScheduleSet set;
  for (const FormSpec spec : {FormSpec{ScheduleForm::kAnalytic, 0},
                              FormSpec{ScheduleForm::kPoly, 2}, FormSpec{ScheduleForm::kLut, 3}}) {
    ScheduleModel m;
    ASSERT_EQ(FitLinearForm(x, y, spec, {1.0, 1.4e-7, 9.81, 1.0, 0.5}, &m).message(), "");
    ScheduleModel back;
    ASSERT_EQ(tandemtune::ModelFromJson(tandemtune::ModelToJson(m), &back).message(), "");
    EXPECT_EQ(back, m);
    m.output_key = "follower.p_z";
    set.gains = {m};
  }
  ScheduleModel dz = set.gains[0];
  dz.output_key = "follower.d_z";
  dz.output_unit = "rpm*s/N";
  set.gains.push_back(dz);
  const std::string text = tandemtune::SetToJson(set);
  EXPECT_NE(text.find("\"version\": 3"), std::string::npos);
  ScheduleSet back;
  ASSERT_EQ(tandemtune::SetFromJson(text, &back).message(), "");
  EXPECT_EQ(back, set);
  ScheduleModel one;
  EXPECT_EQ(tandemtune::ModelFromJson(text, &one).message(),
            "the file holds 2 gains where one is expected (SetFromJson reads it)");
  std::string bad = text;
  bad.replace(bad.find("\"lut\""), 5, "\"spline\"");
  EXPECT_EQ(tandemtune::SetFromJson(bad, &back).message(),
            "outputs[0].form: expected ts, analytic, poly or lut (got 'spline')");
  // Too few points for the form's parameters, and a lookup knot with no point beside it.
  ScheduleModel m;
  EXPECT_EQ(FitLinearForm(std::vector<double>{0, 1, 2}, std::vector<double>{1, 2, 3},
                          {ScheduleForm::kPoly, 4}, {}, &m)
                .message(),
            "poly:4 needs at least 5 points (the table has 3)");
  EXPECT_EQ(FitLinearForm(std::vector<double>{0, 0.1, 0.2, 5}, std::vector<double>{1, 2, 3, 4},
                          {ScheduleForm::kLut, 4}, {}, &m)
                .message(),
            "lut:4: the table's 4 points do not determine its 4 parameters (a knot with no point "
            "beside it?); use fewer");
}

}  // namespace forms
