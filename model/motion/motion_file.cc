#include "model/motion/motion_file.h"

#include <algorithm>
#include <cctype>
#include <limits>

#include "absl/strings/match.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "model/motion/amass_npz.h"
#include "model/motion/bvh.h"
#include "model/motion/bvh_rig.h"
#include "model/io/npy.h"

namespace motionedit::motion {
namespace {

absl::Status WithPath(const std::string& path, const absl::Status& s) {
  if (s.ok() || absl::StrContains(s.message(), path)) return s;
  return absl::Status(s.code(), absl::StrCat(path, ": ", s.message()));
}

}  // namespace

absl::StatusOr<MotionFormat> MotionFormatFromPath(const std::string& path) {
  const size_t slash = path.find_last_of('/');
  const size_t dot = path.find_last_of('.');
  std::string ext;
  if (dot != std::string::npos && (slash == std::string::npos || dot > slash))
    ext = path.substr(dot);
  std::transform(ext.begin(), ext.end(), ext.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  if (ext == ".npz") return MotionFormat::kAmassNpz;
  if (ext == ".npy") return MotionFormat::kFeaturesNpy;
  if (ext == ".bvh") return MotionFormat::kBvh;
  return absl::InvalidArgumentError(absl::StrFormat(
      "'%s': unknown motion file extension '%s' (supported: .npz AMASS motion, .npy N x 207 "
      "features, .bvh)",
      path, ext.empty() ? "(none)" : ext));
}

const char* MotionFormatName(MotionFormat format) {
  switch (format) {
    case MotionFormat::kAmassNpz: return "AMASS .npz";
    case MotionFormat::kFeaturesNpy: return "features .npy";
    case MotionFormat::kBvh: return "BVH";
  }
  return "?";
}

absl::StatusOr<LoadedMotion> LoadMotionFile(const std::string& path, const ReadOptions& options) {
  absl::StatusOr<MotionFormat> format = MotionFormatFromPath(path);
  if (!format.ok()) return format.status();
  switch (*format) {
    case MotionFormat::kAmassNpz: {
      AmassReadOptions amass;
      amass.default_fps = options.default_npz_fps;
      absl::StatusOr<Motion> m = ReadAmassNpz(path, amass);
      if (!m.ok()) return m.status();
      return LoadedMotion{*std::move(m), std::nullopt, std::nullopt};
    }
    case MotionFormat::kFeaturesNpy: {
      absl::StatusOr<Features> f = ReadFeaturesNpy(path, options.features_fps);
      if (!f.ok()) return f.status();
      absl::StatusOr<Motion> m = DecodeFeatures(*f, options.placement);
      if (!m.ok()) return WithPath(path, m.status());
      return LoadedMotion{*std::move(m), std::nullopt, std::nullopt};
    }
    case MotionFormat::kBvh: {
      absl::StatusOr<std::string> text = io::ReadFileBytes(path);
      if (!text.ok()) return text.status();
      // Our own skeleton (SMPL names) is read exactly, with its errors; any other rig is retargeted.
      absl::StatusOr<BvhMotion> b = options.joint_map.empty() ? ParseBvh(*text, path)
                                                               : absl::InvalidArgumentError("a joint map was given");
      if (b.ok()) return LoadedMotion{std::move(b->motion), std::move(b->skeleton), std::nullopt};
      absl::StatusOr<BvhRig> rig = ParseBvhRig(*text, path);
      if (options.joint_map.empty() && (!rig.ok() || IsSmplRig(*rig))) return b.status();
      if (!rig.ok()) return rig.status();
      absl::StatusOr<JointMap> map = options.joint_map.empty() ? DetectJointMap(*rig) : ReadJointMap(options.joint_map);
      if (!map.ok()) return absl::Status(map.status().code(), absl::StrCat(path, ": ", map.status().message()));
      RetargetReport report;
      absl::StatusOr<Motion> m = RetargetBvhRig(*rig, *map, Skeleton::Default(), &report);
      if (!m.ok()) return absl::Status(m.status().code(), absl::StrCat(path, ": ", m.status().message()));
      return LoadedMotion{*std::move(m), std::nullopt, report};
    }
  }
  return absl::InternalError("unreachable");
}

absl::StatusOr<Motion> ReadMotionFile(const std::string& path, const ReadOptions& options) {
  absl::StatusOr<LoadedMotion> loaded = LoadMotionFile(path, options);
  if (!loaded.ok()) return loaded.status();
  return std::move(loaded->motion);
}

absl::Status WriteMotionFile(const std::string& path, const Motion& motion,
                             const Skeleton& skeleton, const WriteOptions& options) {
  absl::StatusOr<MotionFormat> format = MotionFormatFromPath(path);
  if (!format.ok()) return format.status();
  switch (*format) {
    case MotionFormat::kAmassNpz: {
      AmassWriteOptions amass;
      amass.compressed = options.compress_npz;
      return WriteAmassNpz(path, motion, skeleton, amass);
    }
    case MotionFormat::kFeaturesNpy: {
      absl::StatusOr<Features> f = EncodeFeatures(motion, skeleton);
      if (!f.ok()) return WithPath(path, f.status());
      return WriteFeaturesNpy(path, *f);
    }
    case MotionFormat::kBvh:
      return WriteBvh(path, motion, skeleton);
  }
  return absl::InternalError("unreachable");
}

absl::StatusOr<Features> ReadFeaturesNpy(const std::string& path, double fps) {
  absl::StatusOr<io::NpyArray> a = io::ReadNpyFile(path);
  if (!a.ok()) return a.status();
  if (a->shape.size() != 2 || a->shape[1] != kFeatureDims)
    return absl::InvalidArgumentError(absl::StrFormat(
        "%s: features array has shape %s, expected (N, %d)", path, a->ShapeString(), kFeatureDims));
  if (a->shape[0] > std::numeric_limits<int>::max())
    return absl::InvalidArgumentError(absl::StrCat(path, ": too many frames"));
  Features f;
  f.fps = fps;
  f.num_frames = static_cast<int>(a->shape[0]);
  f.data.assign(a->data.begin(), a->data.end());  // double -> float
  if (absl::Status s = ValidateFeatures(f); !s.ok()) return WithPath(path, s);
  return f;
}

absl::Status WriteFeaturesNpy(const std::string& path, const Features& features) {
  if (absl::Status s = ValidateFeatures(features); !s.ok()) return WithPath(path, s);
  io::NpyArray a;
  a.shape = {features.num_frames, kFeatureDims};
  a.data.assign(features.data.begin(), features.data.end());
  return io::WriteNpyFile(path, a, io::NpyDtype::kFloat32);
}

}  // namespace motionedit::motion
