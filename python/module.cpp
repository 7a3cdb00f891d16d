// The C++ half of the Python module `tandemtune` (docs/python.md): the scenario, the fitted
// schedule, every function and every result class, bound to the libraries' own structs. A keyword
// argument fills its option struct's field (its default is the struct's default), the struct's
// own check refuses a bad value, and the message names the input as Python calls it (Keywords
// spells the libraries' Field() marks). Results are classes over the libraries' data, with
// numpy arrays of their tables' columns and to_csv(), the bytes the command line writes. The
// Python half (tandemtune/__init__.py) re-exports them and finds the plotting scripts.
//
// Every job runs on a worker thread while the calling thread waits with the GIL released; every
// 50 ms it takes the GIL back to let Python handle signals (Ctrl-C: the job is stopped and
// KeyboardInterrupt raised), to call the progress callback, and to run what the job asks to run
// in Python (a plotting script). Python code therefore only ever runs on the thread that called,
// and other Python threads run while a job does.
#include <fmt/format.h>
#include <omp.h>
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>
#include <pybind11/stl/filesystem.h>
#include <sys/stat.h>
#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <chrono>
#include <condition_variable>
#include <exception>
#include <filesystem>
#include <functional>
#include <mutex>
#include <optional>
#include <span>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

#include "tandemtune/core/scenario_schema.hpp"
#include "tandemtune/core/scenario_yaml.hpp"
#include "tandemtune/core/simulator.hpp"
#include "tandemtune/core/status.hpp"
#include "tandemtune/core/text.hpp"
#include "tandemtune/core/uncertainty.hpp"
#include "tandemtune/core/version.hpp"
#include "tandemtune/engine/analyze.hpp"
#include "tandemtune/engine/csv_tables.hpp"
#include "tandemtune/engine/file_io.hpp"
#include "tandemtune/engine/fit_schedule.hpp"
#include "tandemtune/engine/grid_request.hpp"
#include "tandemtune/engine/jobs.hpp"
#include "tandemtune/engine/manoeuvre_log.hpp"
#include "tandemtune/engine/timeseries.hpp"
#include "tandemtune/engine/ulog.hpp"
#include "tandemtune/fit/model_json.hpp"
#include "tandemtune/fit/ts_fit.hpp"
#include "tandemtune/optimize/sweep.hpp"
#include "tandemtune/studies/calibrate.hpp"
#include "tandemtune/studies/export.hpp"
#include "tandemtune/studies/figures.hpp"
#include "tandemtune/studies/report.hpp"
#include "tandemtune/studies/run_folder.hpp"
#include "tandemtune/studies/study.hpp"
#include "tandemtune/studies/tune_schedule.hpp"

namespace py = pybind11;
namespace fs = std::filesystem;

namespace tandemtune::python {
namespace {

// ---------------------------------------------------------------------------------------------
// Messages, errors and warnings.

// The module's names of the fields the libraries name (text.hpp's Field): its keywords, which are
// the fields themselves but where a keyword sets the field under another name.
const Spellings& Keywords() {
  static const Spellings kKeywords = {{"keep_at_bound", "keep_at_bound=True"},
                                      {"xtol_abs", "xtol"},
                                      {"ftol_abs", "ftol"},
                                      {"table_gains", "gains"},
                                      {"set", "Scenario.set"},
                                      {"target", "targets"},
                                      {"param", "params"},
                                      {"fresh", "fresh=True"}};
  return kKeywords;
}

// Every message the module raises is one printable line, as on the command line: control
// characters escaped (a raw ESC or newline from a key or a path), and nothing cut at a NUL, since
// pybind11 hands a message over as a C string.
std::string Spelled(std::string_view message) {
  return OneLine(Keywords().Spell(message));
}
py::value_error ValueError(std::string_view message) {
  return py::value_error(Spelled(message));
}
py::key_error KeyError(std::string_view message) {
  return py::key_error(Spelled(message));
}
py::type_error TypeError(std::string_view message) {
  return py::type_error(OneLine(message));
}
// A Status: invalid → ValueError, interrupted → KeyboardInterrupt, failed → RuntimeError.
void Check(const Status& status) {
  switch (status.code()) {
    case Status::Code::kOk:
      return;
    case Status::Code::kInvalid:
      throw ValueError(status.message());
    case Status::Code::kInterrupted:
      PyErr_SetString(PyExc_KeyboardInterrupt, Spelled(status.message()).c_str());
      throw py::error_already_set();
    case Status::Code::kFailed:
      break;
  }
  throw std::runtime_error(Spelled(status.message()));
}
// OSError(errno, message): Python makes it the errno's subclass (FileNotFoundError, …).
[[noreturn]] void RaiseOSError(int error, std::string_view message) {
  PyObject* e = PyObject_CallFunction(PyExc_OSError, "is", error, OneLine(message).c_str());
  PyErr_SetObject(reinterpret_cast<PyObject*>(Py_TYPE(e)), e);
  Py_XDECREF(e);
  throw py::error_already_set();
}

// TandemtuneWarning: what the command line prints as "tandemtune: warning: ...".
PyObject* g_warning = nullptr;
void Warn(const std::vector<std::string>& lines) {
  for (const std::string& line : lines) {
    if (PyErr_WarnEx(g_warning, Spelled(line).c_str(), 1) != 0) throw py::error_already_set();
  }
}

std::string TypeName(const py::handle& value) {
  return py::str(value.get_type().attr("__name__")).cast<std::string>();
}

// A number, not a bool or a string; `what` names it.
double Number(const py::handle& value, std::string_view what) {
  if (py::isinstance<py::bool_>(value) || py::isinstance<py::str>(value) ||
      !(PyFloat_Check(value.ptr()) != 0 || PyNumber_Check(value.ptr()) != 0)) {
    throw TypeError(fmt::format("{}: expected a number, got {}", what, TypeName(value)));
  }
  return py::float_(py::reinterpret_borrow<py::object>(value)).cast<double>();
}

// ---------------------------------------------------------------------------------------------
// Files, read and written as the command line reads and writes them.

// The errno of a path that cannot be read: stat's, else open's for reading (without opening).
int ReadErrno(const std::string& path) {
  struct stat st {};
  if (::stat(path.c_str(), &st) != 0) return errno;
  if (::access(path.c_str(), R_OK) != 0) return errno;
  return EIO;
}

// The file's bytes, read with the engine's bound for its kind (file_io.hpp's InputKind).
std::string Read(const std::string& path, const InputKind& kind, std::string_view label) {
  if (path.empty()) throw ValueError(fmt::format("{}: empty path", label));
  std::string text;
  Status problem;
  {
    py::gil_scoped_release release;  // a pipe may take its time
    problem = ReadFileBounded(path, kind.limit, kind.what, &text);
  }
  if (problem.code() == Status::Code::kFailed)
    RaiseOSError(ReadErrno(path), EchoPath(path) + ": " + problem.message());
  if (!problem.ok()) throw ValueError(EchoPath(path) + ": " + problem.message());
  return text;
}

// Outputs written as the CLI writes them: the plan checked first (each output a regular file or
// absent, in a writable folder, neither an input nor another output), then all or none.
void WriteOutputs(const std::vector<std::tuple<std::string, std::string, std::string>>& outputs,
                  const std::vector<std::pair<std::string, std::string>>& inputs) {
  IoPlan plan;
  for (const auto& [label, path] : inputs) plan.AddInput(label, path);
  for (const auto& [label, path, content] : outputs) plan.AddOutput(label, path);
  Check(plan.Check());
  std::vector<std::pair<std::string, std::string>> files;
  for (const auto& [label, path, content] : outputs) files.emplace_back(path, content);
  if (Status p = WriteFilesAtomic(files); !p.ok()) RaiseOSError(EIO, p.message());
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

// What a job asks to run on the calling thread (with the GIL): one call at a time, the job
// waiting for it. A stopped job's call is not made.
class CallerQueue {
 public:
  // On the job's thread: false when the job was stopped before the call was made.
  bool Run(const std::function<void()>& call) {
    std::unique_lock<std::mutex> hold(lock_);
    if (cancelled_) return false;
    pending_ = &call;
    served_ = false;
    served_cv_.wait(hold, [&] { return served_ || cancelled_; });
    pending_ = nullptr;
    return served_;
  }
  // On the calling thread: makes the waiting call, if any. `call` must not throw.
  void Serve() {
    const std::function<void()>* call = nullptr;
    {
      const std::lock_guard<std::mutex> hold(lock_);
      if (pending_ == nullptr || served_) return;
      call = pending_;
    }
    (*call)();
    {
      const std::lock_guard<std::mutex> hold(lock_);
      served_ = true;
    }
    served_cv_.notify_all();
  }
  void Cancel() {
    {
      const std::lock_guard<std::mutex> hold(lock_);
      cancelled_ = true;
    }
    served_cv_.notify_all();
  }

 private:
  std::mutex lock_;
  std::condition_variable served_cv_;
  const std::function<void()>* pending_ = nullptr;
  bool served_ = false, cancelled_ = false;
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
// (stage: str, done: int, total: int); `calls`, when given, is served while the job runs.
template <class Work>
auto RunJob(int threads, const py::object& progress, Work&& work, CallerQueue* calls = nullptr)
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
    if (calls != nullptr) calls->Serve();
    if (done) break;
  }
  if (calls != nullptr) calls->Cancel();
  {
    py::gil_scoped_release release;
    worker.join();
  }
  if (python_error) throw std::move(*python_error);
  if (failure) std::rethrow_exception(failure);
  return std::move(*result);
}

// A job's own refusal, thrown on its thread and raised as ValueError.
struct Refused : std::invalid_argument {
  using std::invalid_argument::invalid_argument;
};

// ---------------------------------------------------------------------------------------------
// The scenario.

struct PyScenario {
  Scenario value;
  std::string source = "(the embedded scenario)";
};

const ParameterInfo& Parameter(std::string_view key) {
  const ParameterInfo* p = FindParameter(key);
  if (p == nullptr) throw KeyError(fmt::format("{}: unknown parameter", Echo(key)));
  return *p;
}

py::object GetValue(const Scenario& s, const std::string& key) {
  if (key == "manoeuvre.log") return py::str(s.manoeuvre.log);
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

// A Python value as the text a scenario file or --set would give: the schema's parser checks it.
std::string ValueText(const ParameterInfo& p, const py::handle& value) {
  if (py::isinstance<py::bool_>(value)) {
    throw TypeError(fmt::format("{}: expected a number{}, got a bool", p.key,
                                p.type == ParamType::kChoice ? " or a name" : ""));
  }
  const bool is_str = py::isinstance<py::str>(value);
  if (p.type == ParamType::kChoice) {
    if (is_str) return value.cast<std::string>();
    throw TypeError(fmt::format("{}: expected a name (one of {}), got {}", p.key, RangeText(p),
                                TypeName(value)));
  }
  if (is_str) throw TypeError(fmt::format("{}: expected a number, got str", p.key));
  if (py::isinstance<py::int_>(value)) return py::str(value).cast<std::string>();
  if (PyFloat_Check(value.ptr()) != 0 || PyNumber_Check(value.ptr()) != 0) {
    // repr() of a float is its shortest round-trip text; numpy scalars convert through float.
    return py::repr(py::float_(py::reinterpret_borrow<py::object>(value))).cast<std::string>();
  }
  throw TypeError(fmt::format("{}: expected a number, got {}", p.key, TypeName(value)));
}

// Sets `key`; a bad value raises ValueError "<key>: must be > 0 (got -1)" (the CLI's --set says
// the same after "--set "), naming the input `name` instead of the key when given (a keyword).
void SetValue(Scenario& s, const std::string& key, const py::handle& value,
              const std::string& name = "") {
  if (key == "manoeuvre.log") {  // the one text-valued key: a path (docs/model.md §3)
    if (!py::isinstance<py::str>(value) && !py::hasattr(value, "__fspath__")) {
      throw TypeError(fmt::format("{}: expected a path, got {}", key, TypeName(value)));
    }
    const std::string path = py::isinstance<py::str>(value)
                                 ? value.cast<std::string>()
                                 : py::str(value.attr("__fspath__")()).cast<std::string>();
    if (Status problem = ApplyOverride(key, path, &s); !problem.ok()) {
      throw ValueError(problem.message());
    }
    return;
  }
  const ParameterInfo& p = Parameter(key);
  double parsed = 0.0;
  if (Status problem = ParseValue(p, ValueText(p, value), &parsed); !problem.ok()) {
    throw ValueError(fmt::format("{}: {}", name.empty() ? key : name, problem.message()));
  }
  p.set(s, parsed);
}

void CheckScenario(const Scenario& s) {
  if (Status p = Validate(s); !p.ok()) throw ValueError("scenario: " + p.message());
}

// A logged manoeuvre's CSV, read once the scenario names it, as the CLI reads it.
void ReadLog(Scenario& s) {
  if (Status p = ReadManoeuvreLog(&s); !p.ok()) throw ValueError("scenario: " + p.message());
}

PyScenario FromYaml(const std::string& text, const std::string& source) {
  PyScenario s{Scenario{}, source};
  if (Status p = ApplyScenarioYaml(text, &s.value); !p.ok()) {
    throw ValueError(source == "(yaml text)" ? p.message()
                                             : fmt::format("{}: {}", source, p.message()));
  }
  ReadLog(s.value);
  return s;
}

std::vector<std::string> Keys() {
  std::vector<std::string> keys;
  for (const ParameterInfo& p : ScenarioParameters()) keys.emplace_back(p.key);
  return keys;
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
    d["choices"] = std::vector<std::string>(names.begin(), names.end());
    d["default"] = GetValue(defaults, std::string(p.key));
    out[py::str(std::string(p.key))] = d;
  }
  return out;
}

// A call's scenario (None: the embedded one) with the keywords that set its keys applied, each
// (keyword, key, value) with a value of None left alone.
struct KeywordOverride {
  const char* keyword;
  const char* key;
  const py::object& value;
};
Scenario WithOverrides(const PyScenario* scenario,
                       std::initializer_list<KeywordOverride> overrides) {
  Scenario s = scenario != nullptr ? scenario->value : Scenario{};
  for (const KeywordOverride& o : overrides) {
    if (!o.value.is_none()) SetValue(s, o.key, o.value, o.keyword);
  }
  CheckScenario(s);
  return s;
}

// ---------------------------------------------------------------------------------------------
// The tables: numpy columns over the C++ vectors.

py::object Column(const py::object& owner, const CsvColumn& c) {
  switch (c.kind) {
    case CsvColumn::Kind::kNumber:
    case CsvColumn::Kind::kCell: {
      py::array_t<double> a({static_cast<py::ssize_t>(c.numbers.size())}, c.numbers.data(), owner);
      a.attr("setflags")(py::arg("write") = false);
      return a;
    }
    case CsvColumn::Kind::kInteger: {
      py::array_t<long long> a(static_cast<py::ssize_t>(c.numbers.size()));
      long long* out = a.mutable_data();
      for (std::size_t i = 0; i < c.numbers.size(); ++i)
        out[i] = static_cast<long long>(c.numbers[i]);
      return a;
    }
    case CsvColumn::Kind::kText:
      break;
  }
  return py::module_::import("numpy").attr("array")(py::cast(c.texts), py::arg("dtype") = "str");
}

const CsvColumn& ColumnNamed(const CsvTable& t, const std::string& name) {
  for (const CsvColumn& c : t.columns) {
    if (c.name == name) return c;
  }
  std::string names;
  for (const CsvColumn& c : t.columns) names += (names.empty() ? "" : ", ") + c.name;
  throw KeyError(fmt::format("{}: no column of this table (its columns: {})", Echo(name), names));
}

py::dict Records(const py::object& owner) {
  const CsvTable& t = owner.cast<const CsvTable&>();
  py::dict d;
  for (const CsvColumn& c : t.columns) d[py::str(c.name)] = Column(owner, c);
  return d;
}

// ---------------------------------------------------------------------------------------------
// One run.

// The series of a run, shown to numpy without a copy.
struct Series {
  std::vector<double> t, values;
  std::vector<std::string> names;
  std::string csv;
};

py::array_t<double> SeriesColumn(const py::object& self, std::size_t j) {
  const Series& s = self.cast<const Series&>();
  const auto rows = static_cast<py::ssize_t>(s.t.size());
  const auto cols = static_cast<py::ssize_t>(s.names.size());
  const auto item = static_cast<py::ssize_t>(sizeof(double));
  py::array_t<double> a({rows}, {cols * item}, s.values.data() + j, self);
  a.attr("setflags")(py::arg("write") = false);
  return a;
}

// The column of `name`: its full name ("err_z_m") or the name without its unit ("err_z").
std::size_t SignalIndex(const Series& s, const std::string& name) {
  for (std::size_t j = 0; j < s.names.size(); ++j) {
    if (s.names[j] == name) return j;
  }
  for (std::size_t j = 0; j < s.names.size(); ++j) {
    if (s.names[j].substr(0, s.names[j].rfind('_')) == name) return j;
  }
  std::string names;
  for (const std::string& n : s.names) names += (names.empty() ? "" : ", ") + n;
  throw KeyError(fmt::format("{}: no signal of this run (the signals: {})", Echo(name), names));
}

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

struct SimulationOut {
  RunResult run;
  std::optional<PointResult> samples;
  TuningParams tuning;
  Series series;
  std::string report;
};

SimulationOut SimulateFn(const PyScenario* scenario, const py::object& mass, const py::object& pz,
                         const py::object& integrator, const py::object& samples,
                         const py::object& seed, const py::object& objective,
                         const py::object& progress) {
  const Scenario s = WithOverrides(scenario, {{"mass", "payload.mass", mass},
                                              {"pz", "follower.p_z", pz},
                                              {"integrator", "simulation.integrator", integrator},
                                              {"samples", "monte_carlo.samples", samples},
                                              {"seed", "monte_carlo.seed", seed},
                                              {"objective", "tuning.objective", objective}});
  SimulationOut out = RunJob(1, progress, [&](const JobContext& context) {
    SimulationOut o;
    o.tuning = s.tuning;
    const Model model = BuildModel(s);
    Workspace workspace;
    TimeSeriesRecorder recorder(model, s.simulation);
    const auto start = std::chrono::steady_clock::now();
    o.run = Simulate(model, s.simulation, workspace, &recorder, context.stop);
    const double wall =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    if (o.run.status == RunStatus::kStopped) return o;
    o.report = RunReport(s, o.run, wall);
    if (IsMonteCarlo(s)) o.samples = EvaluateSamples(s, o.run, workspace, context.stop);
    o.series.t = recorder.t();
    o.series.values = recorder.values();
    for (const SignalInfo& info : model.layout->signals()) o.series.names.emplace_back(info.name);
    o.series.csv = recorder.Csv();
    return o;
  });
  return out;
}

py::object MonteCarloDict(const SimulationOut& o) {
  if (!o.samples) return py::none();
  const PointResult& p = *o.samples;
  py::dict mc;
  mc["samples"] = p.samples;
  mc["samples_ok"] = p.samples_ok;
  mc["mean"] = p.sample_mean;
  mc["median"] = p.sample_median;
  mc["p95"] = p.sample_p95;
  mc["worst"] = p.sample_worst;
  mc["objective"] = p.objective;
  mc["objective_kind"] = ToString(o.tuning.objective);
  mc["first_failed_sample"] = p.first_failed_sample;
  mc["first_failure"] = p.first_failure != nullptr ? std::string(p.first_failure) : "";
  return mc;
}

// ---------------------------------------------------------------------------------------------
// The grids: keywords into the engine's GridRequest.

constexpr const char* kAxisTypes = "a range text 'a:step:b', 'a,b,c' or a sequence of numbers";

// None, a text (parsed by the library as the command line's is) or a sequence of numbers.
std::optional<AxisValues> Axis(std::string_view keyword, const py::handle& v) {
  if (v.is_none()) return std::nullopt;
  if (py::isinstance<py::str>(v)) return AxisValues(v.cast<std::string>());
  if (!py::isinstance<py::sequence>(v) && !py::hasattr(v, "__iter__")) {
    throw TypeError(fmt::format("{}: expected {}, got {}", keyword, kAxisTypes, TypeName(v)));
  }
  std::vector<double> numbers;
  for (const py::handle item : v) {
    if (py::isinstance<py::bool_>(item) || py::isinstance<py::str>(item) ||
        !(PyFloat_Check(item.ptr()) != 0 || PyNumber_Check(item.ptr()) != 0)) {
      throw TypeError(
          fmt::format("{}: expected {}, got a {} in it", keyword, kAxisTypes, TypeName(item)));
    }
    numbers.push_back(py::float_(py::reinterpret_borrow<py::object>(item)).cast<double>());
  }
  return AxisValues(std::move(numbers));
}

// "key=values" or (key, values).
KeyedAxis Keyed(std::string_view keyword, const py::handle& v) {
  if (py::isinstance<py::str>(v)) return KeyedAxis(v.cast<std::string>());
  if (py::isinstance<py::tuple>(v) && py::len(v) == 2 && py::isinstance<py::str>(v[py::int_(0)])) {
    const py::tuple pair = v.cast<py::tuple>();
    std::optional<AxisValues> values = Axis(keyword, pair[1]);
    if (values) return KeyedAxis(pair[0].cast<std::string>(), std::move(*values));
  }
  throw TypeError(
      fmt::format("{}: expected 'key=values' or (key, values), got {}", keyword, TypeName(v)));
}

// None, one keyed axis, or a list of them.
KeyedAxes KeyedList(std::string_view keyword, const py::handle& v) {
  KeyedAxes out;
  if (v.is_none()) return out;
  if (py::isinstance<py::str>(v) || py::isinstance<py::tuple>(v)) {
    out.push_back(Keyed(keyword, v));
    return out;
  }
  for (const py::handle item : v) out.push_back(Keyed(keyword, item));
  return out;
}

struct GridKeywords {
  py::object by, masses, pz, gain, sweep;
};

// `r` holds what the job expects beyond the keywords (a validation's: PrepareValidation).
GridJob PrepareJob(const Scenario& base, const GridKeywords& k, bool table,
                   std::vector<std::string>* warnings, GridRequest r = {}) {
  GridJob job;
  job.base = base;
  if (!k.by.is_none()) r.by = Keyed("by", k.by);
  r.masses = Axis("masses", k.masses);
  r.pz = Axis("pz", k.pz);
  r.gain = KeyedList("gain", k.gain);
  r.sweeps = KeyedList("sweep", k.sweep);
  r.table = table;
  if (Status s = MakeRequestedGrid(base, r, &job.grid, warnings); !s.ok()) {
    const std::string& p = s.message();
    // An unknown key raises KeyError, as everywhere in the module, a bad value ValueError.
    bool unknown = r.by && FindParameter(r.by->Key()) == nullptr;
    for (const KeyedAxes* axes : {&r.gain, &r.sweeps}) {
      for (const KeyedAxis& a : *axes) unknown = unknown || FindParameter(a.Key()) == nullptr;
    }
    if (unknown) throw KeyError(p);
    throw ValueError(p);
  }
  return job;
}

RefineOptions Refine(double xtol, double ftol, int max_evals) {
  RefineOptions r;
  r.xtol_abs = xtol;
  r.ftol_abs = ftol;
  r.max_evals = max_evals;
  Check(r.Validate());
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

// The result classes of the grid jobs: each a table (and its numpy columns) and what the job
// reports besides.
struct SweepOut {
  CsvTable table;
  JobSummary summary;
  int threads = 1;
};
struct TableOut {
  CsvTable table, sweep;
  JobSummary summary;
  int threads = 1;
};
struct ValidationOut {
  CsvTable table;
  JobSummary summary;
  int threads = 1;
  std::string verdict, acceptance_json;
  bool passed = false;
};
struct AnalysisOut {
  CsvTable table;
  std::size_t points = 0;
  GridStability stability;
  int states = 0;
  double wall_s = 0.0;
};

SweepOut SweepFn(const PyScenario* scenario, const GridKeywords& grid, const py::object& samples,
                 const py::object& seed, const py::object& objective,
                 std::optional<int> threads_arg, const py::object& progress) {
  const Scenario s = WithOverrides(scenario, {{"samples", "monte_carlo.samples", samples},
                                              {"seed", "monte_carlo.seed", seed},
                                              {"objective", "tuning.objective", objective}});
  std::vector<std::string> warnings;
  const GridJob job = PrepareJob(s, grid, false, &warnings);
  const int threads = Threads(threads_arg);
  SweepJobResult r = RunJob(threads, progress, [&](const JobContext& c) {
    MemoryStore store;
    return RunSweepJob(job, store, c);
  });
  warnings.insert(warnings.end(), r.summary.warnings.begin(), r.summary.warnings.end());
  Warn(warnings);
  return {SweepTable(job.grid, r.points, job.base.tuning), r.summary, threads};
}

TableOut TableFn(const PyScenario* scenario, const GridKeywords& grid, const py::object& samples,
                 const py::object& seed, const py::object& objective, double xtol, double ftol,
                 int max_evals, std::optional<int> threads_arg, const py::object& progress) {
  const Scenario s = WithOverrides(scenario, {{"samples", "monte_carlo.samples", samples},
                                              {"seed", "monte_carlo.seed", seed},
                                              {"objective", "tuning.objective", objective}});
  std::vector<std::string> warnings;
  const GridJob job = PrepareJob(s, grid, true, &warnings);
  const RefineOptions refine = Refine(xtol, ftol, max_evals);
  const int threads = Threads(threads_arg);
  TableJobResult r = RunJob(threads, progress, [&](const JobContext& c) {
    MemoryStore store;
    return RunTableJob(job, refine, store, c);
  });
  warnings.insert(warnings.end(), r.summary.warnings.begin(), r.summary.warnings.end());
  Warn(warnings);
  return {AdaptationTableColumns(job.grid, r.rows, job.base.tuning),
          SweepTable(job.grid, r.points, job.base.tuning), r.summary, threads};
}

AnalysisOut AnalyzeFn(const PyScenario* scenario, const GridKeywords& grid, double tolerance,
                      const std::string& margins, std::optional<int> threads_arg,
                      const py::object& progress) {
  AnalyzeOptions options;
  options.tolerance = tolerance;
  options.margins = margins;
  Check(options.Validate());
  const Scenario s = WithOverrides(scenario, {});
  std::vector<std::string> warnings;
  const GridJob job = PrepareJob(s, grid, false, &warnings);
  const int threads = Threads(threads_arg);
  const AnalyzeJobResult r = RunJob(
      threads, progress, [&](const JobContext& c) { return RunAnalyzeJob(job, options, c); });
  AnalysisOut out;
  out.wall_s = r.wall_s;
  if (!r.modes.empty()) {
    out.table = AnalyzeTable(job.grid, r.modes, r.margins, options.margins);
    out.stability = r.stability;
    out.states = r.states;
  }
  out.points = job.grid.size();
  Warn(warnings);
  return out;
}

// ---------------------------------------------------------------------------------------------
// The fitted schedule.

struct PyModel {
  ScheduleSet set;
  std::string source = "(python)";
};

// One member of each gain's schedule, in the model's order.
std::vector<std::string> PerGain(const PyModel& m, std::string ScheduleModel::*member) {
  std::vector<std::string> out;
  for (const ScheduleModel& g : m.set.gains) out.push_back(g.*member);
  return out;
}

PyModel ModelFromJson(const std::string& text, const std::string& source) {
  PyModel m{{}, source};
  if (Status p = SetFromJson(text, &m.set); !p.ok()) {
    throw ValueError(source == "(json text)" ? p.message()
                                             : fmt::format("{}: {}", source, p.message()));
  }
  return m;
}

PyModel LoadModel(const fs::path& path) {
  return ModelFromJson(Read(path.string(), kModelInput, "model"), path.string());
}

// A model argument: a Model, or the path of a model file.
PyModel ModelArg(const py::handle& model) {
  if (py::isinstance<PyModel>(model)) return model.cast<PyModel>();
  return LoadModel(model.cast<fs::path>());
}

// The schedule at every value of `x` (any shape): that shape, then one axis per gain when the set
// has several.
py::object Evaluate(const ScheduleSet& set, const py::object& x_arg) {
  const py::array_t<double, py::array::c_style | py::array::forcecast> x(x_arg);
  const py::buffer_info in = x.request();
  std::vector<py::ssize_t> shape(in.shape.begin(), in.shape.end());
  const std::size_t gains = set.gains.size();
  if (gains > 1) shape.push_back(static_cast<py::ssize_t>(gains));
  py::array_t<double> out(shape);
  const auto n = static_cast<std::size_t>(x.size());
  const double* src = x.data();
  double* dst = out.mutable_data();
  {
    py::gil_scoped_release release;
    for (std::size_t i = 0; i < n; ++i) {
      for (std::size_t g = 0; g < gains; ++g) dst[i * gains + g] = set.gains[g].Evaluate(src[i]);
    }
  }
  if (in.ndim == 0 && gains == 1) return py::float_(dst[0]);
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

// An adaptation table argument: a TableResult, the CSV's text (a str with a newline) or a path:
// *file, its name in messages and the provenance, and *text, its bytes.
void TableArg(const py::object& table, std::string* file, std::string* text) {
  if (py::isinstance<TableOut>(table)) {
    *text = table.cast<const TableOut&>().table.Text();
    *file = "(table)";
  } else if (py::isinstance<py::str>(table) &&
             table.cast<std::string>().find('\n') != std::string::npos) {
    *text = table.cast<std::string>();
    *file = "(csv text)";
  } else {
    *file = table.cast<fs::path>().string();
    *text = Read(*file, kTableInput, "table");
  }
}

PyModel FitFn(const py::object& table, const std::string& form, int rules,
              const std::string& membership, int restarts, double smoothing, const std::string& loo,
              const PyScenario* scenario, bool keep_at_bound, const py::object& progress) {
  FitScheduleRequest request;
  TableArg(table, &request.table_file, &request.table_text);
  if (Status p = ParseLooMethod(loo, &request.options.loo); !p.ok()) {
    throw ValueError("loo: " + p.message());
  }
  if (Status p = ParseMembershipMode(membership, &request.options.membership); !p.ok()) {
    throw ValueError("membership: " + p.message());
  }
  if (Status p = ParseFormSpec(form, &request.form); !p.ok()) {
    throw ValueError("form: " + p.message());
  }
  request.options.rules = rules;
  request.options.restarts = restarts;
  request.options.smoothing = smoothing;
  if (scenario != nullptr) {
    CheckScenario(scenario->value);
    request.scenario = &scenario->value;
    request.scenario_file = scenario->source;
  }
  request.keep_at_bound = keep_at_bound;
  FitScheduleResult r = RunJob(1, progress, [&](const JobContext& c) {
    request.progress = c.progress;
    return FitSchedule(request);
  });
  Check(r.status);
  Warn(r.warnings);
  return {std::move(r.set), "(python)"};
}

ValidationOut ValidateFn(const py::object& model_arg, const PyScenario* scenario,
                         const GridKeywords& grid, const py::object& fixed_arg,
                         const py::object& samples, const py::object& seed,
                         const py::object& objective, double xtol, double ftol, int max_evals,
                         std::optional<int> threads_arg, const py::object& progress) {
  const PyModel m = ModelArg(model_arg);
  if (m.set.gains.size() != 1) {
    throw ValueError(fmt::format("{}: validate takes a model of one gain (this one has {})",
                                 m.source, m.set.gains.size()));
  }
  const ScheduleModel& model = m.set.gains[0];
  const ParameterInfo* gain = FindParameter(model.output_key);
  const Scenario s = WithOverrides(scenario, {{"samples", "monte_carlo.samples", samples},
                                              {"seed", "monte_carlo.seed", seed},
                                              {"objective", "tuning.objective", objective}});
  ValidateOptions options;
  std::optional<std::string> fixed_text;
  if (!fixed_arg.is_none() && gain != nullptr) fixed_text = ValueText(*gain, fixed_arg);
  GridRequest request;
  Check(PrepareValidation(m.set, fixed_text, &request, &options));  // also checks the model's keys
  options.refine = Refine(xtol, ftol, max_evals);
  options.values_label = grid.by.is_none() ? Field("masses") : Field("by");
  std::vector<std::string> warnings;
  const GridJob job = PrepareJob(s, grid, true, &warnings, request);
  if (std::string w = DesignPointWarning(model, job.base); !w.empty()) {
    warnings.push_back(w);
  }
  const int threads = Threads(threads_arg);
  std::string error;
  ValidateJobResult r = RunJob(threads, progress, [&](const JobContext& c) {
    MemoryStore store;
    return RunValidateJob(job, ScheduleSet{{model}}, options, store, c, &error);
  });
  if (!error.empty()) throw ValueError(fmt::format("{}: {}", m.source, error));
  warnings.insert(warnings.end(), r.summary.warnings.begin(), r.summary.warnings.end());
  Warn(warnings);
  return {ValidationTable(job.grid, r.rows, job.base.tuning),
          r.summary,
          threads,
          std::move(r.verdict),
          AcceptanceJson(r.acceptance),
          r.acceptance.passed};
}

// A file argument: a path to write, or True for the text only; None or False: not asked for.
bool Asked(const py::object& target) {
  return !target.is_none() && !(py::isinstance<py::bool_>(target) && !target.cast<bool>());
}

py::dict ExportFn(const py::object& model_arg, const py::object& header, const py::object& fis,
                  const py::object& fll, const py::object& controller,
                  const std::optional<std::string>& name, bool single_precision,
                  const py::object& nan_output, double rate_hz, const PyScenario* scenario,
                  const std::optional<fs::path>& acceptance) {
  const PyModel m = ModelArg(model_arg);
  ExportJob job;
  job.model = m.set;
  job.model_file = m.source;
  job.name = name;
  job.single_precision = single_precision;
  job.rate_hz = rate_hz;
  // The files asked for, (kind, where), in the order the job returns them.
  const std::vector<std::pair<std::string, const py::object*>> kinds = {
      {"controller", &controller}, {"header", &header}, {"fis", &fis}, {"fll", &fll}};
  job.controller = Asked(controller);
  job.header = Asked(header);
  job.fis = Asked(fis);
  job.fll = Asked(fll);
  Check(job.Validate());
  // nan_output: one number (a model of one gain) or {gain key: number}, checked by the library as
  // the CLI's --nan-output is.
  if (py::isinstance<py::dict>(nan_output)) {
    for (const auto& [key, value] : nan_output.cast<py::dict>()) {
      if (!py::isinstance<py::str>(key)) {
        throw TypeError("nan_output: expected {gain key: number}, a key is no str");
      }
      const std::string k = key.cast<std::string>();
      job.nan_outputs.push_back({k, Number(value, "nan_output[" + k + "]")});
    }
  } else if (!nan_output.is_none()) {
    job.nan_outputs.push_back({"", Number(nan_output, "nan_output")});
  }
  std::vector<std::pair<std::string, std::string>> inputs;
  std::error_code ec;
  if (fs::exists(m.source, ec)) inputs.emplace_back("model", m.source);
  if (acceptance) {
    job.acceptance_file = acceptance->string();
    job.acceptance_text = Read(*job.acceptance_file, kSummaryInput, "acceptance");
    inputs.emplace_back("acceptance", *job.acceptance_file);
  }
  if (job.controller) {
    job.scenario = WithOverrides(scenario, {});
    if (scenario != nullptr && fs::exists(scenario->source, ec)) {
      inputs.emplace_back("scenario", scenario->source);
    }
  }
  ExportJobResult r = RunExportJob(job);
  Check(r.status);
  Warn(r.warnings);
  py::dict texts;
  std::vector<std::tuple<std::string, std::string, std::string>> outputs;
  for (auto& [kind, text] : r.files) {
    for (const auto& [k, target] : kinds) {
      if (k == kind && !py::isinstance<py::bool_>(*target)) {
        outputs.emplace_back(kind, target->cast<fs::path>().string(), text);
      }
    }
    texts[py::str(kind)] = std::move(text);
  }
  // As the command line: every output checked against the files read and against each other
  // before any is written, then all of them or none.
  if (!outputs.empty()) WriteOutputs(outputs, inputs);
  return texts;
}

// ---------------------------------------------------------------------------------------------
// Calibration.

struct CalibrationOut {
  CalibrationOptions options;
  CalibrationResult result;
  CsvTable residuals, profile, autocorrelation;
  std::string report;
  std::vector<std::string> console;
};

// {key: value} of the calibrated parameters.
py::dict ByParam(const CalibrationOut& o, const std::vector<double>& values) {
  py::dict d;
  for (std::size_t j = 0; j < o.options.params.size(); ++j) {
    d[py::str(std::string(o.options.params[j].param->key))] = values[j];
  }
  return d;
}

// (kind, path) or (kind, path, weight), read and parsed by the library as the CLI's --target.
CalibrationTarget TargetArg(const py::handle& t, const Scenario& base,
                            const std::optional<std::string>& ulog_map,
                            const std::vector<ULogSignal>& mapping) {
  if (!py::isinstance<py::tuple>(t) || py::len(t) < 2 || py::len(t) > 3 ||
      !py::isinstance<py::str>(t[py::int_(0)])) {
    throw TypeError(
        fmt::format("targets: expected (kind, path) or (kind, path, weight), kind sweep, table or "
                    "timeseries; got {}",
                    TypeName(t)));
  }
  const py::tuple tuple = t.cast<py::tuple>();
  const std::string kind_name = tuple[0].cast<std::string>();
  TargetSpec spec;
  if (Status p = ParseTargetKind(kind_name, &spec.kind); !p.ok()) {
    throw ValueError("targets: the kind " + p.message());
  }
  if (tuple.size() == 3) {
    spec.weight = Number(tuple[2], "targets " + kind_name + ": the weight");
    Check(CheckTargetWeight(spec.kind, spec.weight));
  }
  spec.file = tuple[1].cast<fs::path>().string();
  std::string text;
  if (spec.kind == TargetKind::kTimeSeries && IsULogFile(spec.file)) {  // a PX4 flight log
    if (!ulog_map) {
      throw ValueError("targets timeseries: " + spec.file +
                       " is a ULog log and needs ulog_map (the CSV that maps its topics' fields "
                       "to the signals)");
    }
    Check(ULogTargetText(spec.file, Read(spec.file, kULogInput, "targets " + kind_name), *ulog_map,
                         mapping, &text));
  } else {
    text = Read(spec.file, kTargetInput, "targets " + kind_name);
  }
  CalibrationTarget target;
  Check(ParseCalibrationTarget(spec.kind, spec.file, text, spec.weight, base, &target));
  return target;
}

CalibrationOut CalibrateFn(const py::object& targets, const py::object& params,
                           const PyScenario* scenario, int starts, int max_iterations, double step,
                           const py::object& gains, const py::object& samples,
                           const py::object& seed, const py::object& ulog_map_arg,
                           const py::object& noise, const py::object& window,
                           std::optional<int> threads_arg, const py::object& progress) {
  CalibrationJob job;
  job.scenario = WithOverrides(
      scenario, {{"samples", "monte_carlo.samples", samples}, {"seed", "monte_carlo.seed", seed}});
  if (!window.is_none()) {  // "T0:T1" or (T0, T1), as --window
    std::string text;
    if (py::isinstance<py::str>(window)) {
      text = window.cast<std::string>();
    } else {
      const auto pair = window.cast<std::pair<double, double>>();
      text = fmt::format("{}:{}", pair.first, pair.second);
    }
    std::vector<ScenarioOverride> overrides;
    Check(ParseCalibrationWindow(text, &overrides));
    for (const ScenarioOverride& o : overrides) Check(ApplyOverride(o.key, o.value, &job.scenario));
    CheckScenario(job.scenario);
  }
  CalibrationOptions& options = job.options;
  options.starts = starts;
  options.max_iterations = max_iterations;
  options.step = step;
  Check(options.ValidateSearch());  // before any file is read
  const py::list param_list =
      py::isinstance<py::str>(params) ? py::list(py::make_tuple(params)) : py::list(params);
  for (const py::handle item : param_list) {
    if (Status e = ParseCalibrationParam(item.cast<std::string>(), &options.params.emplace_back());
        !e.ok()) {
      throw ValueError("params " + e.message());
    }
  }
  const py::list target_list =
      py::isinstance<py::tuple>(targets) ? py::list(py::make_tuple(targets)) : py::list(targets);
  std::optional<std::string> ulog_map;
  std::vector<ULogSignal> mapping;
  if (!ulog_map_arg.is_none()) {
    ulog_map = ulog_map_arg.cast<fs::path>().string();
    Check(ParseULogMapping(*ulog_map, Read(*ulog_map, kULogMappingInput, "ulog_map"), &mapping));
  }
  for (const py::handle t : target_list) {
    options.targets.push_back(TargetArg(t, job.scenario, ulog_map, mapping));
  }
  if (!noise.is_none()) {  // {signal: sigma}, as --noise SIGNAL=SIGMA
    for (const auto& [signal, sigma] : noise.cast<py::dict>()) {
      const std::string text =
          signal.cast<std::string>() + "=" + fmt::format("{}", sigma.cast<double>());
      Check(ParseSignalNoise(text, &options.noise.emplace_back()));
    }
  }
  std::vector<std::string> warnings;
  Check(ParseAxis(Field("table_gains"), *FindParameter("follower.p_z"),
                  Axis("gains", gains).value_or(kDefaultGains), &options.table_gains, &warnings));
  Check(job.Validate());
  const int threads = Threads(threads_arg);
  CalibrationJobResult r = RunJob(threads, progress, [&](const JobContext& c) {
    job.context = c;
    return RunCalibrationJob(job);
  });
  Check(r.status);
  CalibrationOut out;
  out.options = std::move(options);
  out.result = std::move(r.calibration);
  out.residuals = ResidualsTable(out.options, out.result);
  out.profile = ProfileTable(out.options, out.result);
  out.autocorrelation = AutocorrelationTable(out.options, out.result);
  out.report = CalibrationReport(job.scenario, out.options, out.result, {});
  out.console = std::move(r.console);
  warnings.insert(warnings.end(), r.warnings.begin(), r.warnings.end());
  Warn(warnings);
  return out;
}

// ---------------------------------------------------------------------------------------------
// The run folder, its figures, the study.

// Draws a folder's figures with one of the scripts (tandemtune._draw), with the GIL: what it
// drew, or its problem (a failure); *refused says the input it refuses.
DrawnFigures DrawNow(const char* script, const std::string& dir, std::string* refused) {
  DrawnFigures drawn;
  try {
    const py::tuple r = py::module_::import("tandemtune").attr("_draw")(script, dir);
    drawn.figures = r[0].cast<std::vector<std::string>>();
    drawn.matplotlib = r[1].cast<std::string>();
  } catch (py::error_already_set& e) {
    const std::string what = py::str(e.value()).cast<std::string>();
    if (e.matches(PyExc_ValueError)) {
      *refused = what;
    } else {
      drawn.problem = OneLine(what, 300);
    }
  }
  return drawn;
}

// DrawNow on the calling thread, asked from a job's: what it drew, or its problem (a failure, an
// interruption); Refused when it refuses an input.
DrawnFigures DrawOnCaller(CallerQueue& calls, const char* script, const std::string& dir) {
  DrawnFigures drawn;
  std::string refused;
  if (!calls.Run([&] { drawn = DrawNow(script, dir, &refused); })) drawn.problem = "interrupted";
  if (!refused.empty()) throw Refused(refused);
  return drawn;
}

// A Python value as Python code, for the report's recipes: its repr, a text in double quotes (the
// recipes are quoted for the shell in single ones).
std::string Code(const py::handle& value) {
  if (!py::isinstance<py::str>(value)) return py::repr(value).cast<std::string>();
  std::string out = "\"";
  for (const char c : value.cast<std::string>()) {
    if (c == '"' || c == '\\') out += '\\';
    out += c;
  }
  return out + "\"";
}

// The report's recipes in Python's words: each a shell command that runs the module. `call` is
// the run's keywords as the call gave them; `table`, `fit` and `validate` those of each step.
RunRecipe Recipe(const std::string& call, const std::string& table, const std::string& fit,
                 const std::string& validate, const std::string& fixed) {
  const auto python = [](const std::string& code) {
    return "/usr/bin/python3 -c " + ShellQuote("import tandemtune as tt; " + code);
  };
  const std::string s = "s = tt.Scenario.load(\"scenario.yaml\"); ";
  return {
      python(
          fmt::format("tt.run(tt.Scenario.load(\"scenario.yaml\"), out=\"reproduced\"{})", call)),
      {python(s + fmt::format("t = tt.table(s{}); t.save(\"table.csv\"); "
                              "t.sweep.save(\"sweep.csv\")",
                              table)),
       python(s + fmt::format("tt.fit(\"table.csv\", scenario=s{}).save(\"model.json\")", fit)),
       python(s + fmt::format("tt.validate(\"model.json\", s{}).save(\"validate.csv\")", validate)),
       python("tt.export(\"model.json\", header=\"pz_schedule.hpp\", fis=\"schedule.fis\", "
              "fll=\"schedule.fll\")"),
       python(s + fmt::format("tt.plot(\".\", model=\"model.json\", scenario=s{})", fixed))},
      python("tt.study(out=\"study\", laws=[\"force\", \"far_end\", \"position\"], "
             "grips=[\"pin\", \"rigid\"])")};
}

struct RunKeywords {
  py::object masses, pz, gain, validate_masses;
  double fixed = 200.0;
  int rules = 6;
  bool keep_at_bound = false, fresh = false;
};

// The run's options from its keywords, checked as `tandemtune run` checks them.
RunFolderOptions RunOptions(const Scenario& scenario, const std::string& scenario_path,
                            const RunKeywords& k, bool study, std::vector<std::string>* warnings) {
  RunFolderOptions run;
  run.scenario = scenario;
  run.scenario_path = scenario_path;
  const ParameterInfo& mass = *FindParameter("payload.mass");
  const ParameterInfo& pz = *FindParameter("follower.p_z");
  // The study's grid avoids the masses the physical coupling refuses; so does a beam's own.
  const AxisValues masses =
      Axis("masses", k.masses)
          .value_or(study ? kDefaultBeamMasses : DefaultMasses(scenario.simulation.coupling));
  Check(ParseAxis(Field("masses"), mass, masses, &run.masses, warnings));
  Check(ParseAxis(Field("pz"), pz, Axis("pz", k.pz).value_or(kDefaultGains), &run.gains, warnings));
  for (const KeyedAxis& given : KeyedList("gain", k.gain)) {  // tuned jointly with P_Z
    SweepAxis axis;
    Check(ParseKeyAxis(Field("gain"), given, &axis.param, &axis.values, warnings));
    if (axis.param == &pz || axis.param == &mass) {
      throw ValueError(fmt::format("{} {}: give it with {}", Field("gain"), axis.param->key,
                                   Field(axis.param == &pz ? "pz" : "masses")));
    }
    run.more_gains.push_back(std::move(axis));
  }
  // Validation over the table's own mass range unless told otherwise.
  Check(ParseAxis(Field("validate_masses"), mass,
                  Axis("validate_masses", k.validate_masses)
                      .value_or(DefaultValidationRange(run.masses.front(), run.masses.back())),
                  &run.validate_masses, warnings));
  std::size_t gain_points = run.gains.size();
  for (const SweepAxis& a : run.more_gains) gain_points *= a.values.size();
  Check(CheckMemory("grid",
                    JobMemoryBytes((run.masses.size() + run.validate_masses.size()) * gain_points),
                    kMemoryLimitBytes));
  if (study && !run.more_gains.empty()) {
    throw ValueError(fmt::format("{}: not with {}", Field("gain"), Field("laws")));
  }
  run.fit.rules = k.rules;
  if (Status p = CheckValue(pz, k.fixed); !p.ok()) throw ValueError("fixed: " + p.message());
  run.fixed = k.fixed;
  run.keep_at_bound = k.keep_at_bound;
  run.fresh = k.fresh;
  run.spellings = &Keywords();
  return run;
}

// The recipes of a run (Recipe): the keywords the call gave, as Python code.
RunRecipe RunRecipeOf(const RunFolderOptions& run, const RunKeywords& k) {
  const auto given = [](const char* name, const py::object& value) {
    return value.is_none() ? std::string() : fmt::format(", {}={}", name, Code(value));
  };
  const std::string fixed = k.fixed != RunFolderOptions{}.fixed
                                ? fmt::format(", fixed={}", Code(py::float_(k.fixed)))
                                : "";
  const std::string fit =
      (k.rules != TsFitOptions{}.rules ? fmt::format(", rules={}", k.rules) : std::string()) +
      (k.keep_at_bound ? ", keep_at_bound=True" : "");
  // The table's grid: P_Z's and each further gain's with gain= when there are several.
  std::string grid = given("masses", k.masses);
  if (run.more_gains.empty()) {
    grid += given("pz", k.pz);
  } else {
    std::string gains = fmt::format("(\"follower.p_z\", {})", Code(py::cast(run.gains)));
    for (const SweepAxis& a : run.more_gains) {
      gains += fmt::format(", (\"{}\", {})", a.param->key, Code(py::cast(a.values)));
    }
    grid += ", gain=[" + gains + "]";
  }
  const std::string call = given("masses", k.masses) + given("pz", k.pz) + given("gain", k.gain) +
                           given("validate_masses", k.validate_masses) + fixed + fit;
  const std::string validate =
      fmt::format(", masses={}", Code(py::cast(run.validate_masses))) + given("pz", k.pz) + fixed;
  return Recipe(call, grid, fit, validate, fixed);
}

// The output folder planned (its files, its figures, the inputs read: (field, path), "" for none)
// and created, before any work: by `folder` (removed again unless kept) when given, else kept, as
// a run's folder stays.
std::string MakeFolder(const std::string& out, const std::vector<std::string>& files,
                       std::span<const char* const> figures,
                       const std::vector<std::pair<std::string, std::string>>& inputs,
                       OutputFolder* folder = nullptr) {
  IoPlan plan;
  for (const auto& [field, path] : inputs) {
    if (!path.empty()) plan.AddInput(Field(field), path);
  }
  Check(PlanOutputFolder(out, files, &plan));
  std::error_code ec;
  if (!figures.empty() && fs::is_directory(out, ec)) {
    AddFigureOutputs(plan, Field("out"), out, figures);
  }
  Check(plan.Check());
  OutputFolder kept;
  Check((folder != nullptr ? folder : &kept)->Create(out));
  kept.Keep();
  return out;
}

// What a run or a study reports as it goes, gathered for the calling thread, and the job run
// with its figures drawn there.
class FolderJob {
 public:
  FolderJob() {
    hooks.on_stage = [this](const std::string& line) {
      const std::lock_guard<std::mutex> hold(lock_);
      stages.push_back(line);
    };
    hooks.on_warning = [this](const std::string& line) {
      const std::lock_guard<std::mutex> hold(lock_);
      warnings_.push_back(line);
    };
    hooks.draw = [this](const std::string& d) { return Draw("plot.py", d); };
  }
  FolderJob(const FolderJob&) = delete;
  FolderJob& operator=(const FolderJob&) = delete;

  // On the job's thread: a folder's figures by `script`, a failure turned into a warning.
  DrawnFigures Draw(const char* script, const std::string& dir) {
    DrawnFigures drawn = DrawOnCaller(calls_, script, dir);
    if (!drawn.problem.empty()) hooks.on_warning("no figures drawn: " + drawn.problem);
    return drawn;
  }

  // Runs work(context); its summary's refusal raised, its warnings warned, an interruption
  // raised as KeyboardInterrupt.
  template <class Work>
  auto Run(int threads, const py::object& progress, Work&& work) {
    decltype(work(std::declval<const JobContext&>())) summary;
    try {
      summary = RunJob(threads, progress, std::forward<Work>(work), &calls_);
    } catch (const Refused& e) {
      throw ValueError(e.what());
    }
    Warn(warnings_);
    if (summary.status.code() == Status::Code::kInterrupted) {
      Check(Status::Interrupted(summary.status.message() + ": make the same call again to resume"));
    }
    Check(summary.status);
    return summary;
  }

  RunFolderHooks hooks;
  std::vector<std::string> stages;

 private:
  CallerQueue calls_;
  std::mutex lock_;
  std::vector<std::string> warnings_;
};

struct RunOut {
  std::string dir;
  RunFolderSummary summary;
  CsvTable table, sweep, validation;
  std::vector<std::string> stages;
};

RunOut RunFn(const PyScenario* scenario, const fs::path& out, const RunKeywords& k,
             const py::object& samples, const py::object& seed, const py::object& objective,
             std::optional<int> threads_arg, const py::object& progress) {
  const Scenario s = WithOverrides(scenario, {{"samples", "monte_carlo.samples", samples},
                                              {"seed", "monte_carlo.seed", seed},
                                              {"objective", "tuning.objective", objective}});
  std::vector<std::string> warnings;
  const std::string path =
      scenario != nullptr && fs::exists(scenario->source) ? scenario->source : "";
  RunFolderOptions options = RunOptions(s, path, k, false, &warnings);
  options.recipe = RunRecipeOf(options, k);
  Check(options.Validate());
  const int threads = Threads(threads_arg);
  RunOut o;
  o.dir = MakeFolder(out.string(), RunFolderFiles(), kFigureNames, {{"scenario", path}});
  Warn(warnings);
  FolderJob job;
  o.summary = job.Run(threads, progress,
                      [&](const JobContext& c) { return RunFolder(options, o.dir, c, job.hooks); });
  o.stages = std::move(job.stages);
  SweepGrid grid;
  Check(options.MakeGrid(options.masses, &grid));
  o.table = AdaptationTableColumns(grid, o.summary.table.rows, s.tuning);
  o.sweep = SweepTable(grid, o.summary.table.points, s.tuning);
  SweepGrid validation;
  Check(options.MakeGrid(options.validate_masses, &validation));
  o.validation = ValidationTable(validation, o.summary.validation.rows, s.tuning);
  return o;
}

struct StudyOut {
  std::string dir;
  StudySummary summary;
  std::vector<std::string> stages;
};

// Each name a choice of the schema key it stands for.
template <class Enum>
std::vector<Enum> Choices(const char* keyword, const char* key,
                          const std::vector<std::string>& names) {
  std::vector<Enum> out;
  for (const std::string& name : names) {
    double v = 0.0;
    if (Status p = ParseValue(*FindParameter(key), name, &v); !p.ok()) {
      throw ValueError(fmt::format("{}: {}", Field(keyword), p.message()));
    }
    out.push_back(static_cast<Enum>(static_cast<int>(v)));
  }
  return out;
}

StudyOut StudyFn(const PyScenario* scenario, const fs::path& out,
                 const std::vector<std::string>& laws,
                 const std::optional<std::vector<std::string>>& grips, const RunKeywords& k,
                 const py::object& report_masses, double tolerance, const py::object& samples,
                 const py::object& seed, const py::object& objective,
                 std::optional<int> threads_arg, const py::object& progress) {
  const Scenario s = WithOverrides(scenario, {{"samples", "monte_carlo.samples", samples},
                                              {"seed", "monte_carlo.seed", seed},
                                              {"objective", "tuning.objective", objective}});
  std::vector<std::string> warnings;
  const std::string path =
      scenario != nullptr && fs::exists(scenario->source) ? scenario->source : "";
  StudyOptions options;
  options.run = RunOptions(s, path, k, true, &warnings);
  options.run.recipe = RunRecipeOf(options.run, k);
  if (laws.empty()) throw ValueError(fmt::format("{}: give at least one law", Field("laws")));
  options.laws = Choices<FollowerLawKind>("laws", "follower.law", laws);
  const ParameterInfo& grip = *FindParameter("grip.kind");
  const auto all_grips = grip.Choices();
  options.grips = Choices<GripKind>(
      "grips", "grip.kind",
      grips.value_or(std::vector<std::string>(all_grips.begin(), all_grips.end())));
  if (std::optional<AxisValues> given = Axis("report_masses", report_masses)) {
    Check(ParseAxis("report_masses", *FindParameter("payload.mass"), *given, &options.report_masses,
                    &warnings));
  }
  options.tolerance = tolerance;
  Check(ValidateStudy(options));
  const int threads = Threads(threads_arg);
  StudyOut o;
  o.dir = MakeFolder(out.string(), StudyFiles(), kStudyFigureNames, {{"scenario", path}});
  Warn(warnings);
  FolderJob job;
  o.summary = job.Run(threads, progress, [&](const JobContext& c) {
    return RunStudy(options, o.dir, c, job.hooks,
                    [&](const std::string& d) { return job.Draw("study_plot.py", d); });
  });
  o.stages = std::move(job.stages);
  return o;
}

struct PlotOut {
  std::string dir;
  std::vector<std::string> data;
  DrawnFigures figures;
};

PlotOut PlotFn(const fs::path& dir_arg, const py::object& model_arg, const PyScenario* scenario,
               const py::object& fixed_arg) {
  const std::string dir = dir_arg.string();
  std::error_code ec;
  if (!fs::is_directory(dir, ec)) {
    throw ValueError(fmt::format("dir: {} is not a folder", EchoPath(dir)));
  }
  if (model_arg.is_none() && (scenario != nullptr || !fixed_arg.is_none())) {
    throw ValueError("scenario and fixed go with model");
  }
  IoPlan plan;
  std::optional<PyModel> model;
  Scenario s = scenario != nullptr ? scenario->value : Scenario{};
  FigureData data;
  if (!model_arg.is_none()) {
    model = ModelArg(model_arg);
    CheckScenario(s);
    const ScheduleModel& first = model->set.gains.front();
    std::optional<std::string> fixed_text;
    if (const ParameterInfo* gain = FindParameter(first.output_key);
        gain != nullptr && !fixed_arg.is_none()) {
      fixed_text = ValueText(*gain, fixed_arg);
    }
    Check(ParseFixedGain(first, fixed_text, &data.fixed));
    data.model = &first;
    if (model->set.gains.size() > 1) data.set = &model->set;
    data.scenario = &s;
    if (fs::exists(model->source, ec)) plan.AddInput("model", model->source);
    if (scenario != nullptr && fs::exists(scenario->source, ec)) {
      plan.AddInput("scenario", scenario->source);
    }
  }
  if (Status p = PlanFigures(dir, "dir", model ? &data : nullptr, &plan); !p.ok()) {
    throw ValueError(fmt::format("dir: {}; call tandemtune.run, or give model", p.message()));
  }
  Check(plan.Check());
  PlotOut o;
  o.dir = dir;
  CallerQueue calls;
  try {
    o.figures = RunJob(
        1, py::none(),
        [&](const JobContext& c) {
          if (model) {
            bool stopped = false;
            if (Status p = WriteFigureData(data, dir, c.stop, &stopped); !p.ok()) {
              throw std::runtime_error(p.message());
            }
            if (stopped) return DrawnFigures{};
          }
          return DrawOnCaller(calls, "plot.py", dir);
        },
        &calls);
  } catch (const Refused& e) {
    throw ValueError(e.what());
  }
  if (!o.figures.problem.empty()) throw std::runtime_error(Spelled(o.figures.problem));
  if (model) o.data = FigureDataFiles(data);
  return o;
}

// ---------------------------------------------------------------------------------------------
// Tuning the schedule itself.

struct TuneOut {
  TuneScheduleJobResult result;
  std::string report;  // report.md
  std::string dir;     // "" without a folder
  DrawnFigures figures;
  std::vector<std::string> stages;
};

// The text of a gain grid: as given, or a sequence of numbers as "a,b,c" (each its repr).
std::optional<std::string> GridText(const py::object& v) {
  if (v.is_none()) return std::nullopt;
  if (py::isinstance<py::str>(v)) return v.cast<std::string>();
  std::string text;
  for (const py::handle item : v) {
    text +=
        (text.empty() ? "" : ",") + py::repr(py::float_(Number(item, "gains"))).cast<std::string>();
  }
  return text;
}

TuneOut TuneScheduleFn(const py::object& table, const PyScenario* scenario,
                       const std::string& forms, const py::object& design_masses,
                       const py::object& validate_masses, const py::object& gains, int rules,
                       int max_evals, const std::optional<fs::path>& out, bool figures,
                       const py::object& samples, const py::object& seed,
                       std::optional<int> threads_arg, const py::object& progress) {
  TuneScheduleJob job;
  job.scenario = WithOverrides(
      scenario, {{"samples", "monte_carlo.samples", samples}, {"seed", "monte_carlo.seed", seed}});
  const std::string path =
      scenario != nullptr && fs::exists(scenario->source) ? scenario->source : "";
  job.scenario_file = path;
  const int threads = Threads(threads_arg);
  Check(ParseFormList(forms, &job.forms));
  TableArg(table, &job.table_file, &job.table_text);
  std::vector<std::string> warnings;
  const ParameterInfo& mass = *FindParameter("payload.mass");
  for (const auto& [field, given, masses] :
       {std::tuple{"design_masses", &design_masses, &job.design_masses},
        std::tuple{"validate_masses", &validate_masses, &job.validate_masses}}) {
    if (std::optional<AxisValues> values = Axis(field, *given)) {
      Check(ParseAxis(Field(field), mass, *values, &masses->emplace(), &warnings));
    }
  }
  job.gains = GridText(gains);
  job.rules = rules;
  job.max_evals = max_evals;
  Check(job.Validate());
  TuneOut o;
  OutputFolder folder;  // removed again unless the job ends with results, as the command's
  if (out) {
    const std::string table_path =
        py::isinstance<TableOut>(table) || job.table_file == "(csv text)" ? "" : job.table_file;
    o.dir = MakeFolder(
        out->string(), TuneScheduleFiles(job.forms),
        figures ? std::span<const char* const>(kTuneFigureNames) : std::span<const char* const>(),
        {{"table", table_path}, {"scenario", path}}, &folder);
  }
  Warn(warnings);
  std::mutex lock;
  job.on_progress = [&](const std::string& line) {
    const std::lock_guard<std::mutex> hold(lock);
    o.stages.push_back(line);
  };
  o.result = RunJob(threads, progress, [&](const JobContext& c) {
    job.context = c;
    return RunTuneScheduleJob(job);
  });
  Warn(o.result.warnings);
  Check(o.result.status);
  if (out) {
    folder.Keep();
    std::vector<std::pair<std::string, std::string>> files;
    for (const auto& [name, text] : o.result.files) {
      files.emplace_back((fs::path(o.dir) / name).string(), text);
    }
    if (Status p = WriteFilesAtomic(files); !p.ok()) RaiseOSError(EIO, p.message());
    if (figures) {
      std::string refused;
      o.figures = DrawNow("tune_plot.py", o.dir, &refused);
      if (!refused.empty()) throw ValueError(refused);
      if (!o.figures.problem.empty()) Warn({"no figures drawn: " + o.figures.problem});
    }
  }
  o.report = o.result.Report(o.figures.problem);
  if (out) {
    WriteOutputs({{"out", (fs::path(o.dir) / "report.md").string(), o.report}}, {});
  }
  return o;
}

// ---------------------------------------------------------------------------------------------
// Docstrings.

constexpr const char* kTableDoc =
    R"doc(A result table: the rows of a file the command line writes, as columns.

t.columns is the header's names in order; t[name] is that column as a numpy array: float64 for
numbers (nan where the file's cell is empty), int64 for counts, str for words. len(t) is the
number of rows, `name in t` tests a column, iter(t) gives the names, t.records is {name: array}
(pandas.DataFrame(t.records) makes a frame), and t.to_csv() is the file's bytes, byte for byte.
The arrays of numbers are read-only views of the C++ vectors, kept alive by the arrays.)doc";

constexpr const char* kSweepDoc = R"doc(`tandemtune sweep`'s results: one row per grid point.

Columns (`table`, a tandemtune.Table; the first two named after the grid's keys, mass_kg and
pz_rpm_per_N by default): the scheduling variable and the gain, err_m (the tuning metric over the
samples as the objective aggregates them [m], err_m_s for the IAE), status (ok, diverged,
failed, ...), peak_abs_m, max_m, min_m, rms_m [m], iae_m_s [m*s], final_m [m], one column per
further swept parameter, effort_rpm_per_s and tilt_peak_rad where tracked, with Monte Carlo
samples, samples_ok, err_mean_m, err_median_m, err_p95_m, err_worst_m, with weights objective.

to_csv() is the --out file's bytes; records the columns as {name: array}; summary the job's counts
and times (threads, done, total, rhs_evals, refine_evals, sweep_wall_s, refine_wall_s, wall_s);
save(path) writes to_csv() atomically.)doc";

constexpr const char* kTableResultDoc = R"doc(`tandemtune table`'s results: the adaptation table.

Columns (`table`; named after the keys, mass_kg and pz_..._rpm_per_N by default): mass_kg, the grid
optimum pz_grid_rpm_per_N and its error err_grid_m [m], the refined optimum pz_opt_rpm_per_N and
its error err_opt_m [m], evals (the refinement's runs), status (ok, at_bound, failed, ...),
nlopt_result; for a table of several gains each further gain's <gain>_grid_<unit> and
<gain>_opt_<unit>; with weights objective_grid, objective_opt. `sweep` is the sweep of the same
runs (a tandemtune.Table, the --sweep-out file: see SweepResult).

to_csv() is the --out file's bytes; records its columns; summary the counts and times;
save(path) writes to_csv() atomically.)doc";

constexpr const char* kValidationDoc = R"doc(`tandemtune validate`'s results.

Columns (`table`): mass_kg (the scheduling variable), pz_fixed_rpm_per_N and err_fixed_m [m] (the
fixed gain), pz_schedule_rpm_per_N and err_schedule_m (the schedule), pz_opt_rpm_per_N and
err_opt_m (the per-value optimum), opt_status; with Monte Carlo err_<case>_median_m, _p95_m and
_worst_m for each case; with weights objective_fixed, objective_schedule, objective_opt; then
status_schedule, growth_schedule [-], hover_schedule (stable, unstable, untrusted), near_opt (yes,
no or empty), acceptance (pass, fail, outside), acceptance_reason.

to_csv() is the --out file's bytes; verdict the console's lines; acceptance the verdict against
the scenario's acceptance limits as a dict (the summary file's "acceptance": passed, judged_values,
passed_values, outside_domain, judged, limits, worst_error, failures); passed is acceptance's.)doc";

constexpr const char* kAnalysisDoc =
    R"doc(`tandemtune analyze`'s results: the closed loop linearised at hover.

Columns (`table`): the grid's keys (mass_kg, pz_rpm_per_N, ...), stable (yes, no, untrusted),
rightmost_real_per_s [1/s], rightmost_hz [Hz], rightmost_damping [-], fastest_per_s [1/s] (the
right-most ones empty, nan, where untrusted), neutral_modes, states.

to_csv() is the --out file's bytes; points, stable (how many), untrusted (how many cannot be
judged), worst_real (the right-most real part of the trusted ones [1/s]), states, wall_s [s].)doc";

constexpr const char* kSimulationDoc = R"doc(One closed-loop run, as `tandemtune simulate`.

status ("ok", "diverged", "failed"), ok, reason; metrics: peak_abs, max, min, rms, final of Err_z
[m], iae [m*s], effort and tilt where tracked; t, the sample times [s], a numpy array; signals,
the columns of `simulate --out` by name (units in the names: err_z_m, follower_vz_mps, ...; a
name without its unit finds its column too: signals["err_z"]), each a read-only numpy view;
to_csv(), the --out file's bytes; report, the console summary; end_time [s], steps, rhs_evals;
monte_carlo: with samples, their summary (samples, samples_ok, mean, median, p95, worst,
objective, objective_kind, first_failed_sample, first_failure), else None.)doc";

constexpr const char* kCalibrationDoc = R"doc(`tandemtune calibrate`'s results.

scenario (the calibrated Scenario), params, estimate and standard_error ({key: value} in each
key's unit), correlation, singular_values, identifiability, cost and initial_cost (1/2 sum r^2),
per_target_rms, evaluations, iterations, termination, report (report.md without figures),
signals (per time-series signal: target, signal, unit, sigma [unit] and whether it was estimated,
rms [unit], ljung_box, lags, critical, white), autocorrelation (autocorrelation.csv as a Table),
console (the lines the command prints: each estimate, each target's RMS, the findings).
residuals (a tandemtune.Table, residuals.csv): target, file, point, mass_kg_or_t_s [kg or s],
gain_or_signal, measured, simulated, residual (scaled: cm for lengths). profile (profile.csv):
param, value [the param's unit], cost. residuals_csv and profile_csv are those files' bytes.)doc";

constexpr const char* kRunDoc = R"doc(`tandemtune run`'s results: the whole pipeline in one folder.

dir: the folder (report.md, sweep.csv, table.csv, model.json, pz_schedule.hpp, schedule.fis,
schedule.fll, validate.csv, scenario.yaml, the figures' data and figures/). table, sweep and
validation are its tables (tandemtune.Table: see TableResult, SweepResult and ValidationResult
for their columns), each to_csv() the folder's file; model the fitted Model; verdict the
validation's lines; passed whether the schedule passed the acceptance; figures the figures drawn
("figures/err_vs_pz.png", ...); stages the progress lines; wall_s [s].)doc";

constexpr const char* kStudyDoc =
    R"doc(The physical study's results (docs/physical.md): one run per (law, grip).

dir: the folder (study.md at its top, one subfolder per case); cases: one StudyCase each (name,
law, grip, verdict, error, ok_runs, grid_runs, endings, stable_points, untrusted_points,
worst_real [1/s], and run: the case's RunResult-like summary as dict); figures the study's
figures; stages the progress lines.)doc";

constexpr const char* kTuneScheduleDoc =
    R"doc(`tandemtune tune-schedule`'s results: the schedule forms compared.

comparison (a tandemtune.Table, comparison.csv): form, stage (two-stage or direct), parameters,
design_sum_m (the objective summed over the design masses [m]), validation_median_m [m],
median_ratio and worst_ratio (to the per-mass optimum at the held-out masses), worst_at_kg [kg],
evals. validation (validation.csv): form, stage, mass_kg, objective_m, optimum_m [m].
recommended: the form to fly ({form, stage, within_max_error, worst, why}, None when none has a
finite objective); report: report.md; summary: what the command prints at the end; warnings;
files: {name: text} of every file the folder holds but the figures; dir, figures (drawn with
out=) and stages (the progress lines).)doc";

// ---------------------------------------------------------------------------------------------

template <class T>
void BindTableResult(py::class_<T>& c) {
  c.def_readonly("table", &T::table, "The result's table (tandemtune.Table).")
      .def(
          "to_csv", [](const T& r) { return r.table.Text(); },
          "The file the command line writes, byte for byte.")
      .def_property_readonly(
          "csv", [](const T& r) { return r.table.Text(); }, "to_csv(), as a property.")
      .def_property_readonly(
          "records", [](py::object self) { return Records(self.attr("table")); },
          "The table's columns as {name: numpy array}.")
      .def(
          "save",
          [](const T& r, const fs::path& path) {
            WriteOutputs({{"path", path.string(), r.table.Text()}}, {});
          },
          py::arg("path"), "Writes to_csv() to `path` atomically.")
      .def("__repr__", [](const T& r) {
        return fmt::format("{}({} rows)",
                           py::str(py::type::of<T>().attr("__name__")).cast<std::string>(),
                           r.table.Rows());
      });
}

}  // namespace
}  // namespace tandemtune::python

PYBIND11_MODULE(_tandemtune, m) {
  using namespace tandemtune;
  using namespace tandemtune::python;
  m.doc() = "tandemtune's C++ half; use the package `tandemtune` (docs/python.md).";
  SilenceSolverLogging();  // Ceres reports through the fit's summary, not on stderr
  m.attr("__version__") = std::string(kVersion);
  m.attr("_source_dir") = std::string(TANDEMTUNE_SOURCE_DIR);
  g_warning = PyErr_NewExceptionWithDoc(
      "tandemtune.TandemtuneWarning", "What the command line prints as `tandemtune: warning: ...`.",
      PyExc_UserWarning, nullptr);
  m.attr("TandemtuneWarning") = py::handle(g_warning);

  // The defaults of every keyword: the option structs' own.
  const RefineOptions refine;
  const TsFitOptions fit;
  const CalibrationOptions calibration;
  const RunFolderOptions run_defaults;
  const ExportJob export_defaults;
  const TuneScheduleJob tune_defaults;
  const StudyOptions study_defaults;

  // --- The scenario.
  py::class_<PyScenario>(
      m, "Scenario",
      R"doc(A scenario: every parameter of the model and the numerics, by its dotted key.

Scenario() is the embedded paper scenario; Scenario.load(path) and Scenario.from_yaml(text) read
YAML on top of it (any subset of the keys). s[key] reads a value (float, int, or the choice's
name), s[key] = value sets one, checked against the schema: an unknown key raises KeyError, a bad
value ValueError, each with the command line's message. s.source says where it came from.)doc")
      .def(py::init<>())
      .def_static(
          "from_yaml", [](const std::string& text) { return FromYaml(text, "(yaml text)"); },
          py::arg("text"), "The scenario of a YAML text (a mapping of any subset of the keys).")
      .def_static(
          "load",
          [](const fs::path& path) {
            return FromYaml(Read(path.string(), kScenarioInput, "scenario"), path.string());
          },
          py::arg("path"), "The scenario of a YAML file; ValueError names the file and the line.")
      .def_readonly("source", &PyScenario::source)
      .def(
          "to_yaml", [](const PyScenario& s) { return ScenarioToYaml(s.value); },
          "Every key with its value and unit, as `tandemtune scenario` writes it.")
      .def(
          "save",
          [](const PyScenario& s, const fs::path& path) {
            WriteOutputs({{"path", path.string(), ScenarioToYaml(s.value)}}, {});
          },
          py::arg("path"), "Writes to_yaml() to `path` atomically.")
      .def("__getitem__",
           [](const PyScenario& s, const std::string& key) { return GetValue(s.value, key); })
      .def("__setitem__",
           [](PyScenario& s, const std::string& key, const py::object& value) {
             SetValue(s.value, key, value);
             ReadLog(s.value);
           })
      .def("__contains__",
           [](const PyScenario&, const std::string& key) { return FindParameter(key) != nullptr; })
      .def_static("keys", &Keys, "The schema's keys, in the YAML file's order.")
      .def("__iter__", [](const PyScenario&) { return py::iter(py::cast(Keys())); })
      .def(
          "items",
          [](const PyScenario& s) {
            py::list out;
            for (const std::string& k : Keys()) out.append(py::make_tuple(k, GetValue(s.value, k)));
            return out;
          },
          "[(key, value)] in the schema's order.")
      .def("copy", [](const PyScenario& s) { return PyScenario(s); })
      .def("__copy__", [](const PyScenario& s) { return PyScenario(s); })
      .def("__deepcopy__", [](const PyScenario& s, const py::object&) { return PyScenario(s); })
      .def(
          "set",
          [](const PyScenario& s, const py::kwargs& values) {
            PyScenario out = s;
            for (const auto& [k, v] : values) {
              std::string key = k.cast<std::string>();
              for (std::size_t at; (at = key.find("__")) != std::string::npos;) {
                key.replace(at, 2, ".");
              }
              SetValue(out.value, key, v);
            }
            ReadLog(out.value);
            return out;
          },
          "A copy with keys set, the dots of a key written as double underscores: "
          "s.set(follower__p_z=150, payload__mass=2).")
      .def(
          "validate", [](const PyScenario& s) { CheckScenario(s.value); },
          "Raises ValueError when the scenario as a whole is invalid (the runs check it too).")
      .def(
          "hash", [](const PyScenario& s) { return ScenarioHash(s.value); },
          "The scenario's identity: the same values, the same hash (a model's provenance).")
      .def(
          "differs",
          [](const PyScenario& a, const PyScenario& b) { return DifferingKeys(a.value, b.value); },
          py::arg("other"), "The keys whose values differ from `other`'s, in schema order.")
      .def("__eq__",
           [](const PyScenario& a, const py::object& b) {
             return py::isinstance<PyScenario>(b) &&
                    DifferingKeys(a.value, b.cast<const PyScenario&>().value).empty();
           })
      .def("__repr__", [](const PyScenario& s) {
        std::string out;
        for (const std::string& k : DifferingKeys(s.value, Scenario{})) {
          out += fmt::format("{}{}={}", out.empty() ? "" : ", ", k,
                             py::repr(GetValue(s.value, k)).cast<std::string>());
        }
        return "Scenario(" + out + ")";
      });
  m.def("schema", &Schema,
        "Every scenario key: {key: {unit, description, type, lower, upper, lower_open, "
        "upper_open, range, choices, default}}, in the order of the YAML file.");

  // --- The tables.
  py::class_<CsvTable>(m, "Table", kTableDoc)
      .def_property_readonly(
          "columns",
          [](const CsvTable& t) {
            std::vector<std::string> names;
            for (const CsvColumn& c : t.columns) names.push_back(c.name);
            return names;
          },
          "The column names, as the file's header row.")
      .def("__getitem__",
           [](py::object self, const std::string& name) {
             return Column(self, ColumnNamed(self.cast<const CsvTable&>(), name));
           })
      .def("__contains__",
           [](const CsvTable& t, const std::string& name) {
             for (const CsvColumn& c : t.columns) {
               if (c.name == name) return true;
             }
             return false;
           })
      .def("__iter__",
           [](const CsvTable& t) {
             std::vector<std::string> names;
             for (const CsvColumn& c : t.columns) names.push_back(c.name);
             return py::iter(py::cast(names));
           })
      .def("__len__", &CsvTable::Rows)
      .def_property_readonly("records", &Records, "{name: numpy array}, in the columns' order.")
      .def("to_csv", &CsvTable::Text, "The file's bytes: the header row, then one line per row.")
      .def(
          "save",
          [](const CsvTable& t, const fs::path& path) {
            WriteOutputs({{"path", path.string(), t.Text()}}, {});
          },
          py::arg("path"), "Writes to_csv() to `path` atomically.")
      .def("__repr__", [](const CsvTable& t) {
        return fmt::format("Table({} rows × {} columns)", t.Rows(), t.columns.size());
      });

  // --- One run.
  py::class_<Series>(m, "Signals",
                     "The signals of a run by column name (units in the names); a name without "
                     "its unit finds its column too. Each value a read-only numpy view.")
      .def("__getitem__",
           [](py::object self, const std::string& name) {
             return SeriesColumn(self, SignalIndex(self.cast<const Series&>(), name));
           })
      .def("__contains__",
           [](const Series& s, const std::string& name) {
             try {
               SignalIndex(s, name);
               return true;
             } catch (const py::key_error&) {
               return false;
             }
           })
      .def("__iter__", [](const Series& s) { return py::iter(py::cast(s.names)); })
      .def("__len__", [](const Series& s) { return s.names.size(); })
      .def("keys", [](const Series& s) { return s.names; })
      .def("items", [](py::object self) {
        py::list out;
        const Series& s = self.cast<const Series&>();
        for (std::size_t j = 0; j < s.names.size(); ++j) {
          out.append(py::make_tuple(s.names[j], SeriesColumn(self, j)));
        }
        return out;
      });
  py::class_<SimulationOut>(m, "SimulationResult", kSimulationDoc)
      .def_property_readonly("status",
                             [](const SimulationOut& o) { return ToString(o.run.status); })
      .def_property_readonly("ok",
                             [](const SimulationOut& o) { return o.run.status == RunStatus::kOk; })
      .def_property_readonly("reason",
                             [](const SimulationOut& o) { return std::string(o.run.reason); })
      .def_property_readonly("metrics",
                             [](const SimulationOut& o) { return MetricsDict(o.run.metrics); })
      .def_readonly("report", &SimulationOut::report)
      .def_property_readonly("end_time", [](const SimulationOut& o) { return o.run.end_time; })
      .def_property_readonly("steps", [](const SimulationOut& o) { return o.run.stats.steps; })
      .def_property_readonly("rhs_evals",
                             [](const SimulationOut& o) { return o.run.stats.rhs_evals; })
      .def_property_readonly("monte_carlo", &MonteCarloDict)
      .def_property_readonly("t",
                             [](py::object self) {
                               const Series& s = self.cast<const SimulationOut&>().series;
                               py::array_t<double> a({static_cast<py::ssize_t>(s.t.size())},
                                                     s.t.data(), self);
                               a.attr("setflags")(py::arg("write") = false);
                               return a;
                             })
      .def_readonly("signals", &SimulationOut::series)
      .def(
          "to_csv", [](const SimulationOut& o) { return o.series.csv; }, "The --out file's bytes.")
      .def_property_readonly("csv", [](const SimulationOut& o) { return o.series.csv; })
      .def("__repr__", [](const SimulationOut& o) {
        return fmt::format("SimulationResult(status='{}', peak_abs={:.9g} m)",
                           ToString(o.run.status), o.run.metrics.peak_abs);
      });
  m.def(
      "simulate", &SimulateFn, py::arg("scenario") = py::none(), py::kw_only(),
      py::arg("mass") = py::none(), py::arg("pz") = py::none(), py::arg("integrator") = py::none(),
      py::arg("samples") = py::none(), py::arg("seed") = py::none(),
      py::arg("objective") = py::none(), py::arg("progress") = py::none(),
      R"doc(One closed-loop run of `scenario` (default: the embedded one), as `tandemtune simulate`.

mass [kg], pz [rpm/N] and integrator override the scenario's payload.mass, follower.p_z and
simulation.integrator; samples and seed ask for Monte Carlo samples besides the nominal run
(docs/robust.md), objective sets tuning.objective. Returns a SimulationResult.)doc");

  // --- The grid jobs.
  py::class_<SweepOut> sweep_result(m, "SweepResult", kSweepDoc);
  BindTableResult(sweep_result);
  sweep_result.def_property_readonly(
      "summary", [](const SweepOut& o) { return SummaryDict(o.summary, o.threads); });
  py::class_<TableOut> table_result(m, "TableResult", kTableResultDoc);
  BindTableResult(table_result);
  table_result.def_readonly("sweep", &TableOut::sweep, "The sweep of the same runs (a Table).")
      .def_property_readonly(
          "sweep_csv", [](const TableOut& o) { return o.sweep.Text(); },
          "The --sweep-out file's bytes.")
      .def_property_readonly("sweep_records",
                             [](py::object self) { return Records(self.attr("sweep")); })
      .def_property_readonly("summary",
                             [](const TableOut& o) { return SummaryDict(o.summary, o.threads); });
  py::class_<ValidationOut> validation_result(m, "ValidationResult", kValidationDoc);
  BindTableResult(validation_result);
  validation_result.def_readonly("verdict", &ValidationOut::verdict)
      .def_readonly("passed", &ValidationOut::passed)
      .def_property_readonly("acceptance",
                             [](const ValidationOut& o) {
                               return py::module_::import("json").attr("loads")(o.acceptance_json);
                             })
      .def_property_readonly(
          "summary", [](const ValidationOut& o) { return SummaryDict(o.summary, o.threads); });
  py::class_<AnalysisOut> analysis_result(m, "AnalysisResult", kAnalysisDoc);
  BindTableResult(analysis_result);
  analysis_result.def_readonly("points", &AnalysisOut::points)
      .def_property_readonly("stable", [](const AnalysisOut& o) { return o.stability.stable; })
      .def_property_readonly("untrusted",
                             [](const AnalysisOut& o) { return o.stability.untrusted; })
      .def_property_readonly("worst_real",
                             [](const AnalysisOut& o) { return o.stability.worst_real; })
      .def_readonly("states", &AnalysisOut::states)
      .def_readonly("wall_s", &AnalysisOut::wall_s);

  const auto grid_args = [](const py::object& masses, const py::object& pz, const py::object& by,
                            const py::object& gain, const py::object& sweep) {
    return GridKeywords{by, masses, pz, gain, sweep};
  };
  m.def(
      "sweep",
      [grid_args](const PyScenario* s, const py::object& masses, const py::object& pz,
                  const py::object& by, const py::object& gain, const py::object& sweep,
                  const py::object& samples, const py::object& seed, const py::object& objective,
                  std::optional<int> threads, const py::object& progress) {
        return SweepFn(s, grid_args(masses, pz, by, gain, sweep), samples, seed, objective, threads,
                       progress);
      },
      py::arg("scenario") = py::none(), py::kw_only(), py::arg("masses") = py::none(),
      py::arg("pz") = py::none(), py::arg("by") = py::none(), py::arg("gain") = py::none(),
      py::arg("sweep") = py::none(), py::arg("samples") = py::none(), py::arg("seed") = py::none(),
      py::arg("objective") = py::none(), py::arg("threads") = py::none(),
      py::arg("progress") = py::none(),
      R"doc(The closed loop at every grid point, as `tandemtune sweep`. Returns a SweepResult.

masses / pz: the values of payload.mass [kg] and follower.p_z [rpm/N], a sequence of numbers or the
command line's text ("a:step:b", "a,b,c"); None: the command line's grid (0:0.25:5, 0.25:0.25:5
where the coupling has a beam, and 40:5:210). by / gain: another scheduling variable or gain as
(key, values) or "key=values"; sweep: further parameters, one or a list of those. samples, seed,
objective: Monte Carlo (docs/robust.md). threads: default all cores. progress(stage, done,
total) is called as the job goes.)doc");
  m.def(
      "table",
      [grid_args](const PyScenario* s, const py::object& masses, const py::object& pz,
                  const py::object& by, const py::object& gain, const py::object& samples,
                  const py::object& seed, const py::object& objective, double xtol, double ftol,
                  int max_evals, std::optional<int> threads, const py::object& progress) {
        return TableFn(s, grid_args(masses, pz, by, gain, py::none()), samples, seed, objective,
                       xtol, ftol, max_evals, threads, progress);
      },
      py::arg("scenario") = py::none(), py::kw_only(), py::arg("masses") = py::none(),
      py::arg("pz") = py::none(), py::arg("by") = py::none(), py::arg("gain") = py::none(),
      py::arg("samples") = py::none(), py::arg("seed") = py::none(),
      py::arg("objective") = py::none(), py::arg("xtol") = refine.xtol_abs,
      py::arg("ftol") = refine.ftol_abs, py::arg("max_evals") = refine.max_evals,
      py::arg("threads") = py::none(), py::arg("progress") = py::none(),
      R"doc(The adaptation table, as `tandemtune table`. Returns a TableResult.

The best gain per value of the scheduling variable, grid then refined by NLopt: xtol [the gain's
unit], ftol [m] and max_evals are the refinement's (RefineOptions). gain may be a list for a table
of several gains refined jointly; the grid's keywords as sweep().)doc");
  m.def(
      "analyze",
      [grid_args](const PyScenario* s, const py::object& masses, const py::object& pz,
                  const py::object& by, const py::object& gain, const py::object& sweep,
                  double tolerance, const std::string& margins, std::optional<int> threads,
                  const py::object& progress) {
        return AnalyzeFn(s, grid_args(masses, pz, by, gain, sweep), tolerance, margins, threads,
                         progress);
      },
      py::arg("scenario") = py::none(), py::kw_only(), py::arg("masses") = py::none(),
      py::arg("pz") = py::none(), py::arg("by") = py::none(), py::arg("gain") = py::none(),
      py::arg("sweep") = py::none(), py::arg("tolerance") = study_defaults.tolerance,
      py::arg("margins") = "", py::arg("threads") = py::none(), py::arg("progress") = py::none(),
      R"doc(The closed loop linearised at hover at every grid point, as `tandemtune analyze`.

tolerance [1/s]: an eigenvalue below it in modulus counts as neutral. margins: a loop to break
(follower_z, follower_x, follower_y, leader_z), whose margins join the table as
`analyze --margins` writes them (docs/analysis.md). Returns an AnalysisResult.)doc");

  // --- The schedule.
  py::class_<PyModel>(m, "Model", R"doc(A fitted schedule (`tandemtune fit`'s model.json).

model(x) is the gain at the scheduling variable x (a number, giving a float, or any numpy array,
vectorised without the GIL; x is clamped to the domain). A model of several gains gives one more
axis, the gains in `gains` order. Model.load(path), Model.from_json(text), to_json() and
save(path) read and write the model file, byte for byte fit's.)doc")
      .def_static(
          "from_json", [](const std::string& text) { return ModelFromJson(text, "(json text)"); },
          py::arg("text"))
      .def_static("load", &LoadModel, py::arg("path"))
      .def_readonly("source", &PyModel::source)
      .def(
          "to_json", [](const PyModel& m) { return SetToJson(m.set); },
          "The model file's bytes, as `tandemtune fit` writes them.")
      .def(
          "save",
          [](const PyModel& m, const fs::path& path) {
            WriteOutputs({{"path", path.string(), SetToJson(m.set)}}, {});
          },
          py::arg("path"))
      .def(
          "__call__", [](const PyModel& m, const py::object& x) { return Evaluate(m.set, x); },
          py::arg("x"))
      .def_property_readonly(
          "input",
          [](const PyModel& m) {
            return py::make_tuple(m.set.gains[0].input_key, m.set.gains[0].input_unit);
          },
          "(key, unit) of the scheduling variable.")
      .def_property_readonly(
          "gains", [](const PyModel& m) { return PerGain(m, &ScheduleModel::output_key); },
          "The gains' scenario keys, in the model's order.")
      .def_property_readonly(
          "units", [](const PyModel& m) { return PerGain(m, &ScheduleModel::output_unit); },
          "The gains' units, in the same order.")
      .def_property_readonly("domain",
                             [](const PyModel& m) {
                               return py::make_tuple(m.set.gains[0].domain_min,
                                                     m.set.gains[0].domain_max);
                             })
      .def_property_readonly(
          "fit_reports",
          [](const PyModel& m) {
            py::list out;
            for (const ScheduleModel& g : m.set.gains) out.append(FitReportDict(g));
            return out;
          },
          "Per gain: form, points, rmse, max_abs_error, loo_rmse [the gain's unit], loo_method, "
          "iterations, starts, termination, rules, parameters.")
      .def(
          "report",
          [](const PyModel& m, const std::string& table_name) {
            std::string out;
            for (const ScheduleModel& g : m.set.gains) out += FitReport(g, table_name);
            return out;
          },
          py::arg("table_name") = "(table)", "`tandemtune fit`'s console summary.")
      .def("__eq__",
           [](const PyModel& a, const py::object& b) {
             return py::isinstance<PyModel>(b) && a.set == b.cast<const PyModel&>().set;
           })
      .def("__repr__", [](const PyModel& m) {
        std::string gains;
        for (const ScheduleModel& g : m.set.gains)
          gains += (gains.empty() ? "" : ",") + g.output_key;
        const ScheduleModel& g = m.set.gains[0];
        return fmt::format("Model({} on {}, {}, rmse {:.4g})", gains, g.input_key,
                           ToString(g.Spec()), g.fit.rmse);
      });
  m.def("fit", &FitFn, py::arg("table"), py::kw_only(), py::arg("form") = ToString(FormSpec{}),
        py::arg("rules") = fit.rules, py::arg("membership") = ToString(fit.membership),
        py::arg("restarts") = fit.restarts, py::arg("smoothing") = fit.smoothing,
        py::arg("loo") = ToString(fit.loo), py::arg("scenario") = py::none(),
        py::arg("keep_at_bound") = false, py::arg("progress") = py::none(),
        R"doc(The gain schedule of an adaptation table, as `tandemtune fit`. Returns a Model.

table: a TableResult, a path, or the CSV's text (a str with a newline); the provenance records the
path as given. form: ts, analytic (needs scenario), poly:N or lut:N; rules, membership, restarts,
smoothing and loo are the Takagi-Sugeno fit's options (TsFitOptions); keep_at_bound fits the rows
whose optimum lies at an end of the gain grid too.)doc");
  m.def(
      "export", &ExportFn, py::arg("model"), py::kw_only(), py::arg("header") = py::none(),
      py::arg("fis") = py::none(), py::arg("fll") = py::none(), py::arg("controller") = py::none(),
      py::arg("name") = export_defaults.name,
      py::arg("single_precision") = export_defaults.single_precision,
      py::arg("nan_output") = py::none(), py::arg("rate_hz") = export_defaults.rate_hz,
      py::arg("scenario") = py::none(), py::arg("acceptance") = py::none(),
      R"doc(The schedule as a C++ header, a MATLAB/Octave .fis and a fuzzylite .fll, and the follower's law as flight code, as `tandemtune export`.

model: a Model or a model file's path. Each of header, fis, fll and controller is a path to write
(atomically, all or none, after every output is checked) or True for the text only. name: the C
identifier (default: pz_schedule for P_Z); single_precision: the header and the controller in
float; nan_output: what a NaN input returns, a number for a model of one gain or {gain key:
number}; controller: the follower's whole law discretised at rate_hz [Hz], its gains scheduled
by the model, for `scenario` (default: the embedded one; docs/controller.md); acceptance: the
summary file of this model's validation (validate's .summary.json), named in the exports. The
request is the library's ExportJob. Returns {"header": text, ...} for those asked for.)doc");
  m.def(
      "validate",
      [](const py::object& model, const PyScenario* s, const py::object& masses,
         const py::object& by, const py::object& pz, const py::object& gain,
         const py::object& fixed, const py::object& samples, const py::object& seed,
         const py::object& objective, double xtol, double ftol, int max_evals,
         std::optional<int> threads, const py::object& progress) {
        return ValidateFn(model, s, GridKeywords{by, masses, pz, gain, py::none()}, fixed, samples,
                          seed, objective, xtol, ftol, max_evals, threads, progress);
      },
      py::arg("model"), py::arg("scenario") = py::none(), py::kw_only(),
      py::arg("masses") = py::none(), py::arg("by") = py::none(), py::arg("pz") = py::none(),
      py::arg("gain") = py::none(), py::arg("fixed") = py::none(), py::arg("samples") = py::none(),
      py::arg("seed") = py::none(), py::arg("objective") = py::none(),
      py::arg("xtol") = refine.xtol_abs, py::arg("ftol") = refine.ftol_abs,
      py::arg("max_evals") = refine.max_evals, py::arg("threads") = py::none(),
      py::arg("progress") = py::none(),
      R"doc(The schedule in closed loop against a fixed gain and the per-value optimum, as `tandemtune validate`.

model: a Model or a model file's path. fixed: the fixed gain [its unit] (None: 200 rpm/N for P_Z).
The values: 50 steps over the model's domain unless masses or by give others; pz or gain: the grid
the optimum is searched over; xtol, ftol, max_evals its refinement. Returns a ValidationResult; a
failed acceptance is a result, not an exception.)doc");

  // --- Calibration.
  py::class_<CalibrationOut>(m, "CalibrationResult", kCalibrationDoc)
      .def_property_readonly("scenario",
                             [](const CalibrationOut& o) {
                               return PyScenario{o.result.calibrated, "(calibrated)"};
                             })
      .def_property_readonly("params",
                             [](const CalibrationOut& o) {
                               std::vector<std::string> keys;
                               for (const CalibrationParam& p : o.options.params) {
                                 keys.emplace_back(p.param->key);
                               }
                               return keys;
                             })
      .def_property_readonly("estimate",
                             [](const CalibrationOut& o) { return ByParam(o, o.result.estimate); })
      .def_property_readonly(
          "standard_error",
          [](const CalibrationOut& o) { return ByParam(o, o.result.standard_error); })
      .def_property_readonly("correlation",
                             [](const CalibrationOut& o) { return o.result.correlation; })
      .def_property_readonly("singular_values",
                             [](const CalibrationOut& o) { return o.result.singular_values; })
      .def_property_readonly("identifiability",
                             [](const CalibrationOut& o) { return o.result.identifiability; })
      .def_property_readonly("cost", [](const CalibrationOut& o) { return o.result.cost; })
      .def_property_readonly("initial_cost",
                             [](const CalibrationOut& o) { return o.result.initial_cost; })
      .def_property_readonly("per_target_rms",
                             [](const CalibrationOut& o) { return o.result.per_target_rms; })
      .def_property_readonly("evaluations",
                             [](const CalibrationOut& o) { return o.result.evaluations; })
      .def_property_readonly("iterations",
                             [](const CalibrationOut& o) { return o.result.iterations; })
      .def_property_readonly("termination",
                             [](const CalibrationOut& o) { return o.result.termination; })
      .def_readonly("report", &CalibrationOut::report)
      .def_readonly("console", &CalibrationOut::console)
      .def_readonly("residuals", &CalibrationOut::residuals)
      .def_readonly("profile", &CalibrationOut::profile)
      .def_readonly("autocorrelation", &CalibrationOut::autocorrelation)
      .def_property_readonly("signals",
                             [](const CalibrationOut& o) {
                               py::list out;
                               for (const SignalFit& f : o.result.signals) {
                                 py::dict d;
                                 d["target"] = f.target;
                                 d["signal"] = f.signal;
                                 d["unit"] = f.unit;
                                 d["sigma"] = f.sigma;
                                 d["estimated"] = f.estimated;
                                 d["rms"] = f.rms;
                                 d["ljung_box"] = f.ljung_box;
                                 d["lags"] = f.lags;
                                 d["critical"] = f.critical;
                                 d["white"] = f.white;
                                 out.append(d);
                               }
                               return out;
                             })
      .def_property_readonly("residuals_csv",
                             [](const CalibrationOut& o) { return o.residuals.Text(); })
      .def_property_readonly("profile_csv",
                             [](const CalibrationOut& o) { return o.profile.Text(); })
      .def_property_readonly("scenario_yaml", [](const CalibrationOut& o) {
        return ScenarioToYaml(o.result.calibrated);
      });
  m.def("calibrate", &CalibrateFn, py::arg("targets"), py::arg("params"),
        py::arg("scenario") = py::none(), py::kw_only(), py::arg("starts") = calibration.starts,
        py::arg("max_iterations") = calibration.max_iterations, py::arg("step") = calibration.step,
        py::arg("gains") = py::none(), py::arg("samples") = py::none(),
        py::arg("seed") = py::none(), py::arg("ulog_map") = py::none(),
        py::arg("noise") = py::none(), py::arg("window") = py::none(),
        py::arg("threads") = py::none(), py::arg("progress") = py::none(),
        R"doc(The scenario's unknown parameters fitted to measured data, as `tandemtune calibrate`.

targets: (kind, path) or (kind, path, weight), kind "sweep", "table" or "timeseries", one or a
list; params: "KEY=LO:HI" or "KEY=LO:HI:log", one or a list; starts, max_iterations and step are
the search's (CalibrationOptions); gains: the grid of a table target's nested optimum (None: the
command line's 40:5:210); ulog_map: the CSV mapping a timeseries target's PX4 ULog (a .ulg file)
to the signals, as --ulog-map. Returns a CalibrationResult.)doc");

  // --- Tuning the schedule itself.
  py::class_<TuneOut>(m, "TuneScheduleResult", kTuneScheduleDoc)
      .def_property_readonly("comparison", [](const TuneOut& o) { return o.result.comparison; })
      .def_property_readonly("validation", [](const TuneOut& o) { return o.result.validation; })
      .def_property_readonly("recommended",
                             [](const TuneOut& o) -> py::object {
                               const FormRecommendation& r = o.result.recommendation;
                               if (r.row >= o.result.rows.size()) return py::none();
                               py::dict d;
                               d["form"] = o.result.rows[r.row].form;
                               d["stage"] = o.result.rows[r.row].stage;
                               d["within_max_error"] = r.within_max_error;
                               d["worst"] = r.worst;
                               d["why"] = r.why;
                               return d;
                             })
      .def_property_readonly("report", [](const TuneOut& o) { return o.report; })
      .def_property_readonly("summary",
                             [](const TuneOut& o) { return o.result.Summary(o.figures.problem); })
      .def_property_readonly("warnings", [](const TuneOut& o) { return o.result.warnings; })
      .def_property_readonly("files",
                             [](const TuneOut& o) {
                               py::dict d;
                               for (const auto& [name, text] : o.result.files)
                                 d[py::str(name)] = text;
                               d["report.md"] = o.report;
                               return d;
                             })
      .def_readonly("dir", &TuneOut::dir)
      .def_property_readonly("figures", [](const TuneOut& o) { return o.figures.figures; })
      .def_readonly("stages", &TuneOut::stages)
      .def("__repr__", [](const TuneOut& o) {
        return fmt::format("TuneScheduleResult({} rows)", o.result.rows.size());
      });
  std::string default_forms;
  for (const FormSpec& f : tune_defaults.forms) {
    default_forms += (default_forms.empty() ? "" : ",") + ToString(f);
  }
  m.def(
      "tune_schedule", &TuneScheduleFn, py::arg("table"), py::arg("scenario") = py::none(),
      py::kw_only(), py::arg("forms") = default_forms, py::arg("design_masses") = py::none(),
      py::arg("validate_masses") = py::none(), py::arg("gains") = py::none(),
      py::arg("rules") = tune_defaults.rules, py::arg("max_evals") = tune_defaults.max_evals,
      py::arg("out") = py::none(), py::arg("figures") = true, py::arg("samples") = py::none(),
      py::arg("seed") = py::none(), py::arg("threads") = py::none(),
      py::arg("progress") = py::none(),
      R"doc(Each schedule form fitted to an adaptation table, tuned end to end on the closed loop and compared at held-out masses, as `tandemtune tune-schedule` (docs/optimize.md).

table: a TableResult, a path, or the CSV's text, tuned for `scenario` (default: the embedded one).
forms: the forms compared (ts, analytic, poly:N, lut:N); design_masses [kg]: whose summed
objective is minimised (None: the table's); validate_masses [kg]: the held-out ones (None: midway
between the design masses); gains: the per-mass optimum's grid there, a text or numbers (None:
40:10:210 for P_Z); rules: the ts form's; max_evals: evaluations of the summed objective per
form. The request is the library's TuneScheduleJob, its defaults and checks. out: a folder to
write the command's files into (figures=False draws none). Returns a TuneScheduleResult.)doc");

  // --- The run folder, the study, the figures.
  py::class_<RunOut>(m, "RunResult", kRunDoc)
      .def_readonly("dir", &RunOut::dir)
      .def_readonly("table", &RunOut::table)
      .def_readonly("sweep", &RunOut::sweep)
      .def_readonly("validation", &RunOut::validation)
      .def_property_readonly("model",
                             [](const RunOut& o) {
                               return PyModel{o.summary.set, "(run)"};
                             })
      .def_property_readonly("verdict",
                             [](const RunOut& o) { return o.summary.validation.verdict; })
      .def_property_readonly("passed",
                             [](const RunOut& o) { return o.summary.validation.acceptance.passed; })
      .def_property_readonly("figures", [](const RunOut& o) { return o.summary.figures.figures; })
      .def_readonly("stages", &RunOut::stages)
      .def_property_readonly("wall_s", [](const RunOut& o) { return o.summary.wall_s; })
      .def("__repr__", [](const RunOut& o) {
        return fmt::format("RunResult({}, {})", EchoPath(o.dir),
                           o.summary.validation.acceptance.passed ? "passed" : "FAILED");
      });
  py::class_<StudyCase>(m, "StudyCase", "One (law, grip) of a study: its run and its verdict.")
      .def_readonly("name", &StudyCase::name)
      .def_property_readonly(
          "law",
          [](const StudyCase& c) {
            return std::string(
                FindParameter("follower.law")->Choices()[static_cast<std::size_t>(c.law)]);
          })
      .def_property_readonly(
          "grip",
          [](const StudyCase& c) {
            return std::string(
                FindParameter("grip.kind")->Choices()[static_cast<std::size_t>(c.grip)]);
          })
      .def_property_readonly("verdict", &CaseVerdict)
      .def_property_readonly("error", [](const StudyCase& c) { return c.run.status.message(); })
      .def_readonly("ok_runs", &StudyCase::ok_runs)
      .def_readonly("grid_runs", &StudyCase::grid_runs)
      .def_readonly("endings", &StudyCase::endings)
      .def_readonly("stable_points", &StudyCase::stable_points)
      .def_readonly("untrusted_points", &StudyCase::untrusted_points)
      .def_readonly("worst_real", &StudyCase::worst_real);
  py::class_<StudyOut>(m, "StudyResult", kStudyDoc)
      .def_readonly("dir", &StudyOut::dir)
      .def_property_readonly("cases", [](const StudyOut& o) { return o.summary.cases; })
      .def_property_readonly("figures", [](const StudyOut& o) { return o.summary.figures.figures; })
      .def_readonly("stages", &StudyOut::stages);
  py::class_<PlotOut>(m, "PlotResult",
                      "What plot() wrote: dir, data (the figure data files written, names in "
                      "dir; empty without a model), figures (figures/... drawn), matplotlib (its "
                      "version).")
      .def_readonly("dir", &PlotOut::dir)
      .def_readonly("data", &PlotOut::data)
      .def_property_readonly("figures", [](const PlotOut& o) { return o.figures.figures; })
      .def_property_readonly("matplotlib", [](const PlotOut& o) { return o.figures.matplotlib; });

  const auto run_keywords = [](const py::object& masses, const py::object& pz,
                               const py::object& gain, const py::object& validate_masses,
                               double fixed, int rules, bool keep_at_bound, bool fresh) {
    return RunKeywords{masses, pz, gain, validate_masses, fixed, rules, keep_at_bound, fresh};
  };
  m.def(
      "run",
      [run_keywords](
          const PyScenario* s, const fs::path& out, const py::object& masses, const py::object& pz,
          const py::object& gain, const py::object& validate_masses, double fixed, int rules,
          bool keep_at_bound, bool fresh, const py::object& samples, const py::object& seed,
          const py::object& objective, std::optional<int> threads, const py::object& progress) {
        return RunFn(
            s, out,
            run_keywords(masses, pz, gain, validate_masses, fixed, rules, keep_at_bound, fresh),
            samples, seed, objective, threads, progress);
      },
      py::arg("scenario") = py::none(), py::kw_only(), py::arg("out"),
      py::arg("masses") = py::none(), py::arg("pz") = py::none(), py::arg("gain") = py::none(),
      py::arg("validate_masses") = py::none(), py::arg("fixed") = run_defaults.fixed,
      py::arg("rules") = run_defaults.fit.rules, py::arg("keep_at_bound") = false,
      py::arg("fresh") = false, py::arg("samples") = py::none(), py::arg("seed") = py::none(),
      py::arg("objective") = py::none(), py::arg("threads") = py::none(),
      py::arg("progress") = py::none(),
      R"doc(The whole pipeline into the folder `out`, as `tandemtune run`. Returns a RunResult.

Sweep and table (masses [kg], pz [rpm/N], gain: further gains tuned jointly, as table()), fit
(rules, keep_at_bound), export, validate (validate_masses [kg], default 50 steps over the
table's masses; fixed: the gain compared with [rpm/N]), the figures' data, the figures (drawn
by the plotting script with this interpreter) and report.md, with stable file names. Every file
but report.md's recipes is the command line's, byte for byte. The checkpoints stay until the run
is done: an interrupted run resumes when called again (fresh discards another run's).)doc");
  m.def(
      "study",
      [run_keywords](const PyScenario* s, const fs::path& out, const std::vector<std::string>& laws,
                     const std::optional<std::vector<std::string>>& grips, const py::object& masses,
                     const py::object& pz, const py::object& validate_masses,
                     const py::object& report_masses, double fixed, int rules, bool keep_at_bound,
                     bool fresh, double tolerance, const py::object& samples,
                     const py::object& seed, const py::object& objective,
                     std::optional<int> threads, const py::object& progress) {
        return StudyFn(s, out, laws, grips,
                       run_keywords(masses, pz, py::none(), validate_masses, fixed, rules,
                                    keep_at_bound, fresh),
                       report_masses, tolerance, samples, seed, objective, threads, progress);
      },
      py::arg("scenario") = py::none(), py::kw_only(), py::arg("out"), py::arg("laws"),
      py::arg("grips") = py::none(), py::arg("masses") = py::none(), py::arg("pz") = py::none(),
      py::arg("validate_masses") = py::none(), py::arg("report_masses") = py::none(),
      py::arg("fixed") = run_defaults.fixed, py::arg("rules") = run_defaults.fit.rules,
      py::arg("keep_at_bound") = false, py::arg("fresh") = false,
      py::arg("tolerance") = study_defaults.tolerance, py::arg("samples") = py::none(),
      py::arg("seed") = py::none(), py::arg("objective") = py::none(),
      py::arg("threads") = py::none(), py::arg("progress") = py::none(),
      R"doc(The study of docs/physical.md into `out`, as `tandemtune run --laws`: run()'s pipeline for every follower law in `laws` and grip in `grips` (default: every grip), side by side, with study.md comparing them. Returns a StudyResult.

masses default 0.25:0.25:5 (the beam refuses lighter payloads); report_masses: the study table's
masses (default: chosen from the grid); tolerance [1/s]: analyze's neutral modes; the rest as
run().)doc");
  m.def(
      "plot", &PlotFn, py::arg("dir"), py::kw_only(), py::arg("model") = py::none(),
      py::arg("scenario") = py::none(), py::arg("fixed") = py::none(),
      R"doc(The figures of a run folder, as `tandemtune plot`: scripts/plot.py draws them into dir/figures.

dir needs sweep.csv and table.csv (and what run() writes); with model (a Model or a path) and
scenario, the figures' data are written first: the schedule curve, the membership functions, the
waveforms with the fixed gain `fixed` [the gain's unit]. Returns a PlotResult.)doc");
}
