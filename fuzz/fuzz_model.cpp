// libFuzzer harness of the model-file reader: no input may crash it, whatever it accepts
// is a valid model, and it writes back to JSON that reads to the same model.
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <string_view>

#include "tandemtune/ts_json.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  tandemtune::TsModel model;
  if (!tandemtune::ModelFromJson(text, &model).empty()) return 0;
  if (!model.Check().empty()) std::abort();
  tandemtune::TsModel again;
  if (!tandemtune::ModelFromJson(tandemtune::ModelToJson(model), &again).empty()) std::abort();
  if (!std::isnan(model.fit.rmse) && !std::isnan(model.fit.loo_rmse) &&
      !std::isnan(model.fit.max_abs_error) && !(again == model)) {
    std::abort();
  }
  // Evaluating an accepted model never crashes, whatever the input mass.
  for (double x : {model.domain_min, 0.5 * (model.domain_min + model.domain_max), model.domain_max,
                   -1e308, 1e308, std::nan("")}) {
    (void)model.Evaluate(x);
  }
  return 0;
}
