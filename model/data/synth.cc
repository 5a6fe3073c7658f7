#include "model/data/synth.h"

#include <algorithm>
#include <atomic>
#include <mutex>
#include <thread>

#include "absl/strings/str_format.h"
#include "model/data/edits.h"
#include "model/data/ground_truth.h"
#include "model/data/ops/posed.h"

namespace motionedit::data {
namespace {

int Threads(int requested) {
  if (requested > 0) return requested;
  return std::max(1u, std::thread::hardware_concurrency());
}

// Whether a generator arm edit moves its wrist at least min_rise metres
// (always true for other families, and with min_rise 0).
bool ArmEditLargeEnough(const std::string& family, const EditInstance& edit, const motion::Motion& source,
                        const motion::Motion& target, const motion::Skeleton& skeleton, double min_rise) {
  const bool raise = family == "raise_arm";
  if (min_rise <= 0 || (!raise && family != "lower_arm")) return true;
  const int side = edit.target.raise_side == Side::kLeft ? 0 : 1;
  const ops::PosedMotion s(source, skeleton), t(target, skeleton);
  return (raise ? ops::WristRise(s, t, side) : ops::WristRise(t, s, side)) >= min_rise;
}

// With shared_squat_depth: a squat edit's source depth drawn again from the
// one range, its target keeping the drawn change.
void ShareSquatDepth(const std::string& family, EditInstance* edit, Rng& rng) {
  if (family != "squat_deeper" && family != "squat_shallower") return;
  const double change = edit->target.squat_depth - edit->source.squat_depth;
  edit->source.squat_depth = rng.Uniform(kSharedSquatDepth[0], kSharedSquatDepth[1]);
  edit->target.squat_depth = edit->source.squat_depth + change;
}

}  // namespace

int GeneratorFamily(int index) { return index % static_cast<int>(AllEditFamilies().size()); }

absl::StatusOr<Triplet> GenerateTriplet(const SynthOptions& options, int index) {
  const motion::Skeleton& skeleton = options.skeleton ? *options.skeleton : motion::Skeleton::Default();
  const auto& families = AllEditFamilies();
  Rng rng = Rng::For(options.seed, /*stream=*/1, static_cast<uint64_t>(index));
  // Families in turn, so every family is equally represented.
  const int family = GeneratorFamily(index);
  const bool held_out = rng.Chance(options.held_out_share);
  // Redraw (deterministically) until both motions fit in max_frames, as
  // MotionFix clips do (at most 10 s).
  EditInstance edit;
  absl::StatusOr<motion::Motion> source, target;
  // The varieties draw from streams of their own, so that a varied triplet is
  // the plain generator's sample i (the same edit, instruction, style and
  // split) carried differently, and a plain one in a partly varied dataset is
  // exactly that sample: no edit of the plain test split is trained on.
  const bool varied =
      Rng::For(options.seed, /*stream=*/2, static_cast<uint64_t>(index)).Chance(options.variety_share);
  Rng variety_rng = Rng::For(options.seed, /*stream=*/3, static_cast<uint64_t>(index));
  Rng depth_rng = Rng::For(options.seed, /*stream=*/4, static_cast<uint64_t>(index));
  for (int attempt = 0;; ++attempt) {
    edit = MakeEdit(family, held_out, rng, options.extra_phrasings);
    if (options.shared_squat_depth) ShareSquatDepth(families[family].name, &edit, depth_rng);
    Style style = Style::Random(rng);
    if (varied) {
      style.AddPoseVariety(options.pose_variety, variety_rng);
      style.AddGaitVariety(options.gait_variety, variety_rng);
    }
    source = Synthesize(edit.source, style, skeleton, options.fps);
    if (!source.ok()) return source.status();
    target = Synthesize(edit.target, style, skeleton, options.fps);
    if (!target.ok()) return target.status();
    const bool fits = source->num_frames <= options.max_frames && target->num_frames <= options.max_frames;
    if (fits && ArmEditLargeEnough(families[family].name, edit, *source, *target, skeleton, options.min_arm_rise))
      break;
    if (attempt == 50)
      return absl::InternalError(absl::StrFormat(
          "sample %d: no motion of at most %d frames (and, for an arm edit, a wrist moving >= %.2f m) in 50 draws",
          index, options.max_frames, options.min_arm_rise));
  }

  auto made = MakeLabelledTriplet(*source, *target, families[family].timing, skeleton);
  if (!made.ok()) return made.status();
  Triplet t = *std::move(made);
  t.info.id = absl::StrFormat("synth-%06d", index);
  const double u = rng.Uniform();
  t.info.split = held_out ? "test" : u < 0.8 ? "train" : u < 0.9 ? "val" : "test";
  t.info.instruction = edit.instruction;
  t.info.family = families[family].name;
  t.info.action = ActionName(edit.source.action);
  t.info.phrasing = edit.phrasing;
  t.info.held_out_phrasing = edit.held_out_phrasing;
  return t;
}

absl::StatusOr<Triplet> MakeLabelledTriplet(const motion::Motion& source, const motion::Motion& target, bool timing,
                                            const motion::Skeleton& skeleton) {
  Triplet t;
  auto src = motion::EncodeFeatures(source, skeleton);
  if (!src.ok()) return src.status();
  auto tgt = motion::EncodeFeatures(target, skeleton);
  if (!tgt.ok()) return tgt.status();
  t.source = *std::move(src);
  t.target = *std::move(tgt);
  auto labels = LabelEdit(t.source, t.target, timing);
  if (!labels.ok()) return labels.status();
  t.has_labels = true;
  t.changed_joints = labels->changed_joints;
  t.source_frame_changed = std::move(labels->source_frame_changed);
  t.target_frame_changed = std::move(labels->target_frame_changed);
  t.frame_similarity = std::move(labels->frame_similarity);
  return t;
}

absl::Status AddSoftDtwTargets(std::vector<Triplet>* triplets, double gamma, int num_threads,
                               const SynthOptions::Progress* progress) {
  // In chunks, so progress can be reported and memory stays bounded.
  const size_t chunk = 64;
  for (size_t begin = 0; begin < triplets->size(); begin += chunk) {
    const size_t end = std::min(triplets->size(), begin + chunk);
    std::vector<const motion::Features*> src, tgt;
    for (size_t i = begin; i < end; ++i) src.push_back(&(*triplets)[i].source), tgt.push_back(&(*triplets)[i].target);
    auto targets = ComputeSoftDtwTargets(src, tgt, gamma, num_threads);
    if (!targets.ok()) return targets.status();
    for (size_t i = begin; i < end; ++i) {
      Triplet& t = (*triplets)[i];
      t.sdtw_raw = targets->raw[i - begin];
      t.sdtw_divergence = targets->divergence[i - begin];
      t.sdtw_debiased = targets->debiased[i - begin];
      t.has_softdtw = true;
    }
    if (progress && *progress) (*progress)("soft-dtw", static_cast<int64_t>(end), static_cast<int64_t>(triplets->size()));
  }
  return absl::OkStatus();
}

absl::Status CheckSynthOptions(const SynthOptions& options) {
  if (options.pairs <= 0)
    return absl::InvalidArgumentError(absl::StrFormat("--pairs must be > 0, got %d", options.pairs));
  if (!(options.fps > 0)) return absl::InvalidArgumentError("fps must be > 0");
  if (options.max_frames < 30) return absl::InvalidArgumentError("max_frames must be at least 30");
  const std::pair<const char*, double> shares[] = {
      {"pose variety (--pose_variety)", options.pose_variety},
      {"gait variety (--gait_variety)", options.gait_variety},
      {"variety share (--variety_share)", options.variety_share},
      {"generator share (--generator_share)", options.generator_share},
      {"side-pair share (--side_pairs)", options.side_pairs},
      {"contrast-pair share (--contrast_pairs)", options.contrast_pairs},
      {"whole-clip share (--whole_clips)", options.whole_clips},
      {"least arm rise (--min_arm_rise, metres)", options.min_arm_rise},
  };
  for (const auto& [what, value] : shares)
    if (!(value >= 0 && value <= 1))
      return absl::InvalidArgumentError(absl::StrFormat("%s must be between 0 and 1, got %g", what, value));
  return absl::OkStatus();
}

absl::StatusOr<std::vector<Triplet>> GenerateTriplets(const SynthOptions& options) {
  if (absl::Status s = CheckSynthOptions(options); !s.ok()) return s;
  std::vector<Triplet> out(options.pairs);
  std::vector<absl::Status> errors(options.pairs);
  std::atomic<int> next{0}, done{0};
  std::mutex progress_mu;
  auto worker = [&] {
    for (int i = next++; i < options.pairs; i = next++) {
      auto t = GenerateTriplet(options, i);
      if (t.ok()) out[i] = *std::move(t);
      else errors[i] = t.status();
      const int d = ++done;
      if (options.progress) {
        std::lock_guard<std::mutex> lock(progress_mu);
        options.progress("motions", d, options.pairs);
      }
    }
  };
  const int threads = std::min(Threads(options.num_threads), options.pairs);
  std::vector<std::thread> pool;
  for (int k = 0; k < threads; ++k) pool.emplace_back(worker);
  for (auto& th : pool) th.join();
  for (int i = 0; i < options.pairs; ++i)
    if (!errors[i].ok())
      return absl::Status(errors[i].code(), absl::StrFormat("sample %d: %s", i, errors[i].message()));
  if (options.compute_softdtw) {
    if (absl::Status s = AddSoftDtwTargets(&out, options.softdtw_gamma, options.num_threads, &options.progress); !s.ok())
      return s;
  }
  return out;
}

}  // namespace motionedit::data
