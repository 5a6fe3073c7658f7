#include "model/motion/skeleton.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <sstream>

#include "absl/strings/str_format.h"
#include "absl/strings/str_join.h"
#include "model/motion/default_skeleton_json.h"  // generated: kDefaultSkeletonJson
#include "nlohmann/json.hpp"

namespace motionedit::motion {

const std::array<const char*, kNumJoints> kJointNames = {
    "pelvis",         "left_hip",       "right_hip",     "spine1",
    "left_knee",      "right_knee",     "spine2",        "left_ankle",
    "right_ankle",    "spine3",         "left_foot",     "right_foot",
    "neck",           "left_collar",    "right_collar",  "head",
    "left_shoulder",  "right_shoulder", "left_elbow",    "right_elbow",
    "left_wrist",     "right_wrist"};

const std::array<int, kNumJoints> kJointParents = {
    -1, 0, 0, 0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 9, 9, 12, 13, 14, 16, 17, 18, 19};

absl::StatusOr<int> JointIndex(std::string_view name) {
  for (int j = 0; j < kNumJoints; ++j)
    if (name == kJointNames[j]) return j;
  return absl::NotFoundError(absl::StrFormat(
      "unknown joint name '%s' (expected one of the SMPL body joints: %s)", name,
      absl::StrJoin(kJointNames, ", ")));
}

const Skeleton& Skeleton::Default() {
  static const Skeleton* const kDefault = [] {
    auto s = FromJson(kDefaultSkeletonJson);
    if (!s.ok()) {
      // The bundled file is validated by tests; this cannot happen in a release.
      std::fprintf(stderr, "bundled default skeleton is invalid: %s\n",
                   std::string(s.status().message()).c_str());
      std::abort();
    }
    return new Skeleton(*std::move(s));
  }();
  return *kDefault;
}

absl::StatusOr<Skeleton> Skeleton::FromOffsets(
    const std::array<Vec3, kNumJoints>& offsets, std::string name) {
  for (int j = 0; j < kNumJoints; ++j) {
    const Vec3& o = offsets[j];
    if (!std::isfinite(o.x) || !std::isfinite(o.y) || !std::isfinite(o.z))
      return absl::InvalidArgumentError(
          absl::StrFormat("skeleton offset of joint '%s' is not finite", kJointNames[j]));
  }
  Skeleton s;
  s.name_ = std::move(name);
  s.offsets_ = offsets;
  return s;
}

absl::StatusOr<Skeleton> Skeleton::FromJson(std::string_view json_text) {
  nlohmann::json doc = nlohmann::json::parse(json_text, nullptr, /*allow_exceptions=*/false);
  if (doc.is_discarded()) return absl::InvalidArgumentError("skeleton file is not valid JSON");
  if (!doc.is_object() || !doc.contains("joints") || !doc["joints"].is_array())
    return absl::InvalidArgumentError("skeleton JSON needs a 'joints' array");
  const std::string units = doc.value("units", "m");
  double scale;
  if (units == "m") scale = 1.0;
  else if (units == "cm") scale = 0.01;
  else if (units == "mm") scale = 0.001;
  else return absl::InvalidArgumentError(absl::StrFormat("skeleton units '%s' unknown (m, cm or mm)", units));
  std::array<Vec3, kNumJoints> offsets{};
  std::array<bool, kNumJoints> seen{};
  for (const auto& joint : doc["joints"]) {
    if (!joint.is_object() || !joint.contains("name") || !joint["name"].is_string())
      return absl::InvalidArgumentError("skeleton joint entry needs a string 'name'");
    const std::string name = joint["name"].get<std::string>();
    auto index = JointIndex(name);
    if (!index.ok()) return absl::InvalidArgumentError(index.status().message());
    const int j = *index;
    if (seen[j]) return absl::InvalidArgumentError(absl::StrFormat("skeleton joint '%s' appears twice", name));
    seen[j] = true;
    // The topology is SMPL's; a parent that disagrees is an error, not a remap.
    if (joint.contains("parent")) {
      const auto& p = joint["parent"];
      const std::string want = kJointParents[j] < 0 ? "" : kJointNames[kJointParents[j]];
      const std::string got = p.is_null() ? "" : (p.is_string() ? p.get<std::string>() : "?");
      if (got != want)
        return absl::InvalidArgumentError(absl::StrFormat(
            "skeleton joint '%s' has parent '%s' but the SMPL topology needs '%s'", name,
            got.empty() ? "none" : got, want.empty() ? "none" : want));
    }
    const auto& off = joint.value("offset", nlohmann::json());
    if (!off.is_array() || off.size() != 3 || !off[0].is_number() || !off[1].is_number() ||
        !off[2].is_number())
      return absl::InvalidArgumentError(
          absl::StrFormat("skeleton joint '%s' needs an 'offset' of 3 numbers", name));
    offsets[j] = {off[0].get<double>() * scale, off[1].get<double>() * scale,
                  off[2].get<double>() * scale};
  }
  for (int j = 0; j < kNumJoints; ++j)
    if (!seen[j])
      return absl::InvalidArgumentError(
          absl::StrFormat("skeleton is missing joint '%s'", kJointNames[j]));
  return FromOffsets(offsets, doc.value("name", "custom"));
}

absl::StatusOr<Skeleton> Skeleton::Load(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return absl::NotFoundError(absl::StrFormat("cannot open skeleton file '%s'", path));
  std::stringstream ss;
  ss << in.rdbuf();
  auto s = FromJson(ss.str());
  if (!s.ok())
    return absl::Status(s.status().code(),
                        absl::StrFormat("%s: %s", path, s.status().message()));
  return s;
}

std::string Skeleton::ToJson() const {
  nlohmann::json doc;
  doc["name"] = name_;
  doc["units"] = "m";
  doc["joints"] = nlohmann::json::array();
  for (int j = 0; j < kNumJoints; ++j) {
    nlohmann::json e;
    e["name"] = kJointNames[j];
    e["parent"] = kJointParents[j] < 0 ? nlohmann::json(nullptr)
                                       : nlohmann::json(kJointNames[kJointParents[j]]);
    e["offset"] = {offsets_[j].x, offsets_[j].y, offsets_[j].z};
    doc["joints"].push_back(e);
  }
  return doc.dump(2);
}

double Skeleton::StandingPelvisHeight() const {
  // Rest-pose joint heights relative to the pelvis (body y is up in the rest pose).
  std::array<double, kNumJoints> y{};
  double lowest = 0;
  for (int j = 1; j < kNumJoints; ++j) {
    y[j] = y[kJointParents[j]] + offsets_[j].y;
    lowest = std::min(lowest, y[j]);
  }
  return -lowest + 0.02;
}

}  // namespace motionedit::motion
