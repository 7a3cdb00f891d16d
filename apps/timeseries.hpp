// The time series of one run as CSV (issue 2's columns), shared by `simulate` and `run`.
#pragma once

#include <span>
#include <string>

#include "tandemtune/model.hpp"
#include "tandemtune/simulator.hpp"

namespace tandemtune::cli {

/// Collects one CSV row per output sample: t_s, positions, velocities, attitudes of both vehicles,
/// the contact force, err_z_m and the eight rotor speeds.
class CsvTimeSeries final : public SampleObserver {
 public:
  CsvTimeSeries(const Model& model, std::size_t expected_rows);
  void OnSample(std::size_t k, double t, std::span<const double> x) override;
  const std::string& text() const { return text_; }
  std::size_t rows() const { return rows_; }

 private:
  const Model& model_;
  std::string text_;
  std::size_t rows_ = 0;
};

/// Runs `scenario` once and returns its time series as CSV text (and the run's result).
std::string SimulateToCsv(const Scenario& scenario, RunResult* result);

}  // namespace tandemtune::cli
