// The engine's native request, progress and result types (no gRPC, no torch):
// the server converts its wire messages into these at its edge, once.
// Plain value types; thread-safe to copy.
#ifndef MOTIONEDIT_MODEL_ENGINE_EDIT_REQUEST_H_
#define MOTIONEDIT_MODEL_ENGINE_EDIT_REQUEST_H_

#include <array>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "model/data/source_distance.h"
#include "model/motion/features.h"
#include "model/motion/motion.h"

namespace motionedit::engine {

struct EditRequest {
  std::string id;
  motion::Features source;       // raw 207-dim features at the model's frame rate
  motion::Placement placement;   // where the result is placed (the source's own, usually)
  std::string instruction;
  int target_frames = 0;         // 0 = as many as the source
  std::string sampler = "ddpm";  // ddpm | ddim | dpmpp2m
  int steps = 0;                 // 0 = the sampler's default (ddpm 300, ddim 50, dpmpp2m 20)
  double eta = 0.0;              // ddim only
  double guidance_text = -1;     // < 0 = the model's default (s_t)
  double guidance_motion = -1;   // < 0 = the model's default (s_m)
  uint64_t seed = 0;
  int preview_every = 0;         // > 0: an x0 preview every k steps
  // Edit strength in (0, 1]: 1 starts from pure noise; s < 1 starts from the
  // source noised to level round(s * T) (SDEdit) and runs proportionally fewer
  // steps. Needs target_frames equal to the source's.
  double strength = 1.0;
  // Joints (SMPL indices 0..21; 0 = the root's orientation and path) and frames
  // kept equal to the source: replaced by the noised source at every step.
  std::vector<int> locked_joints;
  std::vector<int> locked_frames;  // at the model's rate (the server maps the wire's)
  // Where the result goes back, applied at the server's edge (not by the
  // engine): the motion's frame rate and frame count; 0 = the model's.
  double output_fps = 0;
  int output_frames = 0;
};

struct EditResult {
  std::string id;
  motion::Features features;        // edited motion, raw features
  motion::Motion motion;            // decoded at the request's placement
  std::vector<double> joints;       // frames x 22 x 3 world positions
  // Predicted change per body joint 1..21 (index j-1): the de-standardised
  // joint-head Soft-DTW predictions summed over the joint's 6 channels
  // (0 = unchanged); empty without a joint head.
  std::vector<float> joint_change;
  // Per source frame: expected similarity to the edit in [0, 1]
  // (P(kept) + 0.5 P(partial)); empty without a similarity head.
  std::vector<float> frame_similarity;
  // How far the source lies from the model's training data, under the
  // checkpoint's normalisation statistics (data/source_distance.h).
  data::SourceDistance source_distance;
  int steps = 0;
};

}  // namespace motionedit::engine

#endif  // MOTIONEDIT_MODEL_ENGINE_EDIT_REQUEST_H_
