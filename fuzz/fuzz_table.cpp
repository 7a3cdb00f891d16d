// libFuzzer harness of the adaptation-table reader: no input may crash it, and whatever
// it accepts keeps the reader's promises (finite numbers, strictly ascending masses, at least 3
// rows).
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <string_view>

#include "tandemtune/engine/csv_tables.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  tandemtune::AdaptationTable table;
  if (!tandemtune::ParseAdaptationTable(text, &table).ok()) return 0;
  if (table.by.size() < 3 || table.by.size() != table.gains.size()) std::abort();
  for (std::size_t i = 0; i < table.by.size(); ++i) {
    if (!std::isfinite(table.by[i]) || !std::isfinite(table.gains[i])) std::abort();
    if (i > 0 && !(table.by[i] > table.by[i - 1])) std::abort();
  }
  return 0;
}
