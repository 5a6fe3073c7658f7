// The source of a triplet on the target's time axis (ModelConfig::retime_source,
// docs/model.md): the source features retimed to the target's frame count and
// its per-frame labels carried along. Pure function; thread-safe.
#ifndef MOTIONEDIT_MODEL_DATA_RETIME_SOURCE_H_
#define MOTIONEDIT_MODEL_DATA_RETIME_SOURCE_H_

#include <cstdint>
#include <vector>

#include "absl/status/status.h"
#include "model/data/dataset.h"

namespace motionedit::data {

// Source frame (of `from`) that retimed frame k (of `to`) shows, rounded:
// k (from - 1) / (to - 1).
int RetimedSourceFrame(int k, int from, int to);

// The tempo of a pair (ModelConfig::tempo_input): log(source frames / target
// frames), the source's frames counted before any retiming; 0 = same length.
double TempoLogRatio(int source_frames, int target_frames);

// Retimes t.source to t.target.num_frames (motion::RetimeFeatures on the
// default skeleton) and resamples the per-source-frame labels
// (source_frame_changed, frame_similarity) to the new frames by
// RetimedSourceFrame. A triplet with Soft-DTW targets gets them recomputed
// (temperature `softdtw_gamma`, the dataset's) on the retimed source, the
// pair the model is trained on. The source's frames before retiming are kept
// in t.source_frames_before_retime (the tempo, ModelConfig::tempo_input).
// Equal lengths: nothing changes.
absl::Status RetimeSourceToTarget(Triplet& t, double softdtw_gamma = 10.0);

}  // namespace motionedit::data

#endif  // MOTIONEDIT_MODEL_DATA_RETIME_SOURCE_H_
