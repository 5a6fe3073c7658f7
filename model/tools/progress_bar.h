// A terminal progress bar for long work: "label [=====>    ] 42/100 12.3/s ETA 5s".
// Redraws in place when stderr is a terminal; otherwise prints a plain line at
// most every few seconds (logs stay readable). Not thread-safe: call Update
// from one thread (or under the caller's lock).
#ifndef MOTIONEDIT_MODEL_TOOLS_PROGRESS_BAR_H_
#define MOTIONEDIT_MODEL_TOOLS_PROGRESS_BAR_H_

#include <chrono>
#include <cstdint>
#include <string>

namespace motionedit::tools {

class ProgressBar {
 public:
  explicit ProgressBar(std::string label, bool enabled = true);
  ~ProgressBar();
  // `extra` is appended (e.g. loss terms).
  void Update(int64_t done, int64_t total, const std::string& extra = "");
  // Work resumed at `done`: rate and ETA count only what is done from now on
  // (a resumed run would otherwise claim its earlier steps were instant).
  void StartAt(int64_t done);
  void Finish();

 private:
  std::string label_;
  bool enabled_, tty_, finished_ = false;
  std::chrono::steady_clock::time_point start_, last_;
  int64_t last_done_ = 0, last_total_ = 0, start_done_ = 0;
};

}  // namespace motionedit::tools

#endif  // MOTIONEDIT_MODEL_TOOLS_PROGRESS_BAR_H_
