// The C++ half of the Python module `tandemtune` (docs/python.md): the scenario and the fitted
// schedule as classes, and the pipeline's jobs as functions that run with the GIL released. The
// Python half (tandemtune/__init__.py) turns its arguments and results into Python's idioms.
//
// Every job runs on a worker thread while the calling thread waits with the GIL released; every
// 50 ms it takes the GIL back to let Python handle signals (Ctrl-C: the job is stopped and
// KeyboardInterrupt raised) and to call the progress callback. Python code therefore only ever runs
// on the thread that called, and other Python threads run while a job does.
#include <fmt/format.h>
#include <omp.h>
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <chrono>
#include <condition_variable>
#include <exception>
#include <mutex>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include "tandemtune/core/scenario_schema.hpp"
#include "tandemtune/core/scenario_yaml.hpp"
#include "tandemtune/core/simulator.hpp"
#include "tandemtune/core/text.hpp"
#include "tandemtune/core/uncertainty.hpp"
#include "tandemtune/core/version.hpp"
#include "tandemtune/engine/analyze.hpp"
#include "tandemtune/engine/csv_tables.hpp"
#include "tandemtune/engine/file_io.hpp"
#include "tandemtune/engine/fit_schedule.hpp"
#include "tandemtune/engine/grid_request.hpp"
#include "tandemtune/engine/jobs.hpp"
#include "tandemtune/engine/timeseries.hpp"
#include "tandemtune/fit/exporters.hpp"
#include "tandemtune/fit/model_json.hpp"
#include "tandemtune/fit/ts_fit.hpp"
#include "tandemtune/optimize/sweep.hpp"
#include "tandemtune/studies/calibrate.hpp"

namespace py = pybind11;

namespace tandemtune::python {
namespace {

// Every message the module raises is one printable line, as on the command line: control
// characters escaped (a raw ESC or newline from a key or a path), and nothing cut at a NUL, since
// pybind11 hands a message over as a C string.
// The module's names of the fields the libraries name (text.hpp's Field): its keywords, which
// are the fields themselves but for a flag the keyword sets.
const Spellings& Keywords() {
  static const Spellings kKeywords = {{"keep_at_bound", "keep_at_bound=True"},
                                      {"xtol_abs", "xtol"},
                                      {"ftol_abs", "ftol"},
                                      {"table_gains", "gains"}};
  return kKeywords;
}
std::vector<std::string> Spelled(std::vector<std::string> texts) {
  for (std::string& t : texts) t = Keywords().Spell(t);
  return texts;
}

py::value_error ValueError(std::string_view message) {
  return py::value_error(OneLine(Keywords().Spell(message)));
}
py::key_error KeyError(std::string_view message) {
  return py::key_error(OneLine(Keywords().Spell(message)));
}
py::type_error TypeError(std::string_view message) {
  return py::type_error(OneLine(message));
}
// OSError(errno, message): Python makes it the errno's subclass (FileNotFoundError, …).
[[noreturn]] void RaiseOSError(int error, std::string_view message) {
  PyObject* e = PyObject_CallFunction(PyExc_OSError, "is", error, OneLine(message).c_str());
  PyErr_SetObject(reinterpret_cast<PyObject*>(Py_TYPE(e)), e);
  Py_XDECREF(e);
  throw py::error_already_set();
}
// The errno of a path that cannot be read: stat's, else open's for reading (without opening).
int ReadErrno(const std::string& path) {
  struct stat st {};
  if (::stat(path.c_str(), &st) != 0) return errno;
  if (::access(path.c_str(), R_OK) != 0) return errno;
  return EIO;
}

// ---------------------------------------------------------------------------------------------
// Running a job off the interpreter.

// Progress as the job reports it (from any of its threads, one at a time), read by the poller.
class PolledProgress final : public ProgressSink {
 public:
  struct Stage {
    std::string label;
    std::size_t done = 0, total = 0;
  };
  void Begin(std::string_view label, std::size_t total, std::size_t done,
             std::string_view /*unit*/) override {
    const std::lock_guard<std::mutex> hold(lock_);
    // The CLI pads its labels to align its bars ("sweep "); Python's get them bare.
    const std::size_t end = label.find_last_not_of(' ');
    current_ = {std::string(label.substr(0, end == std::string_view::npos ? 0 : end + 1)), done,
                total};
    active_ = true;
    ++version_;
  }
  void Advance() override {
    const std::lock_guard<std::mutex> hold(lock_);
    ++current_.done;
    ++version_;
  }
  void End() override {
    const std::lock_guard<std::mutex> hold(lock_);
    finished_.push_back(current_);  // reported even when the next stage begins before a poll
    active_ = false;
    ++version_;
  }
  // The stages to report since the last call: finished ones, then the current one if it moved.
  std::vector<Stage> Take() {
    const std::lock_guard<std::mutex> hold(lock_);
    std::vector<Stage> out;
    out.swap(finished_);
    if (active_ && version_ != reported_) out.push_back(current_);
    reported_ = version_;
    return out;
  }

 private:
  std::mutex lock_;
  Stage current_;
  std::vector<Stage> finished_;
  bool active_ = false;
  std::size_t version_ = 0, reported_ = 0;
};

int Threads(std::optional<int> threads) {
  if (!threads) return omp_get_max_threads();
  if (*threads < 1 || *threads > 1024) {
    throw ValueError(
        fmt::format("threads: must be a whole number from 1 to 1024 (got {})", *threads));
  }
  return *threads;
}

// Runs work(context) on a worker thread; see the file's comment. `progress` is None or a callable
// (stage: str, done: int, total: int).
template <class Work>
auto RunJob(int threads, const py::object& progress, Work&& work)
    -> decltype(work(std::declval<const JobContext&>())) {
  using Result = decltype(work(std::declval<const JobContext&>()));
  std::atomic<bool> stop{false};
  PolledProgress sink;
  JobContext context;
  context.threads = threads;
  context.progress = &sink;
  context.stop = StopToken(&stop);

  std::optional<Result> result;
  std::exception_ptr failure;
  std::mutex lock;
  std::condition_variable finished_cv;
  bool finished = false;
  std::thread worker;
  {
    py::gil_scoped_release release;
    worker = std::thread([&] {
      try {
        result.emplace(work(context));
      } catch (...) {
        failure = std::current_exception();
      }
      const std::lock_guard<std::mutex> hold(lock);
      finished = true;
      finished_cv.notify_all();
    });
  }
  const auto report = [&] {
    if (progress.is_none()) return;
    for (const PolledProgress::Stage& s : sink.Take()) progress(s.label, s.done, s.total);
  };
  std::optional<py::error_already_set> python_error;
  for (;;) {
    bool done = false;
    {
      py::gil_scoped_release release;
      std::unique_lock<std::mutex> hold(lock);
      done = finished_cv.wait_for(hold, std::chrono::milliseconds(50), [&] { return finished; });
    }
    try {
      if (PyErr_CheckSignals() != 0) throw py::error_already_set();
      report();
    } catch (py::error_already_set& e) {  // Ctrl-C, or the callback raised: stop the job
      python_error.emplace(std::move(e));
      stop = true;
      break;
    }
    if (done) break;
  }
  {
    py::gil_scoped_release release;
    worker.join();
  }
  if (python_error) throw std::move(*python_error);
  if (failure) std::rethrow_exception(failure);
  return std::move(*result);
}

// ---------------------------------------------------------------------------------------------
// The scenario.

const ParameterInfo& Parameter(std::string_view key) {
  const ParameterInfo* p = FindParameter(key);
  if (p == nullptr) throw KeyError(fmt::format("{}: unknown parameter", Echo(key)));
  return *p;
}

py::object GetValue(const Scenario& s, const std::string& key) {
  const ParameterInfo& p = Parameter(key);
  const double v = p.get(s);
  switch (p.type) {
    case ParamType::kInteger:
      return py::int_(static_cast<long long>(v));
    case ParamType::kChoice:
      return py::str(std::string(p.Choices()[static_cast<std::size_t>(v)]));
    case ParamType::kReal:
      break;
  }
  return py::float_(v);
}

// A Python value as the text a scenario file or --set would give.
std::string ValueText(const ParameterInfo& p, const py::handle& value) {
  if (py::isinstance<py::bool_>(value)) {
    throw TypeError(fmt::format("{}: expected a number{}, got a bool", p.key,
                                p.type == ParamType::kChoice ? " or a name" : ""));
  }
  const bool is_str = py::isinstance<py::str>(value);
  if (p.type == ParamType::kChoice) {
    if (is_str) return value.cast<std::string>();
    throw TypeError(fmt::format("{}: expected a name (one of {}), got {}", p.key, RangeText(p),
                                py::str(value.get_type().attr("__name__")).cast<std::string>()));
  }
  if (is_str) {
    throw TypeError(fmt::format("{}: expected a number, got str", p.key));
  }
  if (py::isinstance<py::int_>(value)) return py::str(value).cast<std::string>();
  if (PyFloat_Check(value.ptr()) != 0 || PyNumber_Check(value.ptr()) != 0) {
    // repr() of a float is its shortest round-trip text; numpy scalars convert through float.
    return py::repr(py::float_(py::reinterpret_borrow<py::object>(value))).cast<std::string>();
  }
  throw TypeError(fmt::format("{}: expected a number, got {}", p.key,
                              py::str(value.get_type().attr("__name__")).cast<std::string>()));
}

// Sets `key`; a bad value raises ValueError "<key>: must be > 0 (got -1)" (the CLI's --set says
// the same after "--set "), named `name` instead of the key when given (a keyword argument).
void SetValue(Scenario& s, const std::string& key, const py::handle& value,
              const std::string& name = "") {
  const ParameterInfo& p = Parameter(key);
  std::string problem = ApplyOverride(key, ValueText(p, value), &s);
  if (problem.empty()) return;
  if (!name.empty()) problem = name + problem.substr(problem.find(": "));
  throw ValueError(problem);
}

void CheckScenario(const Scenario& s) {
  if (std::string p = Validate(s); !p.empty()) throw ValueError("scenario: " + p);
}

Scenario FromYaml(const std::string& text, const std::string& name) {
  Scenario s;
  if (std::string p = ApplyScenarioYaml(text, &s); !p.empty()) {
    throw ValueError(name.empty() ? p : fmt::format("{}: {}", name, p));
  }
  return s;
}

py::dict Schema() {
  py::dict out;
  const Scenario defaults;
  for (const ParameterInfo& p : ScenarioParameters()) {
    py::dict d;
    d["unit"] = std::string(p.unit);
    d["description"] = std::string(p.description);
    d["type"] = p.type == ParamType::kReal      ? "real"
                : p.type == ParamType::kInteger ? "integer"
                                                : "choice";
    d["lower"] = p.lower;
    d["upper"] = p.upper;
    d["lower_open"] = p.lower_open;
    d["upper_open"] = p.upper_open;
    d["range"] = RangeText(p);
    const auto names = p.Choices();
    std::vector<std::string> choices(names.begin(), names.end());
    d["choices"] = choices;
    d["default"] = GetValue(defaults, std::string(p.key));
    out[py::str(std::string(p.key))] = d;
  }
  return out;
}

// ---------------------------------------------------------------------------------------------
// One run.

// The series of a run, shown to numpy without a copy.
struct Series {
  std::vector<double> t, values;
  std::vector<std::string> names;
  std::string csv;
};

py::dict MetricsDict(const Metrics& m) {
  py::dict d;
  d["peak_abs"] = m.peak_abs;
  d["max"] = m.max;
  d["min"] = m.min;
  d["rms"] = m.rms;
  d["iae"] = m.iae;
  d["final"] = m.final_value;
  if (!std::isnan(m.effort)) d["effort"] = m.effort;
  if (!std::isnan(m.tilt)) d["tilt"] = m.tilt;
  return d;
}

py::dict SimulateFn(const Scenario& scenario, const py::object& progress) {
  CheckScenario(scenario);
  struct Out {
    RunResult run;
    std::optional<PointResult> samples;
    Series series;
    std::string report;
  };
  Out out = RunJob(1, progress, [&](const JobContext& context) {
    Out o;
    const Model model = BuildModel(scenario);
    Workspace workspace;
    TimeSeriesRecorder recorder(model, scenario.simulation);
    const auto start = std::chrono::steady_clock::now();
    o.run = Simulate(model, scenario.simulation, workspace, &recorder, context.stop);
    const double wall =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    if (o.run.status == RunStatus::kStopped) return o;
    o.report = RunReport(scenario, o.run, wall);
    if (IsMonteCarlo(scenario)) {
      o.samples = EvaluateSamples(scenario, o.run, workspace, context.stop);
    }
    o.series.t = recorder.t();
    o.series.values = recorder.values();
    for (const SignalInfo& s : model.layout->signals()) o.series.names.emplace_back(s.name);
    o.series.csv = recorder.Csv();
    return o;
  });
  py::dict d;
  d["status"] = ToString(out.run.status);
  d["reason"] = std::string(out.run.reason);
  d["metrics"] = MetricsDict(out.run.metrics);
  d["report"] = out.report;
  d["end_time"] = out.run.end_time;
  d["steps"] = out.run.stats.steps;
  d["rhs_evals"] = out.run.stats.rhs_evals;
  if (out.samples) {
    const PointResult& p = *out.samples;
    py::dict mc;
    mc["samples"] = p.samples;
    mc["samples_ok"] = p.samples_ok;
    mc["mean"] = p.sample_mean;
    mc["median"] = p.sample_median;
    mc["p95"] = p.sample_p95;
    mc["worst"] = p.sample_worst;
    mc["objective"] = p.objective;
    mc["objective_kind"] = ToString(scenario.tuning.objective);
    mc["first_failed_sample"] = p.first_failed_sample;
    mc["first_failure"] = p.first_failure != nullptr ? std::string(p.first_failure) : "";
    d["monte_carlo"] = mc;
  } else {
    d["monte_carlo"] = py::none();
  }
  d["series"] = py::cast(std::move(out.series));
  return d;
}

// ---------------------------------------------------------------------------------------------
// The grid jobs.

struct GridArgs {
  std::optional<std::string> by, masses, pz;
  std::vector<std::string> gain, sweeps;
};

// `r` holds what the job expects beyond the arguments (a validation's: PrepareValidation).
GridJob PrepareJob(const Scenario& base, const GridArgs& a, bool table,
                   std::vector<std::string>* warnings, GridRequest r = {}) {
  CheckScenario(base);
  GridJob job;
  job.base = base;
  r.by = a.by;
  r.masses = a.masses;
  r.pz = a.pz;
  r.gain = a.gain;
  r.sweeps = a.sweeps;
  r.table = table;
  if (Status s = MakeRequestedGrid(base, r, &job.grid, warnings); !s.ok()) {
    const std::string& p = s.message();
    // The grid's message, as the CLI's; an unknown key raises KeyError, as everywhere in the
    // module, a bad value ValueError.
    const auto unknown = [](const std::string& text) {
      return FindParameter(text.substr(0, text.find('='))) == nullptr;
    };
    bool key = a.by && unknown(*a.by);
    for (const std::string& g : a.gain) key = key || unknown(g);
    for (const std::string& g : a.sweeps) key = key || unknown(g);
    if (key) throw KeyError(p);
    throw ValueError(p);
  }
  return job;
}

RefineOptions Refine(std::optional<double> xtol, std::optional<double> ftol,
                     std::optional<int> max_evals) {
  RefineOptions r;
  r.xtol_abs = xtol.value_or(r.xtol_abs);
  r.ftol_abs = ftol.value_or(r.ftol_abs);
  r.max_evals = max_evals.value_or(r.max_evals);
  if (std::string problem = r.Validate(); !problem.empty()) throw ValueError(problem);
  return r;
}

py::dict SummaryDict(const JobSummary& s, int threads) {
  py::dict d;
  d["threads"] = threads;
  d["done"] = s.done;
  d["total"] = s.total;
  d["rhs_evals"] = s.rhs_evals;
  d["refine_evals"] = s.refine_evals;
  d["sweep_wall_s"] = s.sweep_wall_s;
  d["refine_wall_s"] = s.refine_wall_s;
  d["wall_s"] = s.wall_s;
  return d;
}

py::dict SweepFn(const Scenario& base, const GridArgs& a, std::optional<int> threads_arg,
                 const py::object& progress) {
  std::vector<std::string> warnings;
  const GridJob job = PrepareJob(base, a, false, &warnings);
  const int threads = Threads(threads_arg);
  SweepJobResult r = RunJob(threads, progress, [&](const JobContext& c) {
    MemoryStore store;
    return RunSweepJob(job, store, c);
  });
  warnings.insert(warnings.end(), r.summary.warnings.begin(), r.summary.warnings.end());
  py::dict d;
  d["csv"] = std::move(r.csv);
  d["summary"] = SummaryDict(r.summary, threads);
  d["warnings"] = Spelled(std::move(warnings));
  return d;
}

py::dict TableFn(const Scenario& base, const GridArgs& a, std::optional<double> xtol,
                 std::optional<double> ftol, std::optional<int> max_evals,
                 std::optional<int> threads_arg, const py::object& progress) {
  std::vector<std::string> warnings;
  const GridJob job = PrepareJob(base, a, true, &warnings);
  const RefineOptions refine = Refine(xtol, ftol, max_evals);
  const int threads = Threads(threads_arg);
  TableJobResult r = RunJob(threads, progress, [&](const JobContext& c) {
    MemoryStore store;
    return RunTableJob(job, refine, store, c);
  });
  warnings.insert(warnings.end(), r.summary.warnings.begin(), r.summary.warnings.end());
  py::dict d;
  d["csv"] = std::move(r.csv);
  d["sweep_csv"] = std::move(r.sweep_csv);
  d["summary"] = SummaryDict(r.summary, threads);
  d["warnings"] = Spelled(std::move(warnings));
  return d;
}

py::dict AnalyzeFn(const Scenario& base, const GridArgs& a, double tolerance,
                   std::optional<int> threads_arg, const py::object& progress) {
  AnalyzeOptions options;
  options.tolerance = tolerance;
  if (Status s = options.Validate(); !s.ok()) throw ValueError(s.message());
  std::vector<std::string> warnings;
  const GridJob job = PrepareJob(base, a, false, &warnings);
  const int threads = Threads(threads_arg);
  const AnalyzeJobResult out = RunJob(
      threads, progress, [&](const JobContext& c) { return RunAnalyzeJob(job, options, c); });
  py::dict d;
  d["csv"] = out.csv;
  d["points"] = job.grid.size();
  d["stable"] = out.stability.stable;
  d["untrusted"] = out.stability.untrusted;
  d["worst_real"] = out.stability.worst_real;
  d["states"] = out.states;
  d["wall_s"] = out.wall_s;
  d["warnings"] = Spelled(std::move(warnings));
  return d;
}

// ---------------------------------------------------------------------------------------------
// The fitted schedule.

ScheduleSet SetFromText(const std::string& text, const std::string& name) {
  ScheduleSet set;
  if (std::string p = SetFromJson(text, &set); !p.empty()) {
    throw ValueError(name.empty() ? p : fmt::format("{}: {}", name, p));
  }
  return set;
}

// The schedule at every value of `x` (any shape): that shape, then one axis per gain when the set
// has several.
py::array_t<double> Evaluate(const ScheduleSet& set, const py::array_t<double>& x) {
  const py::buffer_info in = x.request();
  std::vector<py::ssize_t> shape(in.shape.begin(), in.shape.end());
  const std::size_t gains = set.gains.size();
  if (gains > 1) shape.push_back(static_cast<py::ssize_t>(gains));
  py::array_t<double> out(shape);
  const auto n = static_cast<std::size_t>(x.size());
  py::array_t<double, py::array::c_style | py::array::forcecast> flat(x);
  const double* src = flat.data();
  double* dst = out.mutable_data();
  {
    py::gil_scoped_release release;
    for (std::size_t i = 0; i < n; ++i) {
      for (std::size_t g = 0; g < gains; ++g) dst[i * gains + g] = set.gains[g].Evaluate(src[i]);
    }
  }
  return out;
}

py::dict FitReportDict(const ScheduleModel& m) {
  py::dict d;
  d["form"] = ToString(m.Spec());
  d["points"] = m.fit.points;
  d["rmse"] = m.fit.rmse;
  d["max_abs_error"] = m.fit.max_abs_error;
  d["loo_rmse"] = m.fit.loo_rmse;
  d["loo_method"] = m.fit.loo_method;
  d["iterations"] = m.fit.iterations;
  d["starts"] = m.fit.starts;
  d["termination"] = m.fit.termination;
  d["rules"] = m.rules.size();
  d["parameters"] = m.Parameters();
  return d;
}

py::dict FitFn(const std::string& table_text, const std::string& table_name,
               const std::string& form, std::optional<int> rules, const std::string& membership,
               std::optional<int> restarts, std::optional<double> smoothing_arg,
               const std::string& loo, const Scenario* scenario, const std::string& scenario_name,
               bool keep_at_bound, const py::object& progress) {
  FitScheduleRequest request;
  if (std::string p = ParseLooMethod(loo, &request.options.loo); !p.empty()) {
    throw ValueError("loo: " + p);
  }
  if (std::string p = ParseMembershipMode(membership, &request.options.membership); !p.empty()) {
    throw ValueError("membership: " + p);
  }
  const double smoothing = smoothing_arg.value_or(request.options.smoothing);
  if (!(smoothing >= 0) || !std::isfinite(smoothing)) {
    throw ValueError(fmt::format("smoothing: must be >= 0 (got {})", smoothing));
  }
  if (std::string p = ParseFormSpec(form, &request.form); !p.empty()) {
    throw ValueError("form: " + p);
  }
  request.options.rules = rules.value_or(request.options.rules);
  request.options.restarts = restarts.value_or(request.options.restarts);
  request.options.smoothing = smoothing;
  request.table_file = table_name;
  request.table_text = table_text;
  if (scenario != nullptr) {
    CheckScenario(*scenario);
    request.scenario = scenario;
    request.scenario_file = scenario_name;
  }
  request.keep_at_bound = keep_at_bound;
  FitScheduleResult r = RunJob(1, progress, [&](const JobContext& c) {
    request.progress = c.progress;
    return FitSchedule(request);
  });
  // The library names the fit's options as the CLI's flags do ("--rules: ..."); Python's keywords
  // have no dashes.
  if (!r.error.empty()) throw ValueError(r.error);
  py::dict d;
  d["set"] = std::move(r.set);
  d["warnings"] = Spelled(std::move(r.warnings));
  return d;
}

py::dict ValidateFn(const ScheduleSet& set, const std::string& model_name, const Scenario& base,
                    const GridArgs& a, const py::object& fixed_arg, std::optional<double> xtol,
                    std::optional<double> ftol, std::optional<int> max_evals,
                    std::optional<int> threads_arg, const py::object& progress) {
  if (set.gains.size() != 1) {
    throw ValueError(fmt::format("{}: validate takes a model of one gain (this one has {})",
                                 model_name, set.gains.size()));
  }
  const ScheduleModel& model = set.gains[0];
  const ParameterInfo* gain = FindParameter(model.output_key);
  ValidateOptions options;
  std::optional<std::string> fixed_text;
  if (!fixed_arg.is_none() && gain != nullptr) fixed_text = ValueText(*gain, fixed_arg);
  GridRequest grid;
  if (Status s = PrepareValidation(set, fixed_text, &grid, &options); !s.ok()) {
    throw ValueError(s.message());  // also checks the model's keys
  }
  options.refine = Refine(xtol, ftol, max_evals);
  options.values_label = a.by ? "by" : "masses";
  std::vector<std::string> warnings;
  const GridJob job = PrepareJob(base, a, true, &warnings, grid);
  if (std::string w = DesignPointWarning(model, job.base); !w.empty()) {
    warnings.push_back(w);
  }
  const int threads = Threads(threads_arg);
  std::string error;
  ValidateJobResult r = RunJob(threads, progress, [&](const JobContext& c) {
    MemoryStore store;
    return RunValidateJob(job, ScheduleSet{{model}}, options, store, c, &error);
  });
  if (!error.empty()) throw ValueError(fmt::format("{}: {}", model_name, error));
  warnings.insert(warnings.end(), r.summary.warnings.begin(), r.summary.warnings.end());
  py::dict d;
  d["csv"] = std::move(r.csv);
  d["verdict"] = std::move(r.verdict);
  d["summary"] = SummaryDict(r.summary, threads);
  d["acceptance"] = AcceptanceJson(r.acceptance);
  d["warnings"] = Spelled(std::move(warnings));
  return d;
}

// A number for nan_output: a float, an int or a numpy scalar, not a bool or a string.
double NanOutputValue(const py::handle& value, const std::string& what) {
  if (py::isinstance<py::bool_>(value) || py::isinstance<py::str>(value) ||
      !(PyFloat_Check(value.ptr()) != 0 || PyNumber_Check(value.ptr()) != 0)) {
    throw TypeError(fmt::format("{}: expected a number, got {}", what,
                                py::str(value.get_type().attr("__name__")).cast<std::string>()));
  }
  return py::float_(py::reinterpret_borrow<py::object>(value)).cast<double>();
}

py::dict ExportFn(const ScheduleSet& set, const std::vector<std::string>& kinds,
                  const std::optional<std::string>& name, bool single_precision,
                  const py::object& nan_output) {
  ExportOptions options;
  options.single_precision = single_precision;
  if (name) {
    options.name = *name;
    if (std::string p = options.Check(); !p.empty()) throw ValueError(p);
  } else {
    options.name = DefaultScheduleName(set);
  }
  // nan_output: one number (a model of one gain) or {gain key: number}, checked by the library as
  // the CLI's --nan-output is.
  std::vector<NanOutputArg> nan_outputs;
  if (py::isinstance<py::dict>(nan_output)) {
    for (const auto& [key, value] : nan_output.cast<py::dict>()) {
      if (!py::isinstance<py::str>(key)) {
        throw TypeError("nan_output: expected {gain key: number}, a key is no str");
      }
      const std::string k = key.cast<std::string>();
      nan_outputs.push_back({k, NanOutputValue(value, "nan_output[" + k + "]")});
    }
  } else if (!nan_output.is_none()) {
    nan_outputs.push_back({"", NanOutputValue(nan_output, "nan_output")});
  }
  if (std::string p = SetNanOutputs(set, nan_outputs, "nan_output", &options); !p.empty()) {
    throw ValueError(p);
  }
  py::dict d;
  for (const std::string& kind : kinds) {
    if (kind == "fis") {
      if (std::string p = FisUnsupported(set); !p.empty()) throw ValueError("fis: " + p);
    }
    d[py::str(kind)] = kind == "header" ? ExportCppHeader(set, options)
                       : kind == "fis"  ? ExportFis(set, options)
                                        : ExportFll(set, options);
  }
  return d;
}

// ---------------------------------------------------------------------------------------------
// Calibration.

struct TargetArg {
  std::string kind, file, text;
  double weight = 1.0;
};

py::dict CalibrateFn(const Scenario& base, const std::vector<TargetArg>& targets,
                     const std::vector<std::string>& params, int starts, int max_iterations,
                     double step, const std::string& gains, std::optional<int> threads_arg,
                     const py::object& progress) {
  CheckScenario(base);
  CalibrationOptions options;
  options.starts = starts;
  options.max_iterations = max_iterations;
  options.step = step;
  if (std::string p = options.ValidateSearch(); !p.empty()) throw ValueError(p);
  if (params.empty()) throw ValueError("params: give at least one KEY=LO:HI");
  for (const std::string& text : params) {
    CalibrationParam p;
    if (std::string e = ParseCalibrationParam(text, &p); !e.empty()) {
      throw ValueError("params " + e);
    }
    for (const CalibrationParam& q : options.params) {
      if (q.param == p.param) {
        throw ValueError(fmt::format("params: {} is given twice", p.param->key));
      }
    }
    options.params.push_back(p);
  }
  if (targets.empty()) throw ValueError("targets: give at least one target");
  for (const TargetArg& t : targets) {
    TargetKind kind = TargetKind::kSweep;
    if (t.kind == "table") {
      kind = TargetKind::kTable;
    } else if (t.kind == "timeseries") {
      kind = TargetKind::kTimeSeries;
    } else if (t.kind != "sweep") {
      throw ValueError(fmt::format(
          "targets: the kind must be sweep, table or timeseries (got '{}')", Echo(t.kind)));
    }
    if (std::string e = CheckCalibrationWeight(t.weight); !e.empty()) {
      throw ValueError(fmt::format("targets {}: the weight {}", t.kind, e));
    }
    CalibrationTarget target;
    if (std::string p = ParseCalibrationTarget(kind, t.file, t.text, t.weight, base, &target);
        !p.empty()) {
      throw ValueError(p);
    }
    options.targets.push_back(std::move(target));
  }
  std::vector<std::string> warnings;
  if (Status s = ParseAxisText("gains", *FindParameter("follower.p_z"), gains, &options.table_gains,
                               &warnings);
      !s.ok()) {
    throw ValueError(s.message());
  }
  const int threads = Threads(threads_arg);
  CalibrationResult r =
      RunJob(threads, progress, [&](const JobContext& c) { return Calibrate(base, options, c); });
  if (!r.error.empty()) throw ValueError(r.error);
  py::dict d;
  py::dict estimate, standard_error;
  std::vector<std::string> keys;
  for (std::size_t j = 0; j < options.params.size(); ++j) {
    const std::string key(options.params[j].param->key);
    keys.push_back(key);
    estimate[py::str(key)] = r.estimate[j];
    standard_error[py::str(key)] = r.standard_error[j];
  }
  d["params"] = keys;
  d["estimate"] = estimate;
  d["standard_error"] = standard_error;
  d["correlation"] = r.correlation;
  d["singular_values"] = r.singular_values;
  d["identifiability"] = r.identifiability;
  d["cost"] = r.cost;
  d["initial_cost"] = r.initial_cost;
  d["per_target_rms"] = r.per_target_rms;
  d["evaluations"] = r.evaluations;
  d["iterations"] = r.iterations;
  d["termination"] = r.termination;
  d["residuals_csv"] = ResidualsCsv(options, r);
  d["profile_csv"] = ProfileCsv(options, r);
  d["report"] = CalibrationReport(base, options, r, {});
  d["scenario_yaml"] = ScenarioToYaml(r.calibrated);
  d["scenario"] = r.calibrated;
  d["warnings"] = Spelled(std::move(warnings));
  return d;
}

}  // namespace
}  // namespace tandemtune::python

PYBIND11_MODULE(_tandemtune, m) {
  using namespace tandemtune;
  using namespace tandemtune::python;
  m.doc() = "tandemtune's C++ core; use the package `tandemtune` (docs/python.md).";
  SilenceSolverLogging();  // Ceres reports through the fit's summary, not on stderr
  m.attr("__version__") = std::string(kVersion);

  py::class_<Series>(m, "_Series")
      .def_readonly("names", &Series::names)
      .def_readonly("csv", &Series::csv)
      .def("t",
           [](py::object self) {
             const Series& s = self.cast<const Series&>();
             return py::array_t<double>({static_cast<py::ssize_t>(s.t.size())}, s.t.data(), self);
           })
      .def("values", [](py::object self) {
        const Series& s = self.cast<const Series&>();
        const auto rows = static_cast<py::ssize_t>(s.t.size());
        const auto cols = static_cast<py::ssize_t>(s.names.size());
        py::array_t<double> a({rows, cols}, s.values.data(), self);
        a.attr("setflags")(py::arg("write") = false);
        return a;
      });

  py::class_<Scenario>(m, "_Scenario")
      .def(py::init<>())
      .def_static("from_yaml", &FromYaml, py::arg("text"), py::arg("name") = "")
      .def("to_yaml", [](const Scenario& s) { return ScenarioToYaml(s); })
      .def("get", &GetValue)
      .def("set", &SetValue, py::arg("key"), py::arg("value"), py::arg("name") = "")
      .def("validate", &CheckScenario)
      .def("hash", [](const Scenario& s) { return ScenarioHash(s); })
      .def("differing_keys",
           [](const Scenario& a, const Scenario& b) { return DifferingKeys(a, b); })
      .def("copy", [](const Scenario& s) { return Scenario(s); })
      .def_static("keys", [] {
        std::vector<std::string> keys;
        for (const ParameterInfo& p : ScenarioParameters()) keys.emplace_back(p.key);
        return keys;
      });
  m.def("_schema", &Schema);

  py::class_<ScheduleSet>(m, "_Schedule")
      .def_static("from_json", &SetFromText, py::arg("text"), py::arg("name") = "")
      .def("to_json", [](const ScheduleSet& s) { return SetToJson(s); })
      .def("evaluate", &Evaluate)
      .def("gains",
           [](const ScheduleSet& s) {
             std::vector<std::string> out;
             for (const ScheduleModel& g : s.gains) out.push_back(g.output_key);
             return out;
           })
      .def("input",
           [](const ScheduleSet& s) {
             return py::make_tuple(s.gains[0].input_key, s.gains[0].input_unit);
           })
      .def("units",
           [](const ScheduleSet& s) {
             std::vector<std::string> out;
             for (const ScheduleModel& g : s.gains) out.push_back(g.output_unit);
             return out;
           })
      .def("domain",
           [](const ScheduleSet& s) {
             return py::make_tuple(s.gains[0].domain_min, s.gains[0].domain_max);
           })
      .def("fit_reports",
           [](const ScheduleSet& s) {
             py::list out;
             for (const ScheduleModel& g : s.gains) out.append(FitReportDict(g));
             return out;
           })
      .def("report",
           [](const ScheduleSet& s, const std::string& table_name) {
             std::string out;
             for (const ScheduleModel& g : s.gains) out += FitReport(g, table_name);
             return out;
           })
      .def("__eq__", [](const ScheduleSet& a, const ScheduleSet& b) { return a == b; });

  py::class_<GridArgs>(m, "_GridArgs")
      .def(py::init<std::optional<std::string>, std::optional<std::string>,
                    std::optional<std::string>, std::vector<std::string>,
                    std::vector<std::string>>(),
           py::arg("by"), py::arg("masses"), py::arg("pz"), py::arg("gain"), py::arg("sweeps"));
  py::class_<TargetArg>(m, "_TargetArg")
      .def(py::init([](std::string kind, std::string file, std::string text, double weight) {
        return TargetArg{std::move(kind), std::move(file), std::move(text), weight};
      }));

  m.def("_simulate", &SimulateFn);
  m.def("_sweep", &SweepFn);
  m.def("_table", &TableFn);
  m.def("_analyze", &AnalyzeFn);
  m.def("_fit", &FitFn);
  m.def("_validate", &ValidateFn);
  m.def("_export", &ExportFn);
  m.def("_calibrate", &CalibrateFn);
  m.def("_default_validation_range", &DefaultValidationRange);
  // Files read as the CLI reads them: with the library's bound per kind, checked before reading.
  m.def("_read", [](const std::string& path, const std::string& kind) {
    const InputKind input = kind == "scenario" ? kScenarioInput
                            : kind == "model"  ? kModelInput
                            : kind == "target" ? kTargetInput
                                               : kTableInput;
    if (path.empty()) throw ValueError(fmt::format("{}: empty path", kind));
    std::string text, problem;
    {
      py::gil_scoped_release release;  // a pipe may take its time
      problem = ReadFileBounded(path, input.limit, input.what, &text);
    }
    if (problem.starts_with("cannot read"))
      RaiseOSError(ReadErrno(path), EchoPath(path) + ": " + problem);
    if (!problem.empty()) throw ValueError(EchoPath(path) + ": " + problem);
    return py::bytes(text);
  });
  // Outputs written as the CLI writes them: the plan checked first (each output a regular file or
  // absent, in a writable folder, neither an input nor another output), then all or none.
  m.def("_write_outputs",
        [](const std::vector<std::tuple<std::string, std::string, std::string>>& outputs,
           const std::vector<std::pair<std::string, std::string>>& inputs) {
          IoPlan plan;
          for (const auto& [label, path] : inputs) plan.AddInput(label, path);
          for (const auto& [label, path, content] : outputs) plan.AddOutput(label, path);
          if (std::string p = plan.Check(); !p.empty()) throw ValueError(p);
          std::vector<std::pair<std::string, std::string>> files;
          for (const auto& [label, path, content] : outputs) files.emplace_back(path, content);
          if (std::string p = WriteFilesAtomic(files); !p.empty()) RaiseOSError(EIO, p);
        });
}
