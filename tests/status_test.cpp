// The status the libraries' checks and jobs return (tandemtune/core/status.hpp).
#include "tandemtune/core/status.hpp"

#include <fmt/format.h>
#include <gtest/gtest.h>

#include <string>

#include "tandemtune/core/scenario.hpp"
#include "tandemtune/core/scenario_yaml.hpp"
#include "tandemtune/core/text.hpp"

namespace tandemtune {
namespace {

TEST(Status, ADefaultStatusIsOkWithNoMessageAndNoField) {
  const Status s;
  EXPECT_TRUE(s.ok());
  EXPECT_EQ(s.code(), Status::Code::kOk);
  EXPECT_EQ(s.message(), "");
  EXPECT_EQ(s.field(), "");
}

TEST(Status, EachKindKeepsItsCodeAndItsLine) {
  const Status invalid = Status::Invalid("line 4: mass_kg: expected a number, got 'x'");
  EXPECT_FALSE(invalid.ok());
  EXPECT_EQ(invalid.code(), Status::Code::kInvalid);
  EXPECT_EQ(invalid.message(), "line 4: mass_kg: expected a number, got 'x'");
  EXPECT_EQ(invalid.field(), "");
  EXPECT_EQ(Status::Failed("t.csv: write failed: No space left on device").code(),
            Status::Code::kFailed);
  EXPECT_EQ(Status::Interrupted().code(), Status::Code::kInterrupted);
  EXPECT_EQ(Status::Interrupted().message(), "interrupted");
}

TEST(Status, InvalidFieldNamesTheFieldForTheFrontEndToSpell) {
  const Status s = Status::InvalidField("xtol_abs", "must be > 0 (got 0)");
  EXPECT_EQ(s.code(), Status::Code::kInvalid);
  EXPECT_EQ(s.field(), "xtol_abs");
  EXPECT_EQ(s.message(), Field("xtol_abs") + ": must be > 0 (got 0)");
  const Spellings flags = {{"xtol_abs", "--xtol"}};
  EXPECT_EQ(flags.Spell(s.message()), "--xtol: must be > 0 (got 0)");
}

TEST(Spellings, TheTableComesFirstThenTheRuleThenTheFieldItself) {
  const Spellings bare = {{"xtol_abs", "--xtol"}};
  const Spellings ruled = {{{"xtol_abs", "--xtol"}},
                           [](std::string_view field) { return fmt::format("<{}>", field); }};
  const std::string text = Field("xtol_abs") + " and " + Field("max_evals");
  EXPECT_EQ(bare.Spell(text), "--xtol and max_evals");
  EXPECT_EQ(ruled.Spell(text), "--xtol and <max_evals>");
  EXPECT_EQ(ruled.NameOf("keep_at_bound"), "<keep_at_bound>");
}

TEST(Status, WithContextPutsTheContextBeforeAFailureAndLeavesOkAlone) {
  EXPECT_EQ(Status().WithContext("scenario"), Status());
  const Status s = Status::InvalidField("rules", "must be from 2 to 12 (got 1)");
  const Status framed = s.WithContext("t.csv");
  EXPECT_EQ(framed.code(), Status::Code::kInvalid);
  EXPECT_EQ(framed.field(), "rules");
  EXPECT_EQ(framed.message(), "t.csv: " + s.message());
  EXPECT_EQ(Status::Failed("cannot read: Permission denied").WithContext("a.yaml").code(),
            Status::Code::kFailed);
}

TEST(Status, StatusesAreEqualWhenTheirCodeFieldAndMessageAre) {
  EXPECT_EQ(Status::Invalid("x"), Status::Invalid("x"));
  EXPECT_NE(Status::Invalid("x"), Status::Invalid("y"));
  EXPECT_NE(Status::Invalid("x"), Status::Failed("x"));
  EXPECT_NE(Status::InvalidField("a", "b"), Status::Invalid(Field("a") + ": b"));
  EXPECT_NE(Status(), Status::Invalid(""));
}

TEST(Status, TheScenarioChecksSayInvalidWithTheirLine) {
  Scenario s;
  const Status bad = ApplyOverride("payload.mass", "-2", &s);
  EXPECT_EQ(bad, Status::Invalid("payload.mass: must be in [0, 200] (got -2)"));
  EXPECT_TRUE(Validate(s).ok());
}

}  // namespace
}  // namespace tandemtune
