#include "model/data/ops/edit_operator.h"

#include <functional>
#include <map>

#include "absl/strings/str_format.h"
#include "model/data/ops/ops_internal.h"

namespace motionedit::data::ops {
namespace {

using Op = std::function<absl::StatusOr<OperatorResult>(const OpContext&, Rng&)>;

const std::map<std::string, Op>& Registry() {
  static const std::map<std::string, Op>* const kOps = new std::map<std::string, Op>{
      {"raise_arm", [](const OpContext& c, Rng& r) { return RaiseOrLowerArm(c, true, r); }},
      {"lower_arm", [](const OpContext& c, Rng& r) { return RaiseOrLowerArm(c, false, r); }},
      {"other_side", OtherSide},
      {"faster", [](const OpContext& c, Rng& r) { return Tempo(c, true, r); }},
      {"slower", [](const OpContext& c, Rng& r) { return Tempo(c, false, r); }},
      {"bigger_steps", [](const OpContext& c, Rng& r) { return Steps(c, true, r); }},
      {"smaller_steps", [](const OpContext& c, Rng& r) { return Steps(c, false, r); }},
      {"squat_deeper", [](const OpContext& c, Rng& r) { return Squat(c, true, r); }},
      {"squat_shallower", [](const OpContext& c, Rng& r) { return Squat(c, false, r); }},
      {"jump_higher", JumpHigher},
      {"turn_left", [](const OpContext& c, Rng& r) { return Turn(c, true, r); }},
      {"turn_right", [](const OpContext& c, Rng& r) { return Turn(c, false, r); }},
      {"lean_forward", [](const OpContext& c, Rng& r) { return Lean(c, true, r); }},
      {"stand_straighter", [](const OpContext& c, Rng& r) { return Lean(c, false, r); }},
      {"kick_higher", KickHigher},
      {"arms_wider", ArmsWider},
      {"earlier", [](const OpContext& c, Rng& r) { return Shift(c, true, r); }},
      {"later", [](const OpContext& c, Rng& r) { return Shift(c, false, r); }},
      {"keep_arms_still", KeepArmsStill},
  };
  return *kOps;
}

}  // namespace

const std::vector<std::string>& OperatorFamilies() {
  static const std::vector<std::string>* const kNames = [] {
    auto* v = new std::vector<std::string>;
    for (const auto& [name, op] : Registry()) v->push_back(name);
    return v;
  }();
  return *kNames;
}

namespace {

// The input checked and seen as the operators see it.
absl::StatusOr<OpContext> ContextOf(const OperatorInput& in) {
  if (in.clip == nullptr) return absl::InvalidArgumentError("edit operator: no clip");
  if (absl::Status s = motion::ValidateMotion(*in.clip); !s.ok()) return s;
  const int frames = in.frames > 0 ? in.frames : in.clip->num_frames - in.start;
  if (in.start < 0 || frames < 8 || in.start + frames > in.clip->num_frames)
    return absl::InvalidArgumentError(absl::StrFormat(
        "edit operator: window [%d, %d) of a %d-frame clip (need at least 8 frames inside it)", in.start,
        in.start + frames, in.clip->num_frames));
  if (frames > in.max_frames)
    return absl::InvalidArgumentError(
        absl::StrFormat("edit operator: a %d-frame window is longer than max_frames %d", frames, in.max_frames));
  const motion::Skeleton& skeleton = in.skeleton ? *in.skeleton : motion::Skeleton::Default();
  return OpContext{*in.clip, in.start, frames, skeleton, in.max_frames, in.same_length_tempo, in.loop_tempo,
                   in.lower_to_hang};
}

// What every operator's result must satisfy.
absl::Status CheckResult(const std::string& family, const OperatorResult& result, const OpContext& c) {
  if (absl::Status s = motion::ValidateMotion(result.target); !s.ok())
    return absl::InternalError(absl::StrFormat("%s made an invalid target: %s", family, s.message()));
  if (result.target.num_frames > c.max_frames || result.source.num_frames > c.max_frames)
    return NotApplicable(family, absl::StrFormat("the edit would need %d frames (max_frames %d)",
                                                 result.target.num_frames, c.max_frames));
  return CheckPlausible(family, result.source, result.target, c.skeleton);
}

}  // namespace

absl::StatusOr<OperatorResult> ApplyOperator(const std::string& family, const OperatorInput& in, Rng& rng) {
  const auto it = Registry().find(family);
  if (it == Registry().end())
    return absl::InvalidArgumentError(absl::StrFormat("no edit operator for family '%s'", family));
  auto c = ContextOf(in);
  if (!c.ok()) return c.status();
  auto result = it->second(*c, rng);
  if (!result.ok()) return result.status();
  if (absl::Status s = CheckResult(family, *result, *c); !s.ok()) return s;
  return result;
}

std::string ContrastFamily(const std::string& family) {
  static const std::map<std::string, std::string>* const kOpposite = [] {
    auto* m = new std::map<std::string, std::string>;
    for (const auto& [a, b] : std::vector<std::pair<std::string, std::string>>{{"faster", "slower"},
                                                                             {"bigger_steps", "smaller_steps"},
                                                                             {"squat_deeper", "squat_shallower"},
                                                                             {"lean_forward", "stand_straighter"},
                                                                             {"earlier", "later"},
                                                                             {"turn_left", "turn_right"}}) {
      (*m)[a] = b;
      (*m)[b] = a;
    }
    return m;
  }();
  const auto it = kOpposite->find(family);
  return it == kOpposite->end() ? "" : it->second;
}

bool HasSidePairs(const std::string& family) { return family == "raise_arm" || family == "lower_arm"; }

absl::StatusOr<std::array<OperatorResult, 2>> ApplySidePair(const std::string& family, const OperatorInput& in,
                                                            Rng& rng) {
  if (!HasSidePairs(family))
    return absl::InvalidArgumentError(
        absl::StrFormat("no side pairs for family '%s' (only raise_arm and lower_arm)", family));
  auto c = ContextOf(in);
  if (!c.ok()) return c.status();
  auto pair = RaiseOrLowerArmPair(*c, family == "raise_arm", rng);
  if (!pair.ok()) return pair.status();
  for (const OperatorResult& r : *pair)
    if (absl::Status s = CheckResult(family, r, *c); !s.ok()) return s;
  return pair;
}

}  // namespace motionedit::data::ops
