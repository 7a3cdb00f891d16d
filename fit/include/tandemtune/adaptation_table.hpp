// Reading an adaptation table: the CSV that `tandemtune table` writes (column
// `pz_opt_rpm_per_N`, rows whose status is not ok/at_bound skipped with a warning) or the article's
// two-column form `mass_kg,pz_opt_rpm_per_N` (data/table2_adaptation.csv). Text in, numbers out.
#pragma once

#include <string>
#include <string_view>
#include <vector>

namespace tandemtune {

struct AdaptationTable {
  std::vector<double> masses;  ///< strictly ascending [kg]
  std::vector<double> gains;   ///< P_Z,opt [rpm/N]
  /// Rows whose status is at_bound: the optimum lies at or beyond an end of the gain range, so the
  /// gain is a bound of the optimum, not the optimum.
  std::vector<bool> at_bound;
  std::vector<std::string> warnings;  ///< one line per skipped row
};

/// Removes the at_bound rows (unless `keep`) and returns the one-line warning about them ("" when
/// there are none): how many, their masses, and whether they were excluded or kept.
std::string HandleAtBoundRows(AdaptationTable* table, bool keep);

/// Parses the CSV text. Returns "" or one line ("line 4: mass_kg: expected a number, got 'x'").
/// Refused: missing columns, non-finite or empty numbers in a used row, masses not strictly
/// ascending (unsorted or duplicate), fewer than 3 usable rows.
std::string ParseAdaptationTable(std::string_view csv, AdaptationTable* table);

}  // namespace tandemtune
