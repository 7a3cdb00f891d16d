// The records a checkpoint holds (docs/optimize.md), one a line, numbers as %.17g so that a resumed
// run writes the same bytes as an uninterrupted one. Decoding checks each record against what the
// run can produce: a record that decodes to an impossible state is refused with the reason, and the
// caller recomputes its work.
#pragma once

#include <span>
#include <string>
#include <string_view>

#include "tandemtune/core/status.hpp"
#include "tandemtune/optimize/sweep.hpp"
#include "tandemtune/optimize/table.hpp"

namespace tandemtune {

/// "<tag> <index> <status> <peak> <max> <min> <rms> <iae> <final> <steps> <rhs>"; tag 'P' for grid
/// points, 'Q' for the runs of a list.
std::string EncodePoint(char tag, std::size_t index, const PointResult& p);
/// With the run's tuning: a weighted effort adds its field (docs/robust.md).
std::string EncodePoint(char tag, std::size_t index, const PointResult& p,
                        const TuningParams& tuning);

/// Parses a point record with this tag for a stage of `count` points; `metric` recomputes the
/// objective. Ok, or invalid with why the record is no result: "not a point record", "index 9 is
/// beyond the 8 points", "ok without metrics", "diverged with metrics", "peak is not max(|max|,
/// |min|)".
Status DecodePoint(char tag, std::string_view record, MetricKind metric, std::size_t count,
                   std::size_t* index, PointResult* p);
/// The same with the whole tuning: its effort weight enters the recomputed objective, and a
/// Monte Carlo record's objective is the record's under a robust objective, the nominal run's
/// (checked against the record) under the nominal one.
Status DecodePoint(char tag, std::string_view record, const TuningParams& tuning, std::size_t count,
                   std::size_t* index, PointResult* p);

/// "R <row> <status> <pz_grid> <err_grid> <pz_opt> <err_opt> <evals> <nlopt_code>".
/// A table of several gains appends the further gains' grid values, then their refined ones.
std::string EncodeRow(std::size_t row, const TableRow& r);

/// Parses a refined row of a table of `rows` masses and `gains` gains. Ok, or invalid with why it
/// is no result.
Status DecodeRow(std::string_view record, std::size_t rows, std::size_t* row, TableRow* r,
                 std::size_t gains = 1);

/// Checks a decoded row against the grid results of its mass (gains ascending) and the refinement's
/// limits: the grid optimum under `limits` (table.hpp's LimitsOfRow) and its status must be the
/// column's, the refined optimum inside the searched bracket, its metric finite and no worse than
/// the grid's, the evaluations within max_evals. Ok, or invalid with why not.
Status CheckRow(const TableRow& r, std::span<const double> gains,
                std::span<const PointResult> column, int max_evals, const RowLimits& limits = {});
/// The same for a table of several gains, from the row's block of grid results.
Status CheckJointRow(const TableRow& r, std::span<const SweepAxis> gain_axes,
                     std::span<const PointResult> block, int max_evals,
                     const RowLimits& limits = {});

}  // namespace tandemtune
