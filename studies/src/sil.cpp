#include "tandemtune/studies/sil.hpp"

#include <dlfcn.h>
#include <fcntl.h>
#include <fmt/format.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <atomic>
#include <climits>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <limits>
#include <regex>

#include "tandemtune/core/composition.hpp"
#include "tandemtune/core/scenario_schema.hpp"
#include "tandemtune/core/scenario_yaml.hpp"
#include "tandemtune/core/text.hpp"
#include "tandemtune/core/uncertainty.hpp"
#include "tandemtune/engine/csv_tables.hpp"
#include "tandemtune/engine/file_io.hpp"
#include "tandemtune/engine/fit_schedule.hpp"
#include "tandemtune/optimize/sweep.hpp"
#include "tandemtune/studies/controller_export.hpp"
#include "tandemtune/studies/report.hpp"

extern char** environ;

namespace tandemtune {

// The wrapper's C-linkage entry points (the wrapper source below defines them).
struct CompiledController::Api {
  void* (*create)();
  void (*destroy)(void*);
  void (*reset)(void*);
  unsigned (*step)(void*, const double* in, double* out);
  const char* (*law)();
  double (*rate)();
  int (*real_bytes)();
  void (*gains)(double payload, double* p_z, double* d_z);
  long (*routine_samples)();
};

namespace {
// What the pre-flight routine of a header reads in the loop (LoadedController::Reset).
struct PreflightWorld {
  /// The readings' averages over the phases [N], [m/s²]: on the ground, unloaded, the force
  /// sensor's; in the hover the force sensor's and the accelerometer's.
  double ground_force[3] = {}, hover_force[3] = {}, hover_accel[3] = {};
  double hover_rpm = 0.0;        ///< the speed the rotors hold the hover at (M61) [rpm]
  double told_payload = 0.0;     ///< [kg]
  double weight_removed = 0.0;   ///< the weight share the plant's sensor removes (M46) [N]
  double plant_hover_rpm = 0.0;  ///< the plant's trim, which the code's hover speed replaces [rpm]
};
}  // namespace

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

// The wrapper: the generated class behind plain functions of double arrays, in the order of
// ControllerReadings (force, accel, vel, pos, payload, direction, direction_rate, far_accel) and
// ControllerCommands (roll, pitch, collective). The far-end fields are set only where the header's
// inputs have them (detected at compile time), so one wrapper serves every law.
std::string WrapperSource(const std::string& header, const std::string& name) {
  return fmt::format(R"(// tandemtune sil: the generated controller behind C-linkage functions.
#include "{0}"
#include <type_traits>

namespace {{
namespace g = tandemtune::generated;
typedef g::{1} Controller;
typedef g::{1}_inputs Inputs;
typedef g::{1}_outputs Outputs;
typedef std::remove_reference<decltype(Inputs().force_N[0])>::type Real;

template <class I>
auto SetFarEnd(I& in, const double* v, int) -> decltype(in.dir[0], void()) {{
  for (int i = 0; i < 3; ++i) {{
    in.dir[i] = static_cast<Real>(v[13 + i]);
    in.dir_rate_1_s[i] = static_cast<Real>(v[16 + i]);
    in.far_accel_m_s2[i] = static_cast<Real>(v[19 + i]);
  }}
}}
template <class I>
void SetFarEnd(I&, const double*, long) {{}}
// The pre-flight routine's inputs and output, where the header has the routine.
template <class I>
auto SetRoutine(I& in, const double* v, int) -> decltype(in.phase, void()) {{
  in.phase = static_cast<std::uint32_t>(v[22]);
  in.rotor_rpm_mean = static_cast<Real>(v[23]);
}}
template <class I>
void SetRoutine(I&, const double*, long) {{}}
template <class O>
auto Hover(const O& o, int) -> decltype(o.hover_rpm, double()) {{ return o.hover_rpm; }}
template <class O>
double Hover(const O&, long) {{ return -1.0; }}
template <class C>
auto RoutineSamples(int) -> decltype(C::kRoutineSamples, long()) {{ return C::kRoutineSamples; }}
template <class C>
long RoutineSamples(long) {{ return 0; }}
}}  // namespace

extern "C" {{
void* tt_sil_create() {{ return new Controller(); }}
void tt_sil_destroy(void* c) {{ delete static_cast<Controller*>(c); }}
void tt_sil_reset(void* c) {{ static_cast<Controller*>(c)->reset(); }}
unsigned tt_sil_step(void* c, const double* v, double* out) {{
  Inputs in;
  for (int i = 0; i < 3; ++i) {{
    in.force_N[i] = static_cast<Real>(v[i]);
    in.accel_m_s2[i] = static_cast<Real>(v[3 + i]);
    in.vel_m_s[i] = static_cast<Real>(v[6 + i]);
    in.pos_m[i] = static_cast<Real>(v[9 + i]);
  }}
  in.payload_kg = static_cast<Real>(v[12]);
  SetFarEnd(in, v, 0);
  SetRoutine(in, v, 0);
  Controller& controller = *static_cast<Controller*>(c);
  const Outputs o = controller.step(in);
  out[0] = o.roll_rad;
  out[1] = o.pitch_rad;
  out[2] = o.rotor_rpm;
  out[3] = Hover(o, 0);
  return controller.status();
}}
const char* tt_sil_law() {{ return Controller::law(); }}
double tt_sil_rate() {{ return Controller::kRateHz; }}
int tt_sil_real_bytes() {{ return static_cast<int>(sizeof(Real)); }}
long tt_sil_routine_samples() {{ return RoutineSamples<Controller>(0); }}
void tt_sil_gains(double payload_kg, double* p_z, double* d_z) {{
  *p_z = Controller::gain_p_z(static_cast<Real>(payload_kg));
  *d_z = Controller::gain_d_z(static_cast<Real>(payload_kg));
}}
}}
)",
                     header, name);
}

// Runs argv in the folder `dir` without a shell, its stdout and stderr into `log` there; its exit
// status, or -1 when it could not be started (errno in *error).
int RunProgram(const std::vector<std::string>& argv, const std::string& dir, const std::string& log,
               int* error) {
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_addchdir_np(&actions, dir.c_str());
  posix_spawn_file_actions_addopen(&actions, 1, log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0600);
  posix_spawn_file_actions_adddup2(&actions, 1, 2);
  std::vector<char*> args;
  for (const std::string& a : argv) args.push_back(const_cast<char*>(a.c_str()));
  args.push_back(nullptr);
  pid_t pid = 0;
  const int spawned = posix_spawnp(&pid, args[0], &actions, nullptr, args.data(), environ);
  posix_spawn_file_actions_destroy(&actions);
  if (spawned != 0) {
    *error = spawned;
    return -1;
  }
  int status = 0;
  while (waitpid(pid, &status, 0) < 0 && errno == EINTR) {
  }
  return WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
}

// The compiler's first line that says "error" (else its first line), trimmed.
std::string FirstErrorLine(const std::string& log) {
  std::string first;
  std::size_t at = 0;
  while (at < log.size()) {
    std::size_t end = log.find('\n', at);
    if (end == std::string::npos) end = log.size();
    const std::string line = log.substr(at, end - at);
    if (first.empty() && !line.empty()) first = line;
    if (line.find("error") != std::string::npos) return line;
    at = end + 1;
  }
  return first.empty() ? "(no output)" : first;
}

class LoadedController final : public SampledController {
 public:
  explicit LoadedController(const CompiledController::Api* api) : api_(api), self_(api->create()) {}
  ~LoadedController() override { api_->destroy(self_); }
  /// Where the header has the pre-flight routine: what its phases read, and the plant's trim.
  void SetWorld(const PreflightWorld& world) { world_ = world; }

  void Reset() override {
    api_->reset(self_);
    flags_ = 0;
    const long samples = api_->routine_samples();
    if (samples == 0) return;
    // docs/controller.md, "The pre-flight routine in the loop": the ground's tare, unloaded, then
    // the hover with the beam attached, read as the routine of docs/model.md §13 has them.
    double in[24] = {}, out[4];
    in[12] = world_.told_payload;
    for (int phase = 0; phase < 2; ++phase) {
      for (int i = 0; i < 3; ++i) {
        in[i] = phase == 0 ? world_.ground_force[i] : world_.hover_force[i];
        in[3 + i] = phase == 1 ? world_.hover_accel[i] : 0.0;
      }
      in[13] = 1.0;  // the beam's direction, level along x
      in[22] = phase;
      in[23] = world_.hover_rpm;
      for (long k = 0; k < samples; ++k) api_->step(self_, in, out);
    }
  }
  ControllerCommands Step(const ControllerReadings& r) override {
    double in[24], out[4];
    for (int i = 0; i < 3; ++i) {
      in[i] = r.force[i];
      in[3 + i] = r.accel[i];
      in[6 + i] = r.vel[i];
      in[9 + i] = r.pos[i];
      in[13 + i] = r.direction[i];
      in[16 + i] = r.direction_rate[i];
      in[19 + i] = r.far_accel[i];
    }
    in[12] = r.payload;
    in[22] = 2.0;  // the climb
    in[23] = world_.hover_rpm;
    // With the routine the code reads the raw force: the plant's sensor removed the weight share
    // at the mass it was told (M46), which the code removes itself at the mass it read.
    in[2] -= world_.weight_removed;
    flags_ |= api_->step(self_, in, out);
    // The code's hover speed, where it has one, replaces the plant's trim.
    const double trim = out[3] >= 0.0 ? out[3] - world_.plant_hover_rpm : 0.0;
    return {out[0], out[1], out[2] + trim};
  }
  unsigned flags() const { return flags_; }

 private:
  const CompiledController::Api* api_;
  void* self_;
  unsigned flags_ = 0;
  PreflightWorld world_;
};

}  // namespace

CompiledController::~CompiledController() {
  if (handle_ != nullptr) dlclose(handle_);
}

Status CompiledController::Compile(const std::string& header, const std::string& compiler,
                                   const std::string& build_dir,
                                   std::unique_ptr<CompiledController>* out) {
  // One line, as long as a compiler's error line may make it.
  const auto refused = [](std::string_view why) { return Status::Invalid(OneLine(why, 400)); };
  std::string text;
  if (Status p = ReadFileBounded(header, 8u << 20, "a controller header", &text); !p.ok()) {
    return refused(p.message());
  }
  std::smatch match;
  if (!std::regex_search(text, match, std::regex(R"(struct ([A-Za-z_][A-Za-z0-9_]*)_inputs \{)"))) {
    return Status::Invalid(
        fmt::format("is not a controller header written by {} (no <name>_inputs struct)",
                    Field("controller_export")));
  }
  const std::string name = match[1];
  char resolved[PATH_MAX];
  const std::string absolute = realpath(header.c_str(), resolved) != nullptr ? resolved : header;
  // A name of its own per compilation: the loader hands out a library already loaded under the
  // same path instead of loading the new one.
  static std::atomic<unsigned> compiled{0};
  const unsigned id = compiled++;
  const std::string stem = fmt::format("sil_controller_{}", id);
  const std::string source = build_dir + "/" + stem + ".cpp";
  const std::string library = build_dir + "/" + stem + ".so";
  const std::string log = build_dir + "/" + stem + ".log";
  if (Status p = WriteFileAtomic(source, WrapperSource(absolute, name)); !p.ok()) {
    return refused(p.message());
  }
  // Run in the build folder: the command line names its files as they are there.
  const std::string program = compiler.find('/') == std::string::npos
                                  ? compiler
                                  : std::filesystem::absolute(compiler).string();
  const std::vector<std::string> argv = {program,   "-std=c++17", "-O2",        "-fPIC",
                                         "-shared", "-o",         stem + ".so", stem + ".cpp"};
  std::string command;
  for (const std::string& a : argv) command += (command.empty() ? "" : " ") + ShellQuote(a);
  int error = 0;
  const int status = RunProgram(argv, build_dir, stem + ".log", &error);
  if (status < 0) {
    return refused(fmt::format("cannot run the compiler {}: {}", compiler, std::strerror(error)));
  }
  if (status != 0) {
    std::string output;
    (void)ReadFileBounded(log, 1u << 20, "a compiler log", &output);
    return refused(fmt::format("does not compile ({} exited with {}): {}", compiler, status,
                               FirstErrorLine(output)));
  }
  std::unique_ptr<CompiledController> c(new CompiledController);
  c->handle_ = dlopen(library.c_str(), RTLD_NOW | RTLD_LOCAL);
  if (c->handle_ == nullptr)
    return refused(fmt::format("cannot load the compiled code: {}", dlerror()));
  c->api_ = std::make_unique<Api>();
  const auto find = [&](auto& fn, const char* symbol) {
    fn = reinterpret_cast<std::remove_reference_t<decltype(fn)>>(dlsym(c->handle_, symbol));
    return fn != nullptr;
  };
  Api& api = *c->api_;
  if (!find(api.create, "tt_sil_create") || !find(api.destroy, "tt_sil_destroy") ||
      !find(api.reset, "tt_sil_reset") || !find(api.step, "tt_sil_step") ||
      !find(api.law, "tt_sil_law") || !find(api.rate, "tt_sil_rate") ||
      !find(api.real_bytes, "tt_sil_real_bytes") || !find(api.gains, "tt_sil_gains") ||
      !find(api.routine_samples, "tt_sil_routine_samples")) {
    return refused("the compiled code lacks the wrapper's functions");
  }
  c->command_ = command;
  c->law_ = api.law();
  c->rate_hz_ = api.rate();
  c->name_ = name;
  c->single_ = api.real_bytes() == static_cast<int>(sizeof(float));
  c->routine_ = api.routine_samples() > 0;
  *out = std::move(c);
  return {};
}

void CompiledController::Gains(double payload, double* p_z, double* d_z) const {
  api_->gains(payload, p_z, d_z);
}

std::unique_ptr<SampledController> CompiledController::Make() const {
  return std::make_unique<LoadedController>(api_.get());
}

namespace {

// The peak |Err_z| of a run, NaN unless ok.
double PeakOf(const RunResult& run) {
  return run.status == RunStatus::kOk ? run.metrics.peak_abs : kNaN;
}

// Err_z at every output sample of a run.
class ErrorSeries final : public SampleObserver {
 public:
  ErrorSeries(const Model& model, std::vector<double>* t, std::vector<double>* err)
      : leader_(model.layout->leader_height()),
        follower_(model.layout->follower_height()),
        t_(t),
        err_(err) {}
  void OnSample(std::size_t, double t, std::span<const double> x) override {
    t_->push_back(t);
    err_->push_back(x[leader_] - x[follower_]);
  }
  void Restart() override {
    t_->clear();
    err_->clear();
  }

 private:
  std::size_t leader_, follower_;
  std::vector<double>* t_;
  std::vector<double>* err_;
};

}  // namespace

Status RunSil(const SilRequest& request, SilResult* result) {
  if (request.controller == nullptr) return Status::InvalidField("controller", "none given");
  if (request.masses.empty()) return Status::InvalidField("masses", "none given");
  const std::string_view law =
      FollowerLawNames()[static_cast<std::size_t>(request.scenario.follower.law)];
  if (request.controller->law() != law) {
    return Status::InvalidField(
        "controller", fmt::format("the header implements follower.law {}, the scenario's is {}",
                                  request.controller->law(), law));
  }
  // The continuous law flies the model's schedule, or else the gains the code itself flies.
  GainSchedule schedule;
  if (request.set != nullptr) {
    schedule = FlownSchedule(*request.set);
  } else {
    const CompiledController* code = request.controller;
    schedule.gains.push_back({FindParameter("follower.p_z"), [code](double mass) {
                                double p_z = 0.0, d_z = 0.0;
                                code->Gains(mass, &p_z, &d_z);
                                return p_z;
                              }});
    schedule.gains.push_back({FindParameter("follower.d_z"), [code](double mass) {
                                double p_z = 0.0, d_z = 0.0;
                                code->Gains(mass, &p_z, &d_z);
                                return d_z;
                              }});
  }
  const bool monte_carlo = IsMonteCarlo(request.scenario);
  const int samples = monte_carlo ? request.scenario.monte_carlo.samples : 0;
  result->rows.assign(request.masses.size(), SilRow{});
  // One job per (mass, run): run 0 the nominal model, run 1 + s sample s.
  const int runs = 1 + samples;
  const long jobs = static_cast<long>(request.masses.size()) * runs;
  std::vector<double> continuous(static_cast<std::size_t>(jobs), kNaN),
      sil(static_cast<std::size_t>(jobs), kNaN);
  bool stopped = false;
#pragma omp parallel num_threads(std::max(1, request.threads))
  {
    Workspace workspace;
    std::unique_ptr<SampledController> controller = request.controller->Make();
#pragma omp for schedule(dynamic)
    for (long job = 0; job < jobs; ++job) {
      if (request.stop.stop_requested()) continue;
      const std::size_t m = static_cast<std::size_t>(job / runs);
      const int run = static_cast<int>(job % runs);
      Scenario s = request.scenario;
      s.payload.mass = request.masses[m];
      const PlantSample draw =
          run == 0 ? PlantSample{} : DrawSample(s, static_cast<std::uint64_t>(run - 1));
      const double told = run == 0 ? s.payload.mass : s.payload.mass * draw.mass_estimate;
      Model model;
      if (run == 0) {
        schedule.Apply(s.payload.mass, s);
        model = BuildModel(s);
      } else {
        model = BuildSampleModel(s, draw, &schedule);
      }
      // The code flies the routine itself: its plant is the continuous law's (designed at the
      // mass the routine reads, trimmed at the hover speed it learns, its IMU filters settled
      // through the hover), but with the sensors' offsets before any tare (docs/controller.md).
      Model plant = model;
      PreflightWorld world;
      world.told_payload = told;
      if (request.controller->has_routine()) {
        Scenario bare = s;
        bare.preflight.hover = 0.0;
        const Model raw = run == 0 ? BuildModel(bare) : BuildSampleModel(bare, draw);
        // The phases' averages that leave the continuous law's routine its offsets and mass
        // (RunPreflight): the same noise averages and drift, read by the code instead.
        PreflightResult left;
        left.mass = s.payload.mass;
        if (run > 0) left = RunPreflight(s, static_cast<std::uint64_t>(run - 1));
        const bool tare = s.preflight.tare == Switch::kOn;
        const bool beam = plant.composition->has_beam;
        for (int i = 0; i < 3; ++i) {
          const double b = raw.disturbance.force_bias[i], a = raw.disturbance.accel_bias[i];
          plant.disturbance.force_bias[i] = b;
          plant.disturbance.accel_bias[i] = a;
          const double tared = tare ? b - left.force_offset[i] : 0.0;  // what the code tares
          world.ground_force[i] = tare ? tared : b;
          world.hover_force[i] = tared + (i == 2 && beam ? -0.5 * left.mass * s.gravity : 0.0);
          world.hover_accel[i] = tare ? a - left.accel_offset[i] : a;
        }
        plant.disturbance.active = plant.disturbance.active || raw.disturbance.active;
        const VehicleModel& f = plant.follower;
        const double held = f.mass + (beam ? 0.5 * s.payload.mass : 0.0);
        world.hover_rpm = std::sqrt(held * s.gravity / (4.0 * f.thrust_constant));  // M61
        world.weight_removed = beam ? 0.5 * plant.beam.estimated_mass * s.gravity : 0.0;
        world.plant_hover_rpm = f.hover_speed;
      }
      static_cast<LoadedController&>(*controller).SetWorld(world);
      SilRow& row = result->rows[m];
      std::vector<double> t_cont, t_sil, e_cont, e_sil;
      ErrorSeries cont_series(model, &t_cont, &e_cont), sil_series(model, &t_sil, &e_sil);
      const bool series = run == 0 && request.series;
      const RunResult a =
          Simulate(model, s.simulation, workspace, series ? &cont_series : nullptr, request.stop);
      SampledRunOptions options;
      options.rate_hz = request.controller->rate_hz();
      options.payload = told;
      options.max_step = request.max_step;
      options.settled_sensors = request.controller->has_routine();
      const RunResult b = SimulateSampled(plant, s.simulation, *controller, options,
                                          series ? &sil_series : nullptr, request.stop);
      if (a.status == RunStatus::kStopped || b.status == RunStatus::kStopped) {
#pragma omp critical
        stopped = true;
        continue;
      }
      continuous[static_cast<std::size_t>(job)] =
          a.status == RunStatus::kOk ? a.metrics.peak_abs : std::numeric_limits<double>::infinity();
      sil[static_cast<std::size_t>(job)] =
          b.status == RunStatus::kOk ? b.metrics.peak_abs : std::numeric_limits<double>::infinity();
      if (run == 0) {
        row.mass = request.masses[m];
        row.continuous_status = a.status;
        row.sil_status = b.status;
        row.err_continuous = PeakOf(a);
        row.err_sil = PeakOf(b);
        row.status_flags = static_cast<LoadedController&>(*controller).flags();
        if (series) {
          row.time = std::move(t_cont);
          row.err_z_continuous = std::move(e_cont);
          // The two runs share the output samples; a run that ended early has fewer.
          row.err_z_sil = std::move(e_sil);
        }
      }
    }
  }
  if (stopped || request.stop.stop_requested()) return Status::Interrupted();
  for (std::size_t m = 0; m < request.masses.size() && samples > 0; ++m) {
    SilRow& row = result->rows[m];
    row.samples = samples;
    const auto quantiles = [&](const std::vector<double>& all, double* p50, double* p95,
                               double* worst) {
      std::vector<double> v(all.begin() + static_cast<long>(m) * runs + 1,
                            all.begin() + static_cast<long>(m + 1) * runs);
      *p50 = Aggregate(ObjectiveKind::kQuantile, 0.5, v);
      *p95 = Aggregate(ObjectiveKind::kQuantile, 0.95, v);
      *worst = Aggregate(ObjectiveKind::kWorst, 1.0, v);
    };
    quantiles(continuous, &row.continuous_p50, &row.continuous_p95, &row.continuous_worst);
    quantiles(sil, &row.sil_p50, &row.sil_p95, &row.sil_worst);
  }
  return {};
}

namespace {
// sil.csv's cells: 9 digits, and "inf" for a quantile a sample that is not ok reaches.
std::string SilCell(double v) {
  if (std::isnan(v)) return "";
  if (std::isinf(v)) return v > 0 ? "inf" : "-inf";
  return fmt::format("{:.9g}", v);
}
}  // namespace

std::string SilCsv(const SilResult& result) {
  const bool monte_carlo = !result.rows.empty() && result.rows.front().samples > 0;
  std::string out =
      "mass_kg,continuous_status,sil_status,err_continuous_m,err_sil_m,difference_m,"
      "relative_difference";
  if (monte_carlo) {
    out +=
        ",samples,err_continuous_p50_m,err_continuous_p95_m,err_continuous_worst_m,"
        "err_sil_p50_m,err_sil_p95_m,err_sil_worst_m";
  }
  out += "\n";
  for (const SilRow& r : result.rows) {
    const double difference = r.err_sil - r.err_continuous;
    out += fmt::format("{},{},{},{},{},{},{}", SilCell(r.mass), ToString(r.continuous_status),
                       ToString(r.sil_status), SilCell(r.err_continuous), SilCell(r.err_sil),
                       SilCell(difference), SilCell(difference / r.err_continuous));
    if (monte_carlo) {
      out += fmt::format(",{},{},{},{},{},{},{}", r.samples, SilCell(r.continuous_p50),
                         SilCell(r.continuous_p95), SilCell(r.continuous_worst), SilCell(r.sil_p50),
                         SilCell(r.sil_p95), SilCell(r.sil_worst));
    }
    out += "\n";
  }
  return out;
}

std::string SilSeriesCsv(const SilResult& result) {
  std::string out = "t_s,mass_kg,err_z_continuous_m,err_z_sil_m\n";
  for (const SilRow& r : result.rows) {
    for (std::size_t k = 0; k < r.time.size(); ++k) {
      const double sil = k < r.err_z_sil.size() ? r.err_z_sil[k] : kNaN;
      out += fmt::format("{},{},{},{}\n", SilCell(r.time[k]), SilCell(r.mass),
                         SilCell(r.err_z_continuous[k]), SilCell(sil));
    }
  }
  return out;
}

}  // namespace tandemtune

namespace tandemtune {

std::string RateCostCsv(const std::vector<RateCostRow>& rows) {
  std::string out =
      "rate_hz,precision,mass_kg,continuous_status,sil_status,err_continuous_m,err_sil_m,"
      "difference_m,relative_difference\n";
  for (const RateCostRow& r : rows) {
    const SilRow& s = r.row;
    const double difference = s.err_sil - s.err_continuous;
    out += fmt::format("{},{},{},{},{},{},{},{},{}\n", SilCell(r.rate_hz),
                       r.single_precision ? "float" : "double", SilCell(s.mass),
                       ToString(s.continuous_status), ToString(s.sil_status),
                       SilCell(s.err_continuous), SilCell(s.err_sil), SilCell(difference),
                       SilCell(difference / s.err_continuous));
  }
  return out;
}

std::string SilReport(const SilReportInfo& info, const SilResult* sil,
                      const std::vector<RateCostRow>* rates) {
  const auto mm = [](double v) { return std::isfinite(v) ? fmt::format("{:.3f}", 1e3 * v) : "-"; };
  std::string out = "# Software in the loop\n\n";
  if (!info.header.empty()) {
    out += fmt::format(
        "The controller `{}` ({}), its law `{}` at {} Hz in {}, flown by the "
        "simulator in place of the continuous law.\n\n",
        info.header, info.provenance, info.law, info.rate_hz,
        info.single_precision ? "float" : "double");
  } else {
    out += fmt::format(
        "The law `{}` exported at each rate in double and in float, and flown by "
        "the simulator in place of the continuous law.\n\n",
        info.law);
  }
  out += fmt::format(
      "- Compiled by: `{}`\n- Scenario: {}\n- The plant between samples: classical RK4, steps of "
      "at most {} s; the controller's commands held between its samples (zero-order hold).\n"
      "- The continuous law: `simulate`'s run of the same model.\n- err: peak |Err_z| over the "
      "output samples [mm].\n\n",
      info.command, info.scenario_hash, info.max_step);
  if (sil != nullptr) {
    out +=
        "| mass [kg] | continuous | generated code | difference | status "
        "|\n|---|---|---|---|---|\n";
    for (const SilRow& r : sil->rows) {
      out += fmt::format("| {} | {} | {} | {} | {}{} |\n", r.mass, mm(r.err_continuous),
                         mm(r.err_sil), mm(r.err_sil - r.err_continuous), ToString(r.sil_status),
                         r.status_flags & CompiledController::kMassOutsideDomain
                             ? ", mass outside the schedule's domain"
                             : "");
    }
    if (!sil->rows.empty() && sil->rows.front().samples > 0) {
      out += fmt::format("\nOver {} Monte Carlo samples (95th percentile, worst):\n\n",
                         sil->rows.front().samples);
      out +=
          "| mass [kg] | continuous p95 | code p95 | continuous worst | code worst |\n"
          "|---|---|---|---|---|\n";
      for (const SilRow& r : sil->rows) {
        out += fmt::format("| {} | {} | {} | {} | {} |\n", r.mass, mm(r.continuous_p95),
                           mm(r.sil_p95), mm(r.continuous_worst), mm(r.sil_worst));
      }
    }
  }
  if (rates != nullptr) {
    out +=
        "| rate [Hz] | precision | mass [kg] | continuous | generated code | difference |\n"
        "|---|---|---|---|---|---|\n";
    for (const RateCostRow& r : *rates) {
      out +=
          fmt::format("| {} | {} | {} | {} | {} | {} |\n", r.rate_hz,
                      r.single_precision ? "float" : "double", r.row.mass, mm(r.row.err_continuous),
                      mm(r.row.err_sil), mm(r.row.err_sil - r.row.err_continuous));
    }
  }
  out += "\n";
  for (const std::string& f : info.figures) out += fmt::format("![{}]({})\n\n", f, f);
  if (!info.figures_problem.empty()) {
    out += fmt::format("No figures were drawn: {}\n", info.figures_problem);
  }
  return out;
}

namespace {

// A private folder for the compiler's files, removed with the object.
class BuildFolder {
 public:
  BuildFolder() {
    const char* tmp = std::getenv("TMPDIR");
    std::string pattern =
        std::string(tmp != nullptr && *tmp != '\0' ? tmp : "/tmp") + "/tandemtune-sil-XXXXXX";
    if (mkdtemp(pattern.data()) == nullptr) {
      problem_ = "cannot create a folder for the compiler: " + pattern;
    } else {
      path_ = pattern;
    }
  }
  ~BuildFolder() {
    std::error_code ec;
    if (!path_.empty()) std::filesystem::remove_all(path_, ec);
  }
  BuildFolder(const BuildFolder&) = delete;
  BuildFolder& operator=(const BuildFolder&) = delete;
  const std::string& path() const { return path_; }
  const std::string& problem() const { return problem_; }

 private:
  std::string path_, problem_;
};

// The header at `header` compiled, or the problem naming the field it came from.
Status CompileField(std::string_view field, const std::string& header, const SilJob& job,
                    const BuildFolder& build, std::unique_ptr<CompiledController>* out) {
  std::string compiler = job.compiler;
  if (compiler.empty()) {
    const char* cxx = std::getenv("CXX");
    compiler = cxx != nullptr && *cxx != '\0' ? cxx : "c++";
  }
  if (Status s = CompiledController::Compile(header, compiler, build.path(), out); !s.ok()) {
    return Status::InvalidField(field, fmt::format("{}: {}", EchoPath(header), s.message()));
  }
  return {};
}

}  // namespace

Status ParseRateList(std::string_view text, std::vector<double>* rates) {
  rates->clear();
  for (const std::string_view item : CsvCells(text)) {
    double r = 0.0;
    if (!CsvNumber(item, &r).ok() || !(r > 0.0)) {
      return Status::InvalidField(
          "rates", fmt::format("expected rates in Hz separated by commas (got '{}')", Echo(item)));
    }
    rates->push_back(r);
  }
  return {};
}

Status SilJob::Validate() const {
  if (controller.has_value() == !rates.empty()) {
    return Status::Invalid(
        fmt::format("sil: give one of {} FILE or {} LIST", Field("controller"), Field("rates")));
  }
  if (!rates.empty() && !model) {
    return Status::InvalidField("rates",
                                fmt::format("needs {} (the schedule to export)", Field("model")));
  }
  if (!(max_step > 0.0) || !std::isfinite(max_step) || max_step > 0.1) {
    return Status::InvalidField("max_step",
                                fmt::format("must be in (0, 0.1] s (got {})", max_step));
  }
  if (masses.empty()) return Status::InvalidField("masses", "none given");
  return {};
}

std::string SilJobResult::Report(const DrawnFigures& figures) const {
  SilReportInfo with = info;
  with.figures = figures.figures;
  with.figures_problem = figures.problem;
  return SilReport(with, sil ? &*sil : nullptr, sil ? nullptr : &rates);
}

SilJobResult RunSilJob(const SilJob& job) {
  SilJobResult out;
  if (out.status = job.Validate(); !out.status.ok()) return out;
  const BuildFolder build;
  if (!build.problem().empty()) {
    out.status = Status::Failed(build.problem());
    return out;
  }
  SilRequest request;
  request.scenario = job.scenario;
  request.set = job.model ? &*job.model : nullptr;
  request.masses = job.masses;
  request.max_step = job.max_step;
  request.threads = job.context.threads;
  request.stop = job.context.stop;
  SilReportInfo& info = out.info;
  info.scenario_hash = ScenarioHash(job.scenario);
  info.law = std::string(FollowerLawNames()[static_cast<std::size_t>(job.scenario.follower.law)]);
  info.max_step = job.max_step;
  if (job.controller) {
    std::unique_ptr<CompiledController> controller;
    if (out.status = CompileField("controller", *job.controller, job, build, &controller);
        !out.status.ok()) {
      return out;
    }
    request.controller = controller.get();
    info.header = *job.controller;
    info.command = controller->command();
    info.rate_hz = controller->rate_hz();
    info.single_precision = controller->single_precision();
    std::string text;
    if (Status p = ReadFileBounded(*job.controller, kModelInput.limit, kModelInput.what, &text);
        !p.ok()) {
      out.status = Status::Invalid(fmt::format("{}: {}", EchoPath(*job.controller), p.message()));
      return out;
    }
    info.provenance = OneLine(text.substr(0, text.find('\n')), 300);
    SilResult& sil = out.sil.emplace();
    if (out.status = RunSil(request, &sil); !out.status.ok()) return out;
    out.files = {{"sil.csv", SilCsv(sil)}, {"sil_series.csv", SilSeriesCsv(sil)}};
    const auto mm = [](double v) {
      return std::isfinite(v) ? fmt::format("{:.3f}", 1e3 * v) : "-";
    };
    out.console.push_back(fmt::format("{:>9}  {:>14}  {:>14}  {:>10}", "mass [kg]",
                                      "continuous [mm]", "code [mm]", "diff [mm]"));
    for (const SilRow& r : sil.rows) {
      out.console.push_back(fmt::format("{:>9}  {:>14}  {:>14}  {:>10}", r.mass,
                                        mm(r.err_continuous), mm(r.err_sil),
                                        mm(r.err_sil - r.err_continuous)));
      out.code_ok = out.code_ok && r.sil_status == RunStatus::kOk;
    }
    return out;
  }
  request.series = false;
  for (double rate : job.rates) {
    for (bool single : {false, true}) {
      ControllerExportOptions exported;
      exported.rate_hz = rate;
      exported.single_precision = single;
      std::string text;
      if (const ControllerExportProblem p =
              ExportController(job.scenario, *job.model, exported, &text)) {
        out.status = Status::InvalidField(p.field == "rate_hz" ? "rates" : "model", p.message);
        return out;
      }
      const std::string header =
          fmt::format("{}/controller_{}_{}.hpp", build.path(), rate, single ? "float" : "double");
      if (Status p = WriteFileAtomic(header, text); !p.ok()) {
        out.status = Status::Failed(header + ": " + p.message());
        return out;
      }
      std::unique_ptr<CompiledController> controller;
      if (out.status = CompileField("rates", header, job, build, &controller); !out.status.ok()) {
        return out;
      }
      if (info.command.empty()) info.command = controller->command();
      request.controller = controller.get();
      SilResult result;
      if (out.status = RunSil(request, &result); !out.status.ok()) return out;
      for (SilRow& r : result.rows) out.rates.push_back({rate, single, std::move(r)});
      if (job.on_progress) {
        job.on_progress(fmt::format("{} Hz {} done", rate, single ? "float" : "double"));
      }
    }
  }
  out.files = {{"rates.csv", RateCostCsv(out.rates)}};
  return out;
}

}  // namespace tandemtune
