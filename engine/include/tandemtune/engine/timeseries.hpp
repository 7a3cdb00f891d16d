// The time series of one run as CSV (the columns of docs/cli.md), shared by `simulate` and `run`.
// It is streamed to the output file as the run goes, so a long run holds a few hundred KiB, not the
// series.
#pragma once

#include <span>
#include <string>
#include <vector>

#include "tandemtune/core/model.hpp"
#include "tandemtune/core/simulator.hpp"
#include "tandemtune/core/status.hpp"
#include "tandemtune/engine/file_io.hpp"

namespace tandemtune {

/// Writes one CSV row per output sample to `out` (open): t_s, then every signal of the model's
/// layout (state_layout.hpp: positions, velocities, attitudes, the force the follower's sensor is
/// exposed to, err_z_m, the rotor speeds).
class CsvTimeSeries final : public SampleObserver {
 public:
  CsvTimeSeries(const Model& model, AtomicFileWriter& out);
  void OnSample(std::size_t k, double t, std::span<const double> x) override;
  /// A retry at a smaller step (Simulate): the file starts again with its header.
  void Restart() override;
  /// Writes what is buffered; ok, or the write's failure (the first one seen).
  Status Flush();
  std::size_t rows() const { return rows_; }

 private:
  void Header();
  const Model& model_;
  AtomicFileWriter& out_;
  std::string buffer_;
  Status error_;
  std::vector<double> values_;
  std::size_t rows_ = 0;
};

/// The header line of the series ("t_s,leader_x_m,…\n") and one row (t, then `signals`), as
/// CsvTimeSeries writes them.
void AppendTimeSeriesHeader(const Model& model, std::string* out);
void AppendTimeSeriesRow(double t, std::span<const double> signals, std::string* out);

/// Keeps the series in memory (the Python module's `simulate`): t and every signal of the model's
/// layout at every output sample. Room for a run's samples is reserved up front.
class TimeSeriesRecorder final : public SampleObserver {
 public:
  TimeSeriesRecorder(const Model& model, const SimulationParams& simulation);
  void OnSample(std::size_t k, double t, std::span<const double> x) override;
  void Restart() override;
  std::size_t rows() const { return t_.size(); }
  std::size_t signals() const { return signals_; }
  const std::vector<double>& t() const { return t_; }  ///< [s]
  /// Signal j at sample k is values()[k * signals() + j], in the layout's unit.
  const std::vector<double>& values() const { return values_; }
  /// The series as CsvTimeSeries writes it, byte for byte.
  std::string Csv() const;

 private:
  const Model& model_;
  std::size_t signals_;
  std::vector<double> t_, values_, scratch_;
};

/// Runs `scenario` once and writes its time series to `path` atomically ("" writes nothing).
/// *status is ok or the output's refusal (AtomicFileWriter's: the disk's complaint, or a path that
/// is no regular file); a stopped run writes nothing. *rows, when given, is the number of samples
/// written.
RunResult SimulateToCsv(const Scenario& scenario, const std::string& path, StopToken stop,
                        Status* status, std::size_t* rows = nullptr);

/// The console summary of one run (`tandemtune simulate`): the case, its status, the metrics
/// of Err_z [m] and the integrator's work, ending in a newline.
std::string RunReport(const Scenario& scenario, const RunResult& run, double wall_s);

/// One run as `simulate` makes it (docs/cli.md): its series written to a file, its console text.
struct SimulationResult {
  /// Failed: the disk's complaint (nothing printed yet); Interrupted: the stop asked, with
  /// "interrupted at t = 3.2 s of 15 s; nothing written" while the run went, "" while its samples
  /// did.
  Status status;
  RunResult run;
  std::size_t rows = 0;  ///< samples written
  double wall_s = 0.0;   ///< of the run
  /// RunReport, then with Monte Carlo (docs/robust.md: the series stays the nominal model's) the
  /// samples' summary line and the first failed sample's.
  std::string report;
};
/// SimulateToCsv of `scenario` into `path` ("" writes nothing), then with Monte Carlo its samples.
SimulationResult RunSimulation(const Scenario& scenario, const std::string& path, StopToken stop);

}  // namespace tandemtune
