// Exporters of a gain schedule (docs/fit.md). Each returns the file's text; the CLI writes it.
// The same model and options always give the same bytes (numbers as %.17g, no dates). The model
// is expected to pass ScheduleModel::Check() (the fitters and the model reader only produce such
// models).
#pragma once

#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "tandemtune/core/status.hpp"
#include "tandemtune/fit/schedule_model.hpp"

namespace tandemtune {

struct ExportOptions {
  /// The schedule's name: the generated C++ function, its namespace tandemtune::generated::
  /// `<name>_detail` and include guard, and the engine name of the .fis and .fll, so that two
  /// schedules coexist in one program. A C identifier, not a C++ keyword, not reserved.
  std::string name = "pz_schedule";
  /// The C++ header in float instead of double (flight computers without double precision).
  bool single_precision = false;
  /// What a NaN input returns in the exported files, per gain: (the gain's output key, the value),
  /// as SetNanOutputs checks and fills it. A gain not listed returns its NanOutput() (docs/fit.md,
  /// the NaN policy).
  std::vector<std::pair<std::string, double>> nan_output = {};
  /// Ok when valid, else invalid naming the field: "name: must be a C identifier (got '2x')" and
  /// the like.
  Status Validate() const;
  /// The value a NaN input of `model` returns: its entry in nan_output, else model.NanOutput().
  double NanOutputFor(const ScheduleModel& model) const;
};

/// One value the user gives for a NaN input: for the gain `key` (a scenario key, "follower.p_z"),
/// or with `key` empty for the only gain of the set.
struct NanOutputArg {
  std::string key;
  double value = 0.0;
};

/// One `export --nan-output` text, "VALUE" or "KEY=VALUE"; ok, or invalid with why not, without the
/// flag's name ("expected VALUE or KEY=VALUE with VALUE a number (got 'abc')"). The value is
/// checked by SetNanOutputs, not here.
Status ParseNanOutputText(std::string_view text, NanOutputArg* arg);

/// Checks the values given for a NaN input against the set and sets options->nan_output; ok, or
/// invalid with one line naming the input as its front end calls it (`name`: "--nan-output",
/// "nan_output"): a value that is not finite or lies outside the gain's output range (when
/// recorded), a key that is no gain of the set, a gain given twice, a value without a key for a set
/// of several gains. The CLI and the Python module both check here.
Status SetNanOutputs(const ScheduleSet& set, const std::vector<NanOutputArg>& args,
                     std::string_view name, ExportOptions* options);

/// A self-contained C++11 header declaring
///   `namespace tandemtune { namespace generated {`
///   `inline double <name>(double <input>_<unit>) noexcept; } }`
/// with constexpr parameters, no heap, no exceptions, only `<cstdint>` and `<cstring>`; it clamps
/// its input to the domain and its output to the output range (when recorded), and returns
/// options.NanOutputFor(model) for NaN (tested from the bits, so -ffast-math cannot remove the
/// test). Its arithmetic is ScheduleModel::Evaluate's (float throughout for single_precision).
/// Comments carry the model's names, units, output range, NaN answer, fit and provenance.
std::string ExportCppHeader(const ScheduleModel& model, const ExportOptions& options = {});

/// A Sugeno .fis file in MATLAB's documented format (Version=2.0, shoulders as trapmf, linear
/// outputs, weighted average), read by fuzzylite and Octave's fuzzy-logic-toolkit, with the
/// provenance in leading '%' comments. Each output's Range is the output range when recorded. The
/// format can clamp neither its input nor its output, nor answer NaN; the comments tell the caller
/// to (docs/fit.md).
std::string ExportFis(const ScheduleModel& model, const ExportOptions& options = {});

/// The same engine in fuzzylite's FLL language; its input and output variables have lock-range on,
/// so fuzzylite clamps the input to the domain and the output to the output range (when recorded)
/// as the header does; each output's default is the NaN answer.
std::string ExportFll(const ScheduleModel& model, const ExportOptions& options = {});

/// The same for every form and for a set of several gains (docs/fit.md). The header has one
/// function per gain, `<name>_<gain's short name>` (one gain: `<name>`); the analytic form adds
/// `<cmath>`. The .fis and .fll carry one output variable per gain, each gain's rules acting on its
/// output only (separate premises): a lookup table as one rule per knot with a constant consequent,
/// a polynomial of degree ≤ 2 as two rules whose weighted average is that polynomial exactly. The
/// .fll writes the analytic law and higher polynomials as a fuzzylite Function; the .fis cannot
/// carry them (FisUnsupported says so).
std::string ExportCppHeader(const ScheduleSet& set, const ExportOptions& options = {});
std::string ExportFis(const ScheduleSet& set, const ExportOptions& options = {});
std::string ExportFll(const ScheduleSet& set, const ExportOptions& options = {});
/// A C++ literal of `v` that reads back exactly: "{:.17g}" for a double, the nearest float's
/// "{:.9g}" with an "f" suffix for a float; ".0" added where it would read as an integer, so that
/// "-0" keeps its sign and no literal is an int.
std::string CppLiteral(double v, bool single_precision = false);

/// The header's function of each gain of the set, in its order: `name` for a set of one, else the
/// name and the gain's short name ("gains_pz", "gains_d_z").
std::vector<std::string> ScheduleFunctionNames(const ScheduleSet& set, const std::string& name);
/// Ok when ExportFis can write the set, else invalid with the one line why not.
Status FisUnsupported(const ScheduleSet& set);

/// The name a set's exports take when none is given: the gain's short name and "_schedule"
/// ("pz_schedule"), "gains" for a set of several.
std::string DefaultScheduleName(const ScheduleSet& set);

}  // namespace tandemtune
