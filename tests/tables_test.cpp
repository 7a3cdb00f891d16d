// The CSV tables beside their readers: the adaptation table read back for the fit, for any
// scheduling variable and gain.
#include <gtest/gtest.h>

#include <ostream>
#include <string>

#include "tandemtune/engine/csv_tables.hpp"

namespace tandemtune {
namespace {

TEST(AdaptationTable, ReadsTheToolsTableAndSkipsRowsThatAreNotOk) {
  const std::string csv =
      "mass_kg,pz_grid_rpm_per_N,err_grid_m,pz_opt_rpm_per_N,err_opt_m,evals,status,nlopt_result\n"
      "0,210,0.002,210,0.002,3,at_bound,XTOL_REACHED\n"
      "1,175,0.003,173.5,0.0026,33,ok,XTOL_REACHED\n"
      "2,,,,,0,diverged,\n"
      "3,135,0.0048,134.9,0.0047,27,ok,XTOL_REACHED\r\n"
      "4,125,0.0067,123.4,0.0058,29,ok,XTOL_REACHED\n";
  AdaptationTable t;
  ASSERT_EQ(ParseAdaptationTable(csv, &t).message(), "");
  EXPECT_EQ(t.by, (std::vector<double>{0, 1, 3, 4}));
  EXPECT_EQ(t.gains, (std::vector<double>{210, 173.5, 134.9, 123.4}));
  ASSERT_EQ(t.warnings.size(), 1u);
  EXPECT_EQ(t.warnings[0], "line 4: mass 2 kg has status 'diverged'; skipped");
}

struct BadTable {
  const char* csv;
  const char* message;
};
void PrintTo(const BadTable& b, std::ostream* os) {
  *os << b.message;
}
class AdaptationTableRejects : public ::testing::TestWithParam<BadTable> {};

TEST_P(AdaptationTableRejects, WithOneLine) {
  AdaptationTable t;
  EXPECT_EQ(ParseAdaptationTable(GetParam().csv, &t).message(), GetParam().message);
}

INSTANTIATE_TEST_SUITE_P(
    BadInputs, AdaptationTableRejects,
    ::testing::Values(BadTable{"", "line 1: expected a header row"},
                      BadTable{
                          "mass_kg,gain\n0,1\n",
                          "line 1: no column of a parameter's optimum (as 'pz_opt_rpm_per_N')"},
                      BadTable{"pz_opt_rpm_per_N\n1\n",
                               "line 1: the first column 'pz_opt_rpm_per_N' names no scenario "
                               "parameter (as 'mass_kg' does)"},
                      BadTable{"mass_kg,pz_opt_rpm_per_N\n0,210\n1,170\n",
                               "needs at least 3 usable rows (has 2)"},
                      BadTable{"mass_kg,pz_opt_rpm_per_N\n0,210\n2,170\n1,180\n",
                               "line 4: mass_kg: values must be strictly ascending (1 after 2)"},
                      BadTable{"mass_kg,pz_opt_rpm_per_N\n0,210\n1,170\n1,180\n",
                               "line 4: mass_kg: values must be strictly ascending (1 after 1)"},
                      BadTable{"mass_kg,pz_opt_rpm_per_N\n0,210\n1,nan\n2,150\n",
                               "line 3: pz_opt_rpm_per_N: must be a finite number (got nan)"},
                      BadTable{"mass_kg,pz_opt_rpm_per_N\n0,210\nx,170\n2,150\n",
                               "line 3: mass_kg: expected a number, got 'x'"},
                      BadTable{"mass_kg,pz_opt_rpm_per_N\n0,210\n1\n2,150\n",
                               "line 3: has 1 cells, the header 2"}));

}  // namespace
}  // namespace tandemtune
