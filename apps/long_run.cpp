#include "long_run.hpp"

#include <fmt/format.h>
#include <omp.h>
#include <unistd.h>

#include <atomic>
#include <charconv>
#include <csignal>
#include <iostream>

#include "cli_common.hpp"
#include "fault_hooks.hpp"
#include "tandemtune/core/text.hpp"
#include "tandemtune/core/version.hpp"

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
  std::vector<double> values;
  std::vector<std::string> warnings;
  const Status status = ParseAxisText(flag, *FindParameter(key), text, &values, &warnings);
  OrThrow(status);
  Warn(warnings);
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
  fault::OnPoint(++g_points, World().rank(), g_stop);
}

int Interruption::exit_code() const {
  return g_signal.load() == SIGTERM ? 143 : 130;
}

void Progress::Begin(std::string_view label, std::size_t total, std::size_t done,
                     std::string_view unit) {
  label_ = label;
  unit_ = unit;
  total_ = total;
  done_ = start_done_ = done;
  enabled_ = ::isatty(STDERR_FILENO) == 1 && World().root();
  start_ = last_draw_ = std::chrono::steady_clock::now();
  Draw(true);
}

void Progress::Advance() {
  ++done_;
  Draw(false);
}

void Progress::End() {
  Draw(true);
  if (enabled_) std::fputc('\n', stderr);
  enabled_ = false;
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

JobContext JobRunner::Context(int threads) {
  JobContext c;
  c.threads = threads;
  c.distributor = &World();
  c.progress = &progress;
  c.stop = interruption.token();
  c.on_point = [this] { interruption.CountPoint(); };
  return c;
}

int JobRunner::Stopped(const Status& interrupted) const {
  if (World().root()) {
    std::cerr << fmt::format("tandemtune: {}: run the same command again to resume\n",
                             interrupted.message());
  }
  return interruption.exit_code();
}

}  // namespace tandemtune::cli
