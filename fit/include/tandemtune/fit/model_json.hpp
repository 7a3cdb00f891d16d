// The toolkit's own model file: JSON with a format name and version, the domain, the
// rules and the fit report. Text in, text out; reads back exactly what it writes.
#pragma once

#include <string>
#include <string_view>

#include "tandemtune/core/status.hpp"
#include "tandemtune/fit/schedule_model.hpp"

namespace tandemtune {

inline constexpr const char* kModelFormat = "tandemtune-ts-model";     ///< versions 1 and 2
inline constexpr const char* kScheduleFormat = "tandemtune-schedule";  ///< version 3
/// Version 2 adds the provenance and names the input and output by their scenario keys; version 3
/// holds several gains and the forms other than ts. A set of one ts gain is still written as
/// version 2, every field it had byte for byte as before; versions 1 and 2 are still read. Each
/// gain's output range ("range": [min, max] beside its key and unit, when recorded) and the
/// provenance's coupling, law, grip, objective and acceptance were added within versions 2 and 3:
/// a file without them reads with no range (no clamp) and those fields "".
inline constexpr int kModelVersion = 3;

/// The model as JSON (deterministic: the same model gives the same bytes).
std::string ModelToJson(const ScheduleModel& model);

/// Parses a model file. Ok, and sets *model; or invalid with one line naming the field and what is
/// wrong ("rules[2].premise.b: expected a number"); a file of another format or version, or of
/// several gains, is refused.
Status ModelFromJson(std::string_view text, ScheduleModel* model);

/// The set as a model file: version 2 for one ts gain (as ModelToJson), else version 3 with an
/// `outputs` list (docs/fit.md).
std::string SetToJson(const ScheduleSet& set);
/// Parses a model file of any version into a set; errors as ModelFromJson ("outputs[1].form: …").
Status SetFromJson(std::string_view text, ScheduleSet* set);

}  // namespace tandemtune
