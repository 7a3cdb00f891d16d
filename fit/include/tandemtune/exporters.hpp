// Exporters of a TS gain schedule (docs/fit.md). Each returns the file's text; the CLI writes it.
// The same model and options always give the same bytes (numbers as %.17g, no dates). The model is
// expected to pass TsModel::Check() (the fitter and the model reader only produce such models).
#pragma once

#include <string>

#include "tandemtune/ts_model.hpp"

namespace tandemtune {

struct ExportOptions {
  /// The schedule's name: the generated C++ function, its namespace tandemtune::generated::
  /// <name>_detail and include guard, and the engine name of the .fis and .fll, so that two
  /// schedules coexist in one program. A C identifier, not a C++ keyword, not reserved.
  std::string name = "pz_schedule";
  /// The C++ header in float instead of double (flight computers without double precision).
  bool single_precision = false;
  /// "" when valid, else "name: must be a C identifier (got '2x')" and the like.
  std::string Check() const;
};

/// A self-contained C++11 header declaring
///   namespace tandemtune { namespace generated {
///   inline double <name>(double <input>_<unit>) noexcept; } }
/// with constexpr parameters, no heap, no exceptions, only <cstdint> and <cstring>; it clamps its
/// input to the domain and returns model.NanOutput() for NaN (tested from the bits, so -ffast-math
/// cannot remove the test). Its arithmetic is TsModel::Evaluate's (float throughout for
/// single_precision). Comments carry the model's names, units, fit and provenance.
std::string ExportCppHeader(const TsModel& model, const ExportOptions& options = {});

/// A Sugeno .fis file in MATLAB's documented format (Version=2.0, shoulders as trapmf, linear
/// outputs, weighted average), read by fuzzylite and Octave's fuzzy-logic-toolkit, with the
/// provenance in leading '%' comments. The format cannot clamp its input (docs/fit.md).
std::string ExportFis(const TsModel& model, const ExportOptions& options = {});

/// The same engine in fuzzylite's FLL language; its input variable has lock-range on, so fuzzylite
/// clamps the input to the domain as the header does.
std::string ExportFll(const TsModel& model, const ExportOptions& options = {});

}  // namespace tandemtune
