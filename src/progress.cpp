// Terminal progress bar on stderr.
#include "ao/core/progress.h"

#include <unistd.h>

#include <algorithm>
#include <cstdio>
#include <cstdlib>

#include "ao/core/run_record.h"

namespace ao {

namespace {
std::atomic<bool> gDisabled{false};
}  // namespace

void Progress::SetDisabled(bool disabled) { gDisabled = disabled; }

bool Progress::Enabled() {
  return !gDisabled && isatty(STDERR_FILENO) != 0 && std::getenv("AOVAL_NO_PROGRESS") == nullptr;
}

Progress::Progress(std::string label, std::int64_t total)
    : label_(std::move(label)), total_(std::max<std::int64_t>(1, total)), enabled_(Enabled()), startMs_(NowMs()) {}

Progress::~Progress() {
  if (enabled_) {
    Draw(true);
    std::fputc('\n', stderr);
  }
}

void Progress::Advance(std::int64_t n) {
  done_.fetch_add(n, std::memory_order_relaxed);
  if (!enabled_) return;
  const double now = NowMs();
  double last = lastDrawMs_.load(std::memory_order_relaxed);
  if (now - last < 100.0) return;
  if (!lastDrawMs_.compare_exchange_strong(last, now)) return;
  std::unique_lock lock(mutex_, std::try_to_lock);
  if (lock.owns_lock()) Draw(false);
}

void Progress::Draw(bool final) {
  const double frac = std::min(1.0, double(done_.load()) / double(total_));
  constexpr int kWidth = 30;
  const int filled = int(frac * kWidth + 0.5);
  const double elapsedS = (NowMs() - startMs_) / 1000.0;
  char bar[kWidth + 1];
  for (int i = 0; i < kWidth; ++i) bar[i] = i < filled ? '#' : '.';
  bar[kWidth] = '\0';
  std::fprintf(stderr, "\r%s [%s] %5.1f%% %6.1fs%s", label_.c_str(), bar, 100.0 * frac, elapsedS, final ? "" : " ");
  std::fflush(stderr);
}

}  // namespace ao
