// Exporters of a TS gain schedule (issue 4, SPEC §6). Each returns the file's text; the CLI writes
// it. The same model always gives the same bytes (numbers as %.17g, no dates).
#pragma once

#include <string>

#include "tandemtune/ts_model.hpp"

namespace tandemtune {

/// A self-contained C++11 header declaring
///   namespace tandemtune { namespace generated { double pz_opt(double payload_mass_kg) noexcept; }
///   }
/// with constexpr parameters, no heap, no exceptions, only standard headers; it clamps its input to
/// the domain and returns model.NanOutput() for NaN. Its arithmetic is TsModel::Evaluate's.
std::string ExportCppHeader(const TsModel& model);

/// A Sugeno .fis file in MATLAB's documented format (Version=2.0, shoulders as trapmf, linear
/// outputs, weighted average), read by fuzzylite and Octave's fuzzy-logic-toolkit.
std::string ExportFis(const TsModel& model);

/// The same engine in fuzzylite's FLL language.
std::string ExportFll(const TsModel& model);

}  // namespace tandemtune
