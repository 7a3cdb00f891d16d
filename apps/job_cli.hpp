// What the commands that run one job of the libraries share (tune-schedule, sil, calibrate, fit,
// export): the job's Status as this tool's exit codes, its output folder checked with the job's
// files and figures before any work, and its files and figures written there.
#pragma once

#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "tandemtune/core/status.hpp"
#include "tandemtune/engine/file_io.hpp"
#include "tandemtune/studies/figures.hpp"

namespace tandemtune::cli {

class Interruption;

/// A Status as this tool ends: nothing when ok or interrupted; InputError (exit code 2) when an
/// input is invalid, std::runtime_error (1) when the work failed.
void ThrowIfFailed(const Status& status);

/// A job's Status as this tool ends: -1 (go on) when ok; when interrupted, "tandemtune: <command>
/// interrupted; nothing written" on stderr and the signal's exit code; else as ThrowIfFailed.
int StoppedExit(const Status& status, std::string_view command, const Interruption& interruption);

/// Throws InputError "<prefix><message>" unless `problem` is ok (a parser's status).
void ThrowIfProblem(std::string_view prefix, const Status& problem);

/// The inputs and outputs given, (flag, path), checked as one plan (CheckPlan).
using FlagPaths = std::vector<std::pair<std::string, std::optional<std::string>>>;
void CheckFilePlan(const FlagPaths& inputs, const FlagPaths& outputs);

/// The inputs given, (flag, path), and the folder `out` (`--out`) with `files` in it and, unless
/// `no_figures`, the figures `figures` names, checked as one plan (CheckPlan); the folder's path.
std::string CheckFolderPlan(const FlagPaths& inputs, const std::string& out,
                            const std::vector<std::string>& files, bool no_figures,
                            std::span<const char* const> figures);

/// Each (name, text) of a job written into `dir`, in order (WriteOutput).
void WriteFiles(const std::string& dir,
                const std::vector<std::pair<std::string, std::string>>& files);

/// scripts/<script> run on `dir` (DrawOrSay), or no figures when `no_figures`.
DrawnFigures DrawFolderFigures(bool no_figures, const char* script, const std::string& dir);

}  // namespace tandemtune::cli
