// Reading and writing a motion by file extension, in one place:
//   .npz  AMASS-style archive (amass_npz.h); written with `joints`
//   .npy  N x 207 features (features.h): decoded at a placement and a frame
//         rate the caller gives (the file stores neither); written encoded
//   .bvh  BVH (bvh.h); reading also yields the file's skeleton; BVH of another
//         humanoid rig is retargeted onto ours (retarget.h)
// Extensions are matched case-insensitively. All functions touch only the named
// file and are thread-safe.
#ifndef MOTIONEDIT_MODEL_MOTION_MOTION_FILE_H_
#define MOTIONEDIT_MODEL_MOTION_MOTION_FILE_H_

#include <optional>
#include <string>

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "model/motion/features.h"
#include "model/motion/motion.h"
#include "model/motion/retarget.h"
#include "model/motion/skeleton.h"

namespace motionedit::motion {

enum class MotionFormat { kAmassNpz, kFeaturesNpy, kBvh };

// The format of `path` from its extension; InvalidArgument listing the
// supported extensions otherwise.
absl::StatusOr<MotionFormat> MotionFormatFromPath(const std::string& path);
// "AMASS .npz", "features .npy", "BVH".
const char* MotionFormatName(MotionFormat format);

struct ReadOptions {
  double features_fps = 30.0;  // frame rate of a features .npy (MotionFix: 30)
  Placement placement;         // where a decoded features .npy starts
  double default_npz_fps = 0;  // for .npz without a frame-rate key; 0 = error
  // BVH of another rig than ours: a JSON joint map (retarget.h); "" = the
  // names are recognised (Mixamo, CMU, Unity Humanoid).
  std::string joint_map;
};

// A motion read from a file, with the skeleton when the file carries one
// (BVH of our skeleton), or how another rig's BVH was retargeted onto ours.
struct LoadedMotion {
  Motion motion;
  std::optional<Skeleton> skeleton;
  std::optional<RetargetReport> retargeted;
};

absl::StatusOr<LoadedMotion> LoadMotionFile(const std::string& path,
                                            const ReadOptions& options = {});
absl::StatusOr<Motion> ReadMotionFile(const std::string& path, const ReadOptions& options = {});

struct WriteOptions {
  bool compress_npz = false;
};

// Writes `motion` in the format of the extension. The skeleton gives the
// `joints` of .npz, the joint positions of .npy features and the BVH offsets.
absl::Status WriteMotionFile(const std::string& path, const Motion& motion,
                             const Skeleton& skeleton, const WriteOptions& options = {});

// N x 207 feature arrays. Reading accepts any numeric dtype, requires shape
// (N, 207) with N > 0 and finite values; `fps` is stored in the result.
absl::StatusOr<Features> ReadFeaturesNpy(const std::string& path, double fps = 30.0);
// Writes as float32 (N, 207).
absl::Status WriteFeaturesNpy(const std::string& path, const Features& features);

}  // namespace motionedit::motion

#endif  // MOTIONEDIT_MODEL_MOTION_MOTION_FILE_H_
