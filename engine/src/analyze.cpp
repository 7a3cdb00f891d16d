#include "tandemtune/engine/analyze.hpp"

#include <fmt/format.h>

#include <chrono>
#include <cmath>
#include <functional>
#include <limits>
#include <mutex>
#include <numbers>

#include "tandemtune/core/composition.hpp"
#include "tandemtune/core/model.hpp"
#include "tandemtune/core/spectrum.hpp"
#include "tandemtune/core/text.hpp"
#include "tandemtune/engine/csv_tables.hpp"

namespace tandemtune {

std::vector<ModeSummary> AnalyzeGrid(const Scenario& base, const SweepGrid& grid, double tolerance,
                                     int threads, const std::function<void(std::size_t)>& on_point,
                                     StopToken stop) {
  std::vector<ModeSummary> out(grid.size());
  std::mutex lock;
  const auto size = static_cast<long>(grid.size());
#pragma omp parallel for schedule(dynamic) num_threads(threads)
  for (long i = 0; i < size; ++i) {
    const auto index = static_cast<std::size_t>(i);
    if (stop.stop_requested()) continue;
    out[index] = LinearModes(grid.ScenarioAt(base, index), tolerance);
    if (on_point) {
      const std::lock_guard<std::mutex> hold(lock);
      on_point(index);
    }
  }
  if (stop.stop_requested()) return {};
  return out;
}

GridStability Summarize(const std::vector<ModeSummary>& modes) {
  GridStability s;
  for (const ModeSummary& m : modes) {
    s.stable += m.stable ? 1 : 0;
    s.untrusted += m.trusted ? 0 : 1;
    if (m.trusted) s.worst_real = std::max(s.worst_real, m.rightmost_real);
  }
  return s;
}

CsvTable AnalyzeTable(const SweepGrid& grid, const std::vector<ModeSummary>& modes,
                      const std::vector<LoopMargins>& margins, std::string_view loop) {
  using Kind = CsvColumn::Kind;
  const auto& axes = grid.axes();
  CsvTable t;
  for (const SweepAxis& axis : axes) t.AddValues(ColumnOf(*axis.param).Plain(), *axis.param);
  t.Add("stable", Kind::kText);
  for (const char* c :
       {"rightmost_real_per_s", "rightmost_hz", "rightmost_damping", "fastest_per_s"}) {
    t.Add(c, Kind::kCell);
  }
  t.Add("neutral_modes", Kind::kInteger);
  t.Add("states", Kind::kInteger);
  static constexpr const char* kMargins[] = {
      "gm_up",           "gm_up_db",     "w_gm_up_rad_s", "gm_down",        "gm_down_db",
      "w_gm_down_rad_s", "pm_deg",       "w_pm_rad_s",    "delay_margin_s", "disk_alpha",
      "disk_gm_low",     "disk_gm_high", "disk_pm_deg",   "w_disk_rad_s",   "ms",
      "w_ms_rad_s",      "mt",           "w_mt_rad_s"};
  if (!margins.empty()) {
    t.Add("loop", Kind::kText);
    for (const char* c : kMargins) t.Add(c, Kind::kNumber);
  }
  constexpr double kNone = std::numeric_limits<double>::quiet_NaN();
  std::vector<std::size_t> at(axes.size());
  for (std::size_t i = 0; i < grid.size(); ++i) {
    grid.Coordinates(i, at.data());
    std::vector<CsvColumn>& c = t.columns;
    for (std::size_t a = 0; a < axes.size(); ++a) {
      CsvTable::AppendValue(c[a], *axes[a].param, axes[a].values[at[a]]);
    }
    const ModeSummary& m = modes[i];
    std::size_t j = axes.size();
    // An untrusted linearisation leaves the right-most mode's columns empty.
    c[j++].texts.emplace_back(!m.trusted ? "untrusted" : m.stable ? "yes" : "no");
    for (double v : {m.rightmost_real, m.rightmost_hz, m.rightmost_damping}) {
      c[j++].numbers.push_back(m.trusted ? v : kNone);
    }
    c[j++].numbers.push_back(m.fastest);
    c[j++].numbers.push_back(m.neutral);
    c[j++].numbers.push_back(m.states);
    if (margins.empty()) continue;
    const LoopMargins& g = margins[i];
    const auto db = [](double k) { return 20.0 * std::log10(k); };
    c[j++].texts.emplace_back(loop);
    for (double v : {g.gm_up, db(g.gm_up), g.w_gm_up, g.gm_down, db(g.gm_down), g.w_gm_down,
                     g.pm_deg, g.w_pm, g.delay_margin, g.disk_alpha, g.disk_gm_low, g.disk_gm_high,
                     g.disk_pm_deg, g.w_disk, g.ms, g.w_ms, g.mt, g.w_mt}) {
      c[j++].numbers.push_back(v);
    }
  }
  return t;
}

std::string AnalyzeCsv(const SweepGrid& grid, const std::vector<ModeSummary>& modes,
                       const std::vector<LoopMargins>& margins, std::string_view loop) {
  return AnalyzeTable(grid, modes, margins, loop).Text();
}

namespace {

template <class List>
std::string Names(const List& list) {
  std::string names;
  for (const auto& item : list) names += (names.empty() ? "" : ", ") + std::string(item.name);
  return names;
}

Status NoLoop(std::string_view field, std::string_view name) {
  return Status::InvalidField(
      field, fmt::format("no loop named '{}' (the loops: {})", name, Names(LinearLoops())));
}

}  // namespace

Status ParseResponse(std::string_view text, ResponseSpec* out) {
  const std::size_t colon = text.find(':');
  if (colon == std::string_view::npos || text.find(':', colon + 1) != std::string_view::npos) {
    return Status::InvalidField("bode",
                                fmt::format("must be INPUT:OUTPUT or open:LOOP (got '{}')", text));
  }
  ResponseSpec r;
  r.from = text.substr(0, colon);
  r.to = text.substr(colon + 1);
  if (r.from == "open") {
    r.open = true;
    r.loop = FindLoop(r.to);
    if (r.loop < 0) return NoLoop("bode", r.to);
    const LoopInfo& l = LinearLoops()[static_cast<std::size_t>(r.loop)];
    r.input = static_cast<int>(l.input);
    r.output = static_cast<int>(l.output);
    r.unit.assign(1, '-');  // a ratio of one unit to itself
  } else {
    r.input = FindInput(r.from);
    if (r.input < 0) {
      return Status::InvalidField("bode", fmt::format("no input named '{}' (the inputs: {})",
                                                      r.from, Names(LinearInputs())));
    }
    r.output = FindOutput(r.to);
    if (r.output < 0) {
      return Status::InvalidField("bode", fmt::format("no output named '{}' (the outputs: {})",
                                                      r.to, Names(LinearOutputs())));
    }
    r.unit = fmt::format("{}/{}", LinearOutputs()[static_cast<std::size_t>(r.output)].unit,
                         LinearInputs()[static_cast<std::size_t>(r.input)].unit);
  }
  *out = std::move(r);
  return {};
}

Status ParseFrequencies(std::string_view text, std::vector<double>* out) {
  const auto bad = [&] {
    return Status::InvalidField(
        "frequencies",
        fmt::format("must be W_MIN:W_MAX:POINTS with 0 < W_MIN < W_MAX [rad/s] and 2 <= POINTS "
                    "<= 100000 (got '{}')",
                    text));
  };
  std::vector<std::string_view> parts;
  for (std::size_t start = 0;;) {
    const std::size_t colon = text.find(':', start);
    parts.push_back(text.substr(start, colon - start));
    if (colon == std::string_view::npos) break;
    start = colon + 1;
  }
  if (parts.size() != 3) return bad();
  double lo = 0.0, hi = 0.0, points = 0.0;
  if (!CsvNumber(parts[0], &lo).ok() || !CsvNumber(parts[1], &hi).ok() ||
      !CsvNumber(parts[2], &points).ok()) {
    return bad();
  }
  if (!(lo > 0.0) || !(hi > lo) || !std::isfinite(hi) || !(points >= 2.0) ||
      !(points <= 100000.0) || points != std::floor(points)) {
    return bad();
  }
  const auto n = static_cast<std::size_t>(points);
  out->resize(n);
  for (std::size_t i = 0; i < n; ++i) {
    (*out)[i] = lo * std::pow(hi / lo, static_cast<double>(i) / static_cast<double>(n - 1));
  }
  return {};
}

Status AnalyzeOptions::Validate() const {
  if (!(tolerance > 0.0) || !std::isfinite(tolerance)) {
    return Status::InvalidField("tolerance",
                                fmt::format("must be a positive number (got {})", tolerance));
  }
  if (!margins.empty() && FindLoop(margins) < 0) return NoLoop("margins", margins);
  if (!bode.empty()) {
    ResponseSpec spec;
    if (Status s = ParseResponse(bode, &spec); !s.ok()) return s;
  }
  std::vector<double> w;
  return ParseFrequencies(frequencies, &w);
}

Status AnalyzeOptions::CheckAgainst(const Scenario& base) const {
  ResponseSpec spec;
  if (bode.empty() || !ParseResponse(bode, &spec).ok() || spec.open) return {};
  if (spec.input < static_cast<int>(port::kWindX) || spec.input > static_cast<int>(port::kWindZ)) {
    return {};
  }
  const WindParams& w = base.disturbance.wind;
  const bool beam = HasBeam(base.simulation.coupling);
  if (w.drag > 0.0 || (beam && w.beam_drag > 0.0)) return {};
  return Status::InvalidField(
      "bode", fmt::format("{} acts through disturbance.wind.drag{}, which {} 0 in this scenario: "
                          "set {} > 0",
                          spec.from, beam ? " and disturbance.wind.beam_drag" : "",
                          beam ? "are" : "is", beam ? "one" : "it"));
}

std::string ResponseCsv(const SweepGrid& grid, const ResponseSpec& spec,
                        const std::vector<double>& frequencies,
                        const std::vector<std::vector<std::complex<double>>>& responses) {
  using Kind = CsvColumn::Kind;
  const auto& axes = grid.axes();
  CsvTable t;
  for (const SweepAxis& axis : axes) t.AddValues(ColumnOf(*axis.param).Plain(), *axis.param);
  for (const char* c : {"from", "to", "unit"}) t.Add(c, Kind::kText);
  for (const char* c : {"w_rad_s", "magnitude", "magnitude_db", "phase_deg"}) {
    t.Add(c, Kind::kNumber);
  }
  std::vector<std::size_t> at(axes.size());
  for (std::size_t i = 0; i < grid.size(); ++i) {
    grid.Coordinates(i, at.data());
    double previous = 0.0;
    for (std::size_t f = 0; f < frequencies.size(); ++f) {
      std::vector<CsvColumn>& c = t.columns;
      for (std::size_t a = 0; a < axes.size(); ++a) {
        CsvTable::AppendValue(c[a], *axes[a].param, axes[a].values[at[a]]);
      }
      std::size_t j = axes.size();
      c[j++].texts.push_back(spec.from);
      c[j++].texts.push_back(spec.to);
      c[j++].texts.push_back(spec.unit);
      const std::complex<double> h = responses[i][f];
      // The phase unwrapped: the multiple of 360° nearest the previous frequency's.
      double phase = std::arg(h) * 180.0 / std::numbers::pi;
      if (f > 0) phase -= 360.0 * std::round((phase - previous) / 360.0);
      previous = phase;
      for (double v : {frequencies[f], std::abs(h), 20.0 * std::log10(std::abs(h)), phase}) {
        c[j++].numbers.push_back(v);
      }
    }
  }
  return t.Text();
}

namespace {

// A matrix as Octave reads it: rows separated by ';', every value to the last bit.
std::string OctaveMatrix(int rows, int cols, const std::function<double(int, int)>& at) {
  std::string m = "[";
  for (int i = 0; i < rows; ++i) {
    m += i == 0 ? "" : ";\n  ";
    for (int j = 0; j < cols; ++j) m += fmt::format("{}{:.17g}", j == 0 ? "" : " ", at(i, j));
  }
  return m + "]";
}

template <class List>
std::string OctaveNames(const List& names) {
  std::string s = "{";
  for (const auto& n : names) s += fmt::format("{}'{}'", s.size() > 1 ? ", " : "", n);
  return s + "}";
}

}  // namespace

std::string OctaveLoops(const SweepGrid& grid, const std::vector<LinearSystem>& systems) {
  std::vector<std::string_view> inputs, outputs;
  for (const PortInfo& p : LinearInputs()) inputs.push_back(p.name);
  for (const PortInfo& p : LinearOutputs()) outputs.push_back(p.name);
  std::string s =
      "% tandemtune analyze: the closed loop linearised at hover at each grid point,\n"
      "% dx/dt = A x + B u, y = C x + D u (docs/analysis.md). loops{k}.sys is ss(A, B, C, D) with\n"
      "% the names below; a loop broken at its command is\n"
      "%   L = -ss(A - B(:, i) * C(j, :), B(:, i), C(j, :), 0)\n"
      "% with i, j its input and output (breaks).\n"
      "if exist('OCTAVE_VERSION', 'builtin'), pkg load control; end\n";
  s += fmt::format("inputs = {};\n", OctaveNames(inputs));
  s += fmt::format("outputs = {};\n", OctaveNames(outputs));
  std::string units_in, units_out;
  for (const PortInfo& p : LinearInputs())
    units_in += fmt::format("{}'{}'", units_in.empty() ? "" : ", ", p.unit);
  for (const PortInfo& p : LinearOutputs())
    units_out += fmt::format("{}'{}'", units_out.empty() ? "" : ", ", p.unit);
  s += fmt::format("input_units = {{{}}};\noutput_units = {{{}}};\n", units_in, units_out);
  s += "breaks = struct('name', {";
  for (const LoopInfo& l : LinearLoops())
    s += fmt::format("{}'{}'", &l == LinearLoops().data() ? "" : ", ", l.name);
  s += "}, 'input', {";
  for (const LoopInfo& l : LinearLoops())
    s += fmt::format("{}{}", &l == LinearLoops().data() ? "" : ", ", static_cast<int>(l.input) + 1);
  s += "}, 'output', {";
  for (const LoopInfo& l : LinearLoops())
    s +=
        fmt::format("{}{}", &l == LinearLoops().data() ? "" : ", ", static_cast<int>(l.output) + 1);
  s += "});\nloops = {};\n";
  const auto& axes = grid.axes();
  std::vector<std::size_t> at(axes.size());
  for (std::size_t k = 0; k < systems.size(); ++k) {
    const LinearSystem& m = systems[k];
    grid.Coordinates(k, at.data());
    const std::size_t o = k + 1;
    for (std::size_t a = 0; a < axes.size(); ++a) {
      s += fmt::format("loops{{{}}}.{} = {:.17g};\n", o, ColumnOf(*axes[a].param).Plain(),
                       axes[a].values[at[a]]);
    }
    s += fmt::format("loops{{{}}}.states = {};\n", o, OctaveNames(m.state_names));
    s += fmt::format("loops{{{}}}.A = {};\n", o,
                     OctaveMatrix(m.states, m.states, [&](int i, int j) { return m.A(i, j); }));
    s += fmt::format("loops{{{}}}.B = {};\n", o,
                     OctaveMatrix(m.states, m.inputs, [&](int i, int j) { return m.B(i, j); }));
    s += fmt::format("loops{{{}}}.C = {};\n", o,
                     OctaveMatrix(m.outputs, m.states, [&](int i, int j) { return m.C(i, j); }));
    s += fmt::format("loops{{{}}}.D = {};\n", o,
                     OctaveMatrix(m.outputs, m.inputs, [&](int i, int j) { return m.D(i, j); }));
    s += fmt::format(
        "loops{{{0}}}.sys = ss(loops{{{0}}}.A, loops{{{0}}}.B, loops{{{0}}}.C, loops{{{0}}}.D, "
        "'inputname', inputs, 'outputname', outputs, 'statename', loops{{{0}}}.states);\n",
        o);
  }
  return s;
}

AnalyzeJobResult RunAnalyzeJob(const GridJob& job, const AnalyzeOptions& options,
                               const JobContext& context) {
  AnalyzeJobResult r;
  ProgressSink* progress = context.progress;
  if (progress != nullptr) progress->Begin("analyze", job.grid.size(), 0, "points");
  const auto start = std::chrono::steady_clock::now();
  r.modes = AnalyzeGrid(
      job.base, job.grid, options.tolerance, context.threads,
      [&](std::size_t) {
        if (progress != nullptr) progress->Advance();
      },
      context.stop);
  if (progress != nullptr) progress->End();
  r.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  if (r.modes.empty()) return r;
  // The loops linearised with their inputs and outputs, where asked.
  const bool margins = !options.margins.empty(), bode = !options.bode.empty();
  if (margins || bode || options.keep_systems) {
    ResponseSpec spec;
    // Both parse: the front end validated the options (AnalyzeOptions::Validate).
    if (bode && (!ParseResponse(options.bode, &spec).ok() ||
                 !ParseFrequencies(options.frequencies, &r.frequencies).ok())) {
      return AnalyzeJobResult{};
    }
    const int loop = margins ? FindLoop(options.margins) : -1;
    const std::size_t points = job.grid.size();
    if (margins) r.margins.resize(points);
    if (bode) r.responses.resize(points);
    if (options.keep_systems) r.systems.resize(points);
    if (progress != nullptr) progress->Begin("linearise", points, 0, "points");
    std::mutex lock;
    const auto size = static_cast<long>(points);
#pragma omp parallel for schedule(dynamic) num_threads(context.threads)
    for (long p = 0; p < size; ++p) {
      if (context.stop.stop_requested()) continue;
      const auto i = static_cast<std::size_t>(p);
      const Scenario s = job.grid.ScenarioAt(job.base, i);
      LinearSystem system =
          LinearizeAtHover(BuildModel(s), s.disturbance.wind.drag, s.disturbance.wind.beam_drag);
      // The library's loops have no direct term (D_LL = 0): their commands are read before their
      // inputs are added, so OpenLoop breaks every one of them.
      if (margins) {
        FrequencyResponse l;
        if (FrequencyResponse::OpenLoop(system, LinearLoops()[static_cast<std::size_t>(loop)], &l)
                .ok()) {
          r.margins[i] = Margins(l);
        }
      }
      if (bode) {
        FrequencyResponse h;
        bool made = true;
        if (spec.open) {
          const LoopInfo& broken = LinearLoops()[static_cast<std::size_t>(spec.loop)];
          made = FrequencyResponse::OpenLoop(system, broken, &h).ok();
        } else {
          h = FrequencyResponse(system, spec.input, spec.output);
        }
        if (made) {
          r.responses[i].resize(r.frequencies.size());
          for (std::size_t f = 0; f < r.frequencies.size(); ++f) {
            r.responses[i][f] = h.At(r.frequencies[f]);
          }
        }
      }
      if (options.keep_systems) r.systems[i] = std::move(system);
      if (progress != nullptr) {
        const std::lock_guard<std::mutex> hold(lock);
        progress->Advance();
      }
    }
    if (progress != nullptr) progress->End();
    if (context.stop.stop_requested()) return AnalyzeJobResult{};
    if (bode) r.response_csv = ResponseCsv(job.grid, spec, r.frequencies, r.responses);
  }
  r.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  r.csv = AnalyzeCsv(job.grid, r.modes, r.margins, options.margins);
  r.stability = Summarize(r.modes);
  r.states = r.modes[0].states;
  return r;
}

std::string AnalyzeDoneLine(const GridJob& job, const AnalyzeJobResult& r, int threads,
                            const std::string& out) {
  return fmt::format(
      "analyze: {} points of {} states in {:.3f} s with {} threads: {} stable{}, right-most "
      "real part {:.4g} 1/s at worst; wrote {}\n",
      job.grid.size(), r.states, r.wall_s, threads, r.stability.stable,
      r.stability.untrusted > 0
          ? fmt::format(", {} untrusted (a degenerate linearisation: see the csv)",
                        r.stability.untrusted)
          : "",
      r.stability.worst_real, EchoPath(out));
}

}  // namespace tandemtune
