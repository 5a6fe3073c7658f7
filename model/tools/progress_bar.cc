#include "model/tools/progress_bar.h"

#include <unistd.h>

#include <cstdio>

#include "absl/strings/str_format.h"

namespace motionedit::tools {

ProgressBar::ProgressBar(std::string label, bool enabled)
    : label_(std::move(label)), enabled_(enabled), tty_(::isatty(STDERR_FILENO) == 1),
      start_(std::chrono::steady_clock::now()), last_(start_ - std::chrono::hours(1)) {}

ProgressBar::~ProgressBar() { Finish(); }

void ProgressBar::StartAt(int64_t done) {
  start_ = std::chrono::steady_clock::now();
  start_done_ = done;
}

void ProgressBar::Update(int64_t done, int64_t total, const std::string& extra) {
  if (!enabled_ || finished_) return;
  last_done_ = done;
  last_total_ = total;
  const auto now = std::chrono::steady_clock::now();
  const double since_last = std::chrono::duration<double>(now - last_).count();
  if (done < total && since_last < (tty_ ? 0.1 : 5.0)) return;
  last_ = now;
  const double elapsed = std::chrono::duration<double>(now - start_).count();
  // No rate (and no ETA) before half a second: a first update a few
  // microseconds after the start would claim millions per second.
  const double rate = elapsed >= 0.5 ? (done - start_done_) / elapsed : 0;
  const double eta = rate > 0 ? (total - done) / rate : 0;
  constexpr int kWidth = 30;
  const int filled = total > 0 ? static_cast<int>(kWidth * done / total) : 0;
  std::string bar(filled, '=');
  if (filled < kWidth) bar += '>' + std::string(kWidth - filled - 1, ' ');
  const std::string speed = rate > 0 ? absl::StrFormat("%.1f/s ETA %.0fs", rate, eta) : std::string("-/s ETA -");
  const std::string line = absl::StrFormat("%s [%s] %d/%d %s%s%s", label_, bar, done, total, speed,
                                           extra.empty() ? "" : "  ", extra);
  if (tty_) std::fprintf(stderr, "\r\033[K%s", line.c_str());
  else std::fprintf(stderr, "%s\n", line.c_str());
  std::fflush(stderr);
}

void ProgressBar::Finish() {
  if (!enabled_ || finished_) return;
  if (last_total_ > 0 && last_done_ < last_total_) {
    last_ = std::chrono::steady_clock::time_point{};
  }
  finished_ = true;
  if (tty_ && last_total_ > 0) std::fprintf(stderr, "\n");
}

}  // namespace motionedit::tools
