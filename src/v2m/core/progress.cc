#include "v2m/core/progress.h"

#include "v2m/core/error.h"

#include <unistd.h>

#include <cstdio>
#include <nlohmann/json.hpp>

namespace v2m {

namespace {

std::atomic<ProgressMode> g_mode{ProgressMode::kAuto};
std::mutex g_context_mutex;
std::string g_context;

std::string Context() {
  std::lock_guard lock(g_context_mutex);
  return g_context;
}

std::string FormatSeconds(double s) {
  if (!(s >= 0) || s > 1e7) return "--:--";
  const long total = static_cast<long>(s + 0.5);
  char buffer[32];
  if (total >= 3600)
    std::snprintf(buffer, sizeof buffer, "%ld:%02ld:%02ld", total / 3600, total / 60 % 60, total % 60);
  else
    std::snprintf(buffer, sizeof buffer, "%02ld:%02ld", total / 60, total % 60);
  return buffer;
}

}  // namespace

ProgressMode ParseProgressMode(const std::string& text) {
  if (text == "auto") return ProgressMode::kAuto;
  if (text == "bar") return ProgressMode::kBar;
  if (text == "json") return ProgressMode::kJson;
  if (text == "none") return ProgressMode::kNone;
  throw InvalidArgument("unknown progress mode '" + text + "' (expected auto, bar, json, none)");
}

void SetProgressMode(ProgressMode mode) { g_mode = mode; }

void SetProgressContext(const std::string& context) {
  std::lock_guard lock(g_context_mutex);
  g_context = context;
}

ProgressMode GetProgressMode() {
  const ProgressMode mode = g_mode.load();
  if (mode != ProgressMode::kAuto) return mode;
  return ::isatty(STDERR_FILENO) ? ProgressMode::kBar : ProgressMode::kNone;
}

Progress::Progress(std::string stage, std::int64_t total)
    : stage_(std::move(stage)), total_(total), mode_(GetProgressMode()),
      start_(std::chrono::steady_clock::now()), last_report_(start_) {
  Report(false);
}

Progress::~Progress() { Finish(); }

void Progress::Advance(std::int64_t n) {
  done_ += n;
  if (mode_ == ProgressMode::kNone) return;
  const auto now = std::chrono::steady_clock::now();
  std::unique_lock lock(mutex_, std::try_to_lock);
  if (!lock.owns_lock() || finished_) return;  // another thread is reporting
  if (now - last_report_ < std::chrono::milliseconds(100)) return;
  last_report_ = now;
  Report(false);
}

void Progress::Finish() {
  std::lock_guard lock(mutex_);
  if (finished_) return;
  finished_ = true;
  Report(true);
}

void Progress::Report(bool final) {
  if (mode_ == ProgressMode::kNone) return;
  const double elapsed = std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
  const std::int64_t done = done_.load();
  const double rate = elapsed > 0 ? done / elapsed : 0;
  const double eta = rate > 0 && total_ > 0 ? (total_ - done) / rate : -1;
  const std::string context = Context();
  if (mode_ == ProgressMode::kJson) {
    nlohmann::json j = {{"stage", stage_}, {"done", done},      {"total", total_}, {"elapsed_s", elapsed},
                        {"rate", rate},    {"eta_s", final ? 0.0 : eta}, {"finished", final}};
    if (!context.empty()) j["context"] = context;
    std::fprintf(stderr, "%s\n", j.dump().c_str());
    return;
  }
  const double fraction = total_ > 0 ? std::min(1.0, static_cast<double>(done) / total_) : 0;
  const int width = 30, filled = static_cast<int>(fraction * width);
  std::string bar(static_cast<std::size_t>(filled), '#');
  bar.resize(width, '.');
  const std::string prefix = context.empty() ? "" : "[" + context + "] ";
  std::fprintf(stderr, "\r%s%-12s [%s] %3d%% %lld/%lld  %.1f/s  %s %s\x1b[K%s", prefix.c_str(), stage_.c_str(), bar.c_str(),
               static_cast<int>(fraction * 100), static_cast<long long>(done), static_cast<long long>(total_),
               rate, final ? "elapsed" : "ETA", FormatSeconds(final ? elapsed : eta).c_str(), final ? "\n" : "");
  std::fflush(stderr);
}

}  // namespace v2m
