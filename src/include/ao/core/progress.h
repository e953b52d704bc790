// A progress bar on stderr, shown only when stderr is a terminal. Thread-safe Advance().
#pragma once

#include <atomic>
#include <cstdint>
#include <mutex>
#include <string>

namespace ao {

class Progress {
 public:
  Progress(std::string label, std::int64_t total);
  ~Progress();                             // finishes the line
  void Advance(std::int64_t n);            // safe from any thread; redraws at most ~10 times a second
  static bool Enabled();                   // stderr is a TTY, AOVAL_NO_PROGRESS is unset and not SetDisabled
  static void SetDisabled(bool disabled);  // process-wide (aoval --no-progress); default false

 private:
  void Draw(bool final);
  std::string label_;
  std::int64_t total_;
  std::atomic<std::int64_t> done_{0};
  std::atomic<double> lastDrawMs_{0.0};
  std::mutex mutex_;
  bool enabled_;
  double startMs_;
};

}  // namespace ao
