// libFuzzer harness of the adaptation-table reader: no input may crash it, and whatever
// it accepts keeps the reader's promises (finite numbers, strictly ascending masses, at least 3
// rows).
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <string_view>

#include "tandemtune/adaptation_table.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  tandemtune::AdaptationTable table;
  if (!tandemtune::ParseAdaptationTable(text, &table).empty()) return 0;
  if (table.masses.size() < 3 || table.masses.size() != table.gains.size()) std::abort();
  for (std::size_t i = 0; i < table.masses.size(); ++i) {
    if (!std::isfinite(table.masses[i]) || !std::isfinite(table.gains[i])) std::abort();
    if (i > 0 && !(table.masses[i] > table.masses[i - 1])) std::abort();
  }
  return 0;
}
