// The toolkit's own model file: JSON with a format name and version, the domain, the
// rules and the fit report. Text in, text out; reads back exactly what it writes.
#pragma once

#include <string>
#include <string_view>

#include "tandemtune/ts_model.hpp"

namespace tandemtune {

inline constexpr const char* kModelFormat = "tandemtune-ts-model";
/// Version 2 adds the provenance and names the input and output by their scenario keys; version 1
/// files are still read.
inline constexpr int kModelVersion = 2;

/// The model as JSON (deterministic: the same model gives the same bytes).
std::string ModelToJson(const TsModel& model);

/// Parses a model file. Returns "" and sets *model, or one line naming the field and what is wrong
/// ("rules[2].premise.b: expected a number"); a file of another format or version is refused.
std::string ModelFromJson(std::string_view text, TsModel* model);

}  // namespace tandemtune
