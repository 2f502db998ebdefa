// Progress reporting for long loops.
//
//   Progress progress("depth", frames.size());
//   for (...) { ...; progress.Advance(); }
//   progress.Finish();
//
// The output mode is process-wide (SetProgressMode, from the CLI's
// --progress): `bar` draws a one-line bar with rate and ETA on standard error
// (redrawn at most 10 times a second), `json` prints one JSON object per
// update on standard error — {"stage":…,"done":…,"total":…,"elapsed_s":…,
// "rate":…,"eta_s":…,"finished":…} — and `none` prints nothing. `auto` is
// `bar` when standard error is a terminal and `none` otherwise. Advance() is
// thread-safe.
#pragma once

#include <atomic>
#include <chrono>
#include <cstdint>
#include <mutex>
#include <string>

namespace v2m {

enum class ProgressMode { kAuto, kBar, kJson, kNone };

// Throws InvalidArgument for anything but auto, bar, json, none.
ProgressMode ParseProgressMode(const std::string& text);
void SetProgressMode(ProgressMode mode);

// Where in a larger job the bars are, e.g. "3/6 depth" while the pipeline
// runs its third of six stages: bars start with "[3/6 depth]" and JSON
// updates carry "context". Empty (the default): none.
void SetProgressContext(const std::string& context);
ProgressMode GetProgressMode();  // never kAuto: resolved against the terminal

class Progress {
 public:
  Progress(std::string stage, std::int64_t total);
  ~Progress();  // finishes if not done yet
  Progress(const Progress&) = delete;
  Progress& operator=(const Progress&) = delete;

  void Advance(std::int64_t n = 1);
  void Finish();

  std::int64_t done() const { return done_.load(); }
  std::int64_t total() const { return total_; }

 private:
  void Report(bool final);

  std::string stage_;
  std::int64_t total_;
  std::atomic<std::int64_t> done_{0};
  ProgressMode mode_;
  std::chrono::steady_clock::time_point start_, last_report_;
  std::mutex mutex_;
  bool finished_ = false;
};

}  // namespace v2m
