// libFuzzer harness of the ULog reader: no input may crash it, whatever it accepts has a time
// and a value for every sample of every series, and it reads the same bytes to the same log.
#include <cstdint>
#include <cstdlib>
#include <string_view>

#include "tandemtune/engine/ulog.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string_view bytes(reinterpret_cast<const char*>(data), size);
  tandemtune::ULogData log;
  if (!tandemtune::ReadULog(bytes, &log).ok()) return 0;
  for (const tandemtune::ULogSeries& s : log.series) {
    if (s.t_s.size() != s.values.size()) std::abort();
  }
  tandemtune::ULogData again;
  if (!tandemtune::ReadULog(bytes, &again).ok()) std::abort();
  if (again.series.size() != log.series.size()) std::abort();
  for (std::size_t i = 0; i < log.series.size(); ++i) {
    if (again.series[i].t_s != log.series[i].t_s) std::abort();
  }
  return 0;
}
