#include "long_run.hpp"

#include <fmt/format.h>
#include <omp.h>
#include <unistd.h>

#include <charconv>
#include <csignal>
#include <iostream>

#include "cli_common.hpp"
#include "distributed.hpp"
#include "fault_hooks.hpp"
#include "tandemtune/text.hpp"

namespace tandemtune::cli {
namespace {

std::atomic<bool> g_stop{false};
std::atomic<int> g_signal{0};
std::atomic<long long> g_points{0};
struct sigaction g_old_int, g_old_term;

extern "C" void OnSignal(int signal) {
  g_signal.store(signal);
  g_stop.store(true);
}

}  // namespace

std::vector<double> ParseAxisFlag(const std::string& flag, std::string_view key,
                                  const std::string& text) {
  const ParameterInfo* param = FindParameter(key);
  std::vector<double> values;
  std::string warning;
  const std::string problem = ParseAxisValues(*param, text, &values, &warning);
  if (!problem.empty()) throw InputError(fmt::format("{}: {}", flag, problem));
  if (!warning.empty() && GetWorld().root()) {
    std::cerr << fmt::format("tandemtune: warning: {}: {}\n", flag, warning);
  }
  return values;
}

int ParseThreads(const std::optional<std::string>& text) {
  if (!text) return omp_get_max_threads();
  int threads = 0;
  const char* end = text->data() + text->size();
  const auto [ptr, ec] = std::from_chars(text->data(), end, threads);
  if (text->empty() || ec != std::errc() || ptr != end || threads < 1 || threads > 1024) {
    throw InputError(
        fmt::format("--threads: must be a whole number from 1 to 1024 (got '{}')", Echo(*text)));
  }
  return threads;
}

Interruption::Interruption() {
  g_stop = false;
  g_signal = 0;
  g_points = 0;
  fault::Arm();
  struct sigaction action {};
  action.sa_handler = OnSignal;
  sigemptyset(&action.sa_mask);
  sigaction(SIGINT, &action, &g_old_int);
  sigaction(SIGTERM, &action, &g_old_term);
}

Interruption::~Interruption() {
  sigaction(SIGINT, &g_old_int, nullptr);
  sigaction(SIGTERM, &g_old_term, nullptr);
}

StopToken Interruption::token() const {
  return StopToken(&g_stop);
}

void Interruption::CountPoint() {
  fault::OnPoint(++g_points, GetWorld().rank, g_stop);
}

bool Interruption::requested() const {
  return g_stop.load();
}

int Interruption::exit_code() const {
  return g_signal.load() == SIGTERM ? 143 : 130;
}

Progress::Progress(std::string label, std::size_t total, std::size_t already_done, std::string unit)
    : label_(std::move(label)),
      unit_(std::move(unit)),
      total_(total),
      done_(already_done),
      start_done_(already_done),
      enabled_(::isatty(STDERR_FILENO) == 1 && GetWorld().root()),
      start_(std::chrono::steady_clock::now()),
      last_draw_(start_) {
  Draw(true);
}

void Progress::Advance() {
  ++done_;
  Draw(false);
}

void Progress::Set(std::size_t done) {
  done_ = done;
  Draw(false);
}

void Progress::Finish() {
  Draw(true);
  if (enabled_) std::fputc('\n', stderr);
}

void Progress::Draw(bool force) {
  if (!enabled_) return;
  const auto now = std::chrono::steady_clock::now();
  if (!force && now - last_draw_ < std::chrono::milliseconds(100)) return;
  last_draw_ = now;
  const double elapsed = std::chrono::duration<double>(now - start_).count();
  const double rate = elapsed > 0 ? static_cast<double>(done_ - start_done_) / elapsed : 0.0;
  const double left = rate > 0 ? static_cast<double>(total_ - done_) / rate : 0.0;
  constexpr int kWidth = 30;
  const int filled = total_ > 0 ? static_cast<int>(kWidth * done_ / total_) : kWidth;
  std::fprintf(stderr, "\r%s [%s%s] %zu/%zu %s, %.0f/s, %d:%02d left ", label_.c_str(),
               std::string(static_cast<std::size_t>(filled), '#').c_str(),
               std::string(static_cast<std::size_t>(kWidth - filled), '.').c_str(), done_, total_,
               unit_.c_str(), rate, static_cast<int>(left) / 60, static_cast<int>(left) % 60);
  std::fflush(stderr);
}

Checkpoint::Checkpoint(std::string path, std::string key, bool fresh, std::size_t max_records)
    : path_(std::move(path)) {
  // A record line is at most ~300 bytes (11 numbers as %.17g and a checksum).
  const std::size_t max_bytes = 4096 + 512 * max_records;
  std::string problem;
  if (GetWorld().root()) {
    problem = file_.Open(path_, key, fresh, max_bytes);
    if (problem.empty() && file_.dropped() > 0) {
      std::cerr << fmt::format(
          "tandemtune: warning: {}: {} records failed their checksum (the first on line {}); "
          "their work is done again\n",
          Echo(path_), file_.dropped(), file_.first_dropped_line());
    }
  }
  problem = Broadcast(problem);
  if (!problem.empty()) throw InputError(problem);
  std::string joined;
  for (const std::string& r : file_.records()) joined += r + "\n";
  joined = Broadcast(joined);
  for (std::size_t start = 0, end; (end = joined.find('\n', start)) != std::string::npos;
       start = end + 1) {
    records_.push_back(joined.substr(start, end - start));
  }
}

void Checkpoint::Append(const std::string& record) {
  if (!GetWorld().root()) return;
  if (std::string problem = file_.Append(record); !problem.empty()) {
    throw std::runtime_error(problem);
  }
}

void Checkpoint::Remove() {
  if (GetWorld().root()) file_.Remove();
}

void Checkpoint::WarnRefused(std::size_t count, const std::string& first) const {
  if (count == 0 || !GetWorld().root()) return;
  std::cerr << fmt::format(
      "tandemtune: warning: {}: {} records describe no possible run (the first: {}); their work "
      "is done again\n",
      Echo(path_), count, first);
}

void WriteSummary(const std::string& out, const nlohmann::json& summary) {
  WriteOutput(out + ".summary.json",
              summary.dump(2, ' ', false, nlohmann::json::error_handler_t::replace) + "\n");
}

std::string ColumnName(const ParameterInfo& param) {
  std::string unit;
  for (char c : param.unit) {
    if (c == '*') {
      unit += '_';
    } else if (c == '/') {
      unit += "_per_";
    } else if (c == '^' || c == ' ') {
      continue;
    } else {
      unit += c;
    }
  }
  if (unit.empty() || unit == "-") return std::string(param.key);
  return fmt::format("{}_{}", param.key, unit);
}

}  // namespace tandemtune::cli
