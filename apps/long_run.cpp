#include "long_run.hpp"

#include <fmt/format.h>
#include <omp.h>
#include <unistd.h>

#include <charconv>
#include <csignal>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "cli_common.hpp"
#include "distributed.hpp"

namespace tandemtune::cli {
namespace {

std::atomic<bool> g_stop{false};
std::atomic<int> g_signal{0};
std::atomic<long long> g_fault_after{-1};
std::atomic<long long> g_pause_after{-1};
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
  const std::string problem = ParseAxisValues(*param, text, &values);
  if (!problem.empty()) throw InputError(fmt::format("{}: {}", flag, problem));
  return values;
}

int ParseThreads(const std::optional<std::string>& text) {
  if (!text) return omp_get_max_threads();
  int threads = 0;
  const char* end = text->data() + text->size();
  const auto [ptr, ec] = std::from_chars(text->data(), end, threads);
  if (text->empty() || ec != std::errc() || ptr != end || threads < 1 || threads > 1024) {
    throw InputError(
        fmt::format("--threads: must be a whole number from 1 to 1024 (got '{}')", *text));
  }
  return threads;
}

Interruption::Interruption() {
  g_stop = false;
  g_signal = 0;
  g_points = 0;
  g_fault_after = -1;
  if (const char* fault = std::getenv("TANDEMTUNE_FAULT_STOP_AFTER")) {
    g_fault_after = std::atoll(fault);
  }
  g_pause_after = -1;
  if (const char* pause = std::getenv("TANDEMTUNE_FAULT_PAUSE_AFTER")) {
    g_pause_after = std::atoll(pause);
  }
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

const std::atomic<bool>* Interruption::flag() const {
  return &g_stop;
}

void Interruption::CountPoint() {
  const long long done = ++g_points;
  const long long limit = g_fault_after.load();
  if (limit >= 0 && done >= limit) g_stop = true;
  // Test hook for a failed rank (issue 8): TANDEMTUNE_FAULT_KILL_RANK=R:N kills rank R after N
  // points.
  if (const char* kill = std::getenv("TANDEMTUNE_FAULT_KILL_RANK")) {
    const char* colon = std::strchr(kill, ':');
    if (colon != nullptr && std::atoi(kill) == GetWorld().rank && done >= std::atoll(colon + 1)) {
      std::raise(SIGKILL);
    }
  }
  // Test hook: after N points, wait (holding the engine's report lock, so no other point is
  // recorded) until a real SIGINT or SIGTERM arrives from outside.
  if (g_pause_after.load() >= 0 && done == g_pause_after.load()) {
    std::fprintf(stderr, "tandemtune: paused after %lld points (TANDEMTUNE_FAULT_PAUSE_AFTER)\n",
                 done);
    while (!g_stop.load()) ::usleep(1000);
  }
}

bool Interruption::requested() const {
  return g_stop.load();
}

int Interruption::exit_code() const {
  return g_signal.load() == SIGTERM ? 143 : 130;
}

Progress::Progress(std::string label, std::size_t total, std::size_t already_done)
    : label_(std::move(label)),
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
  std::fprintf(stderr, "\r%s [%s%s] %zu/%zu points, %.0f runs/s, %d:%02d left ", label_.c_str(),
               std::string(static_cast<std::size_t>(filled), '#').c_str(),
               std::string(static_cast<std::size_t>(kWidth - filled), '.').c_str(), done_, total_,
               rate, static_cast<int>(left) / 60, static_cast<int>(left) % 60);
  std::fflush(stderr);
}

std::string HashKey(std::string_view text) {
  std::uint64_t h = 1469598103934665603ull;
  for (unsigned char c : text) {
    h ^= c;
    h *= 1099511628211ull;
  }
  return fmt::format("{:016x}", h);
}

Checkpoint::Checkpoint(std::string path, std::string key, bool fresh) : path_(std::move(path)) {
  // Under MPI only rank 0 reads and writes the file; it sends the others the records (or the
  // refusal) so that every rank resumes from the same points.
  std::string problem;
  if (GetWorld().root()) {
    try {
      Open(key, fresh);
    } catch (const InputError& e) {
      problem = e.what();
    }
  }
  problem = Broadcast(problem);
  if (!problem.empty()) throw InputError(problem);
  std::string joined;
  for (const std::string& r : records_) joined += r + "\n";
  joined = Broadcast(joined);
  if (!GetWorld().root()) {
    for (std::size_t start = 0, end; (end = joined.find('\n', start)) != std::string::npos;
         start = end + 1) {
      records_.push_back(joined.substr(start, end - start));
    }
  }
}

void Checkpoint::Open(const std::string& key, bool fresh) {
  const std::string header = "tandemtune checkpoint v1 key=" + key;
  std::error_code ec;
  if (!fresh && std::filesystem::exists(path_, ec)) {
    std::ifstream in(path_, std::ios::binary);
    std::stringstream text;
    text << in.rdbuf();
    const std::string all = text.str();
    std::string line;
    std::size_t start = 0, end = all.find('\n');
    if (end == std::string::npos || all.compare(0, end, header) != 0) {
      throw InputError(fmt::format(
          "{}: a checkpoint of another run (other scenario, grid, options or version); rerun with "
          "--fresh to discard it",
          path_));
    }
    for (start = end + 1; (end = all.find('\n', start)) != std::string::npos; start = end + 1) {
      records_.push_back(all.substr(start, end - start));  // a torn last line has no '\n'
    }
  }
  std::string content = header + "\n";
  for (const std::string& r : records_) content += r + "\n";
  WriteFileAtomic(path_, content);
  file_ = std::fopen(path_.c_str(), "ab");
  if (file_ == nullptr) throw std::runtime_error(fmt::format("{}: cannot append", path_));
}

Checkpoint::~Checkpoint() {
  if (file_ != nullptr) std::fclose(file_);
}

void Checkpoint::Append(const std::string& record) {
  if (file_ == nullptr) return;  // not rank 0
  std::fputs(record.c_str(), file_);
  std::fputc('\n', file_);
  std::fflush(file_);
}

void Checkpoint::Remove() {
  if (file_ != nullptr) std::fclose(file_);
  file_ = nullptr;
  if (GetWorld().root()) std::remove(path_.c_str());
}

void WriteSummary(const std::string& out, const nlohmann::json& summary) {
  WriteFileAtomic(out + ".summary.json", summary.dump(2) + "\n");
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
