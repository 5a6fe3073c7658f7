#include "server/convert.h"

#include <cmath>
#include <mutex>
#include <random>
#include <set>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "model/diffusion/sampler_names.h"
#include "proto/codec/motion_codec.h"
#include "model/engine/limits.h"
#include "model/motion/features.h"
#include "model/motion/kinematics.h"
#include "model/motion/resample.h"
#include "model/motion/skeleton.h"

namespace motionedit::server {
namespace {

absl::Status Invalid(const std::string& m) { return absl::InvalidArgumentError(m); }

template <typename Repeated>
absl::Status CheckFinite(const Repeated& values, const char* field) {
  for (int i = 0; i < values.size(); ++i)
    if (!std::isfinite(values.Get(i)))
      return Invalid(absl::StrFormat("%s[%d] is not finite (%g)", field, i, values.Get(i)));
  return absl::OkStatus();
}

// The source as features at the model's frame rate, and where it stands.
absl::Status ConvertSource(const v1::Motion& m, const engine::Limits& limits, engine::EditRequest* out) {
  if (!(m.fps() > 0) || !std::isfinite(m.fps()))
    return Invalid(absl::StrFormat("source.fps must be > 0 (got %g)", m.fps()));
  if (m.num_frames() <= 0) return Invalid(absl::StrFormat("source.num_frames must be > 0 (got %d)", m.num_frames()));
  // Bounded before any decoding or resampling (a few frames at a low rate
  // would otherwise resample to a huge clip); ValidateRequest checks the
  // converted source again.
  const double at_model_rate = m.num_frames() * engine::kModelFps / m.fps();
  if (m.num_frames() > 100000 || at_model_rate > limits.max_frames + 0.5)
    return Invalid(absl::StrFormat("source has %d frames at %g fps = %.0f frames at the model's %g fps; at most %d",
                                   m.num_frames(), m.fps(), at_model_rate, engine::kModelFps, limits.max_frames));
  const size_t n = static_cast<size_t>(m.num_frames());
  if (m.features_size() > 0) {
    if (m.poses_size() > 0 || m.trans_size() > 0)
      return Invalid("source: give either features or poses + trans, not both");
    if (static_cast<size_t>(m.features_size()) != n * motion::kFeatureDims)
      return Invalid(absl::StrFormat("source.features has %d values; num_frames %d x %d = %d expected",
                                     m.features_size(), m.num_frames(), motion::kFeatureDims,
                                     n * motion::kFeatureDims));
    if (absl::Status s = CheckFinite(m.features(), "source.features"); !s.ok()) return s;
    motion::Features f;
    f.num_frames = m.num_frames();
    f.data.assign(m.features().begin(), m.features().end());
    if (std::abs(m.fps() - engine::kModelFps) > 1e-6) {
      auto decoded = motion::DecodeFeatures(f);
      if (!decoded.ok()) return Invalid(absl::StrCat("source.features: ", decoded.status().message()));
      decoded->fps = m.fps();
      auto resampled = motion::Resample(*decoded, engine::kModelFps);
      if (!resampled.ok()) return Invalid(absl::StrCat("source: ", resampled.status().message()));
      auto encoded = motion::EncodeFeatures(*resampled, motion::Skeleton::Default());
      if (!encoded.ok()) return Invalid(absl::StrCat("source: ", encoded.status().message()));
      f = *std::move(encoded);
    } else if (absl::Status s = motion::ValidateFeatures(f); !s.ok()) {
      return Invalid(absl::StrCat("source.features: ", s.message()));
    }
    out->source = std::move(f);
    out->placement = {};
    return absl::OkStatus();
  }
  if (static_cast<size_t>(m.poses_size()) != n * motion::kNumJoints * 3)
    return Invalid(absl::StrFormat("source.poses has %d values; num_frames %d x 66 = %d expected (or give features)",
                                   m.poses_size(), m.num_frames(), n * 66));
  if (static_cast<size_t>(m.trans_size()) != n * 3)
    return Invalid(absl::StrFormat("source.trans has %d values; num_frames %d x 3 = %d expected", m.trans_size(),
                                   m.num_frames(), n * 3));
  if (absl::Status s = CheckFinite(m.poses(), "source.poses"); !s.ok()) return s;
  if (absl::Status s = CheckFinite(m.trans(), "source.trans"); !s.ok()) return s;
  motion::Motion mo;
  mo.fps = m.fps();
  mo.num_frames = m.num_frames();
  mo.poses.assign(m.poses().begin(), m.poses().end());
  mo.trans.assign(m.trans().begin(), m.trans().end());
  if (std::abs(m.fps() - engine::kModelFps) > 1e-6) {
    auto resampled = motion::Resample(mo, engine::kModelFps);
    if (!resampled.ok()) return Invalid(absl::StrCat("source: ", resampled.status().message()));
    mo = *std::move(resampled);
  }
  auto f = motion::EncodeFeatures(mo, motion::Skeleton::Default());
  if (!f.ok()) return Invalid(absl::StrCat("source: ", f.status().message()));
  out->source = *std::move(f);
  out->placement = motion::PlacementOf(mo);
  return absl::OkStatus();
}

}  // namespace

std::string NewRequestId() {
  static std::mutex mu;
  static std::mt19937_64 rng{std::random_device{}()};
  std::lock_guard<std::mutex> l(mu);
  return absl::StrFormat("req-%016x", rng());
}

uint64_t SeedFromRequestId(const std::string& id) {
  uint64_t h = 0xcbf29ce484222325ull;  // FNV-1a, 64 bits
  for (unsigned char c : id) h = (h ^ c) * 0x100000001b3ull;
  return h != 0 ? h : 1;
}

absl::StatusOr<engine::EditRequest> FromProto(const v1::EditRequest& r, const engine::Limits& limits,
                                              const std::string& default_sampler) {
  engine::EditRequest out;
  out.id = r.request_id().empty() ? NewRequestId() : r.request_id();  // "" = server-assigned
  if (out.id.size() > 256) return Invalid("request_id is longer than 256 bytes");
  if (!r.has_source()) return Invalid("source is missing");
  if (absl::Status s = ConvertSource(r.source(), limits, &out); !s.ok()) return s;
  out.instruction = r.instruction();
  const v1::SamplingOptions& s = r.sampling();
  // The wire's zeros mean "the default"; ValidateRequest checks the ranges.
  out.sampler = s.sampler().empty() ? default_sampler : s.sampler();
  if (auto canonical = diffusion::CanonicalSamplerName(out.sampler); canonical.ok()) out.sampler = *canonical;
  out.steps = s.steps();
  if (!std::isfinite(s.guidance_text()) || s.guidance_text() < 0)
    return Invalid("sampling.guidance_text must be finite and >= 0 (0 = the model's default)");
  if (!std::isfinite(s.guidance_motion()) || s.guidance_motion() < 0)
    return Invalid("sampling.guidance_motion must be finite and >= 0 (0 = the model's default)");
  out.guidance_text = s.guidance_text() > 0 ? s.guidance_text() : -1;
  out.guidance_motion = s.guidance_motion() > 0 ? s.guidance_motion() : -1;
  // 0 = derived from the request id: the same id gives the same edit on any
  // build; a server-assigned id is random, and so is its seed.
  out.seed = s.seed() != 0 ? s.seed() : SeedFromRequestId(out.id);
  out.target_frames = r.target_frames();
  out.preview_every = r.preview_every();
  const v1::EditControls& c = r.controls();
  out.strength = c.strength() == 0 ? 1.0 : c.strength();
  out.locked_joints.assign(c.locked_joints().begin(), c.locked_joints().end());
  // Locked frames index the source as sent; the engine locks the model-rate
  // frames they fall on.
  const v1::Motion& src = r.source();
  const bool resampled = std::abs(src.fps() - engine::kModelFps) > 1e-6;
  std::set<int> frames;
  for (int f : c.locked_frames()) {
    if (f < 0 || f >= src.num_frames())
      return Invalid(absl::StrFormat("controls.locked_frames: frame %d is out of range [0, %d) (the source's frames as sent)",
                                     f, src.num_frames()));
    const int at_model = resampled ? static_cast<int>(std::lround(f * engine::kModelFps / src.fps())) : f;
    frames.insert(std::min(at_model, out.source.num_frames - 1));
  }
  out.locked_frames.assign(frames.begin(), frames.end());
  // The result goes back at the source's rate (or output_fps), with the
  // source's frame count when it keeps the source's length.
  if (!std::isfinite(r.output_fps()) || r.output_fps() < 0)
    return Invalid(absl::StrFormat("output_fps %g must be finite and >= 0 (0 = the source's)", r.output_fps()));
  out.output_fps = r.output_fps() > 0 ? r.output_fps() : src.fps();
  if (r.target_frames() == 0 && std::abs(out.output_fps - src.fps()) < 1e-6) out.output_frames = src.num_frames();
  return out;
}

v1::EditResult ToProto(const engine::EditResult& r, double output_fps, int output_frames) {
  v1::EditResult out;
  out.set_request_id(r.id);
  const int n = r.motion.num_frames;
  const bool same_rate = !(output_fps > 0) || std::abs(output_fps - engine::kModelFps) < 1e-6;
  if (same_rate && (output_frames <= 0 || output_frames == n)) {
    *out.mutable_motion() = codec::MotionToProto(r.motion);
    out.mutable_joints()->Assign(r.joints.begin(), r.joints.end());
  } else {
    // Back to the asked rate: the same time span (first and last frames
    // kept), rotations slerped, translation linear; joints by FK again.
    const double fps = same_rate ? engine::kModelFps : output_fps;
    const int frames = output_frames > 0 ? output_frames
                                         : static_cast<int>(std::floor((n - 1) * fps / engine::kModelFps + 1e-9)) + 1;
    auto m = motion::Retime(r.motion, frames);
    auto joints = m.ok() ? motion::ForwardKinematics(motion::Skeleton::Default(), *m)
                         : absl::StatusOr<std::vector<double>>(m.status());
    if (m.ok() && joints.ok()) {
      m->fps = fps;
      *out.mutable_motion() = codec::MotionToProto(*m);
      out.mutable_joints()->Assign(joints->begin(), joints->end());
    } else {  // cannot happen for a decoded result; keep the model's rate rather than fail the edit
      *out.mutable_motion() = codec::MotionToProto(r.motion);
      out.mutable_joints()->Assign(r.joints.begin(), r.joints.end());
    }
  }
  out.mutable_joint_change()->Assign(r.joint_change.begin(), r.joint_change.end());
  out.mutable_frame_similarity()->Assign(r.frame_similarity.begin(), r.frame_similarity.end());
  out.mutable_features()->Assign(r.features.data.begin(), r.features.data.end());
  out.set_steps(r.steps);
  v1::SourceDistance* d = out.mutable_source_distance();
  d->set_overall(r.source_distance.overall);
  for (int g = 0; g < data::kNumJointGroups; ++g)
    (*d->mutable_groups())[data::JointGroupNames()[g]] = r.source_distance.group[g];
  d->set_worst_group(data::JointGroupNames()[r.source_distance.worst()]);
  d->set_worst(r.source_distance.group[r.source_distance.worst()]);
  d->set_warn_above(data::kSourceDistanceWarn);
  return out;
}

v1::EditEvent ToProto(const JobEvent& e, const engine::EditRequest& request) {
  v1::EditEvent out;
  switch (e.kind) {
    case JobEvent::Kind::kQueued:
      out.mutable_queued()->set_request_id(request.id);
      out.mutable_queued()->set_position(e.position);
      break;
    case JobEvent::Kind::kProgress:
      out.mutable_progress()->set_step(e.step);
      out.mutable_progress()->set_total_steps(e.total_steps);
      break;
    case JobEvent::Kind::kPreview:
      out.mutable_preview()->set_step(e.step);
      *out.mutable_preview()->mutable_motion() = codec::FeaturesToProto(e.preview, engine::kModelFps);
      break;
    case JobEvent::Kind::kResult: {
      // output_frames is the source's frame count as sent, for an edit that
      // keeps the source's length; one the model gave another length (a
      // tempo instruction under a length head, engine/length_policy.h) goes
      // back over its own time span instead.
      const bool kept = e.result.motion.num_frames == request.source.num_frames;
      *out.mutable_result() = ToProto(e.result, request.output_fps, kept ? request.output_frames : 0);
      out.mutable_result()->set_total_seconds(e.total_seconds);
      out.mutable_result()->set_queue_seconds(e.queue_seconds);
      break;
    }
  }
  return out;
}

}  // namespace motionedit::server
