#include "client/motion_proto.h"

#include "model/motion/motion_file.h"
#include "model/motion/skeleton.h"

namespace motionedit::client {

absl::StatusOr<v1::Motion> ReadSource(const std::string& path, double features_fps, const std::string& joint_map) {
  auto format = motion::MotionFormatFromPath(path);
  if (!format.ok()) return format.status();
  if (*format == motion::MotionFormat::kFeaturesNpy) {
    auto f = motion::ReadFeaturesNpy(path, features_fps);
    if (!f.ok()) return f.status();
    return FeaturesToProto(*f, features_fps);
  }
  motion::ReadOptions options;
  options.joint_map = joint_map;
  auto m = motion::ReadMotionFile(path, options);
  if (!m.ok()) return m.status();
  return MotionToProto(*m);
}

absl::Status WriteResult(const std::string& path, const v1::EditResult& result) {
  auto format = motion::MotionFormatFromPath(path);
  if (!format.ok()) return format.status();
  if (*format == motion::MotionFormat::kFeaturesNpy) {
    // Features are at the model's 30 fps whatever rate the motion came back at.
    motion::Features f;
    f.fps = 30.0;
    f.num_frames = result.features_size() / motion::kFeatureDims;
    if (f.num_frames == 0 || static_cast<size_t>(result.features_size()) != static_cast<size_t>(f.num_frames) * motion::kFeatureDims)
      return absl::InvalidArgumentError("the result carries no features to write as .npy");
    f.data.assign(result.features().begin(), result.features().end());
    return motion::WriteFeaturesNpy(path, f);
  }
  auto m = MotionFromProto(result.motion());
  if (!m.ok()) return m.status();
  return motion::WriteMotionFile(path, *m, motion::Skeleton::Default());
}

}  // namespace motionedit::client
