#include "model/data/retime_source.h"

#include <algorithm>
#include <cmath>

#include "absl/strings/str_cat.h"
#include "model/data/ground_truth.h"
#include "model/motion/resample.h"
#include "model/motion/skeleton.h"

namespace motionedit::data {

int RetimedSourceFrame(int k, int from, int to) {
  if (to <= 1) return 0;
  const int f = static_cast<int>(std::lround(static_cast<double>(k) * (from - 1) / (to - 1)));
  return std::clamp(f, 0, from - 1);
}

double TempoLogRatio(int source_frames, int target_frames) {
  if (source_frames <= 0 || target_frames <= 0) return 0.0;
  return std::log(static_cast<double>(source_frames) / static_cast<double>(target_frames));
}

absl::Status RetimeSourceToTarget(Triplet& t, double softdtw_gamma) {
  const int from = t.source.num_frames, to = t.target.num_frames;
  if (from == to) return absl::OkStatus();
  auto retimed = motion::RetimeFeatures(t.source, to, motion::Skeleton::Default());
  if (!retimed.ok())
    return absl::Status(retimed.status().code(), absl::StrCat("triplet '", t.info.id, "': retime source: ",
                                                               retimed.status().message()));
  t.source = *std::move(retimed);
  if (t.source_frames_before_retime == 0) t.source_frames_before_retime = from;
  for (std::vector<uint8_t>* labels : {&t.source_frame_changed, &t.frame_similarity}) {
    if (static_cast<int>(labels->size()) != from) continue;  // absent
    std::vector<uint8_t> out(static_cast<size_t>(to));
    for (int k = 0; k < to; ++k) out[k] = (*labels)[RetimedSourceFrame(k, from, to)];
    *labels = std::move(out);
  }
  // The joint head's Soft-DTW targets describe the pair the model sees: the
  // retimed source against the target, not the stored source.
  if (t.has_softdtw) {
    auto targets = ComputeSoftDtwTargets({&t.source}, {&t.target}, softdtw_gamma, /*num_threads=*/1);
    if (!targets.ok())
      return absl::Status(targets.status().code(), absl::StrCat("triplet '", t.info.id, "': Soft-DTW targets: ",
                                                                 targets.status().message()));
    t.sdtw_raw = targets->raw[0];
    t.sdtw_divergence = targets->divergence[0];
    t.sdtw_debiased = targets->debiased[0];
  }
  return absl::OkStatus();
}

}  // namespace motionedit::data
