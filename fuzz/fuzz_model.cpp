// libFuzzer harness of the model-file reader: no input may crash it, whatever it accepts
// is a valid set of schedules, it writes back to JSON that reads to the same set, and every
// exporter writes it.
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <string_view>

#include "tandemtune/fit/exporters.hpp"
#include "tandemtune/fit/model_json.hpp"

namespace {

bool HasNan(const tandemtune::ScheduleSet& set) {
  for (const tandemtune::ScheduleModel& m : set.gains) {
    if (std::isnan(m.fit.rmse) || std::isnan(m.fit.loo_rmse) || std::isnan(m.fit.max_abs_error)) {
      return true;
    }
  }
  return false;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  tandemtune::ScheduleSet set;
  if (!tandemtune::SetFromJson(text, &set).ok()) return 0;
  if (!set.Check().ok()) std::abort();
  tandemtune::ScheduleSet again;
  if (!tandemtune::SetFromJson(tandemtune::SetToJson(set), &again).ok()) std::abort();
  if (!HasNan(set) && !(again == set)) std::abort();
  // Evaluating an accepted model never crashes, whatever the input mass.
  for (const tandemtune::ScheduleModel& model : set.gains) {
    for (double x : {model.domain_min, 0.5 * (model.domain_min + model.domain_max),
                     model.domain_max, -1e308, 1e308, std::nan("")}) {
      (void)model.Evaluate(x);
    }
  }
  if (tandemtune::ExportCppHeader(set).empty() || tandemtune::ExportFll(set).empty()) std::abort();
  if (tandemtune::FisUnsupported(set).ok() && tandemtune::ExportFis(set).empty()) std::abort();
  return 0;
}
