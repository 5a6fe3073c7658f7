#include "model/data/sources.h"

#include <algorithm>
#include <atomic>
#include <filesystem>
#include <mutex>
#include <optional>

#include "absl/strings/ascii.h"
#include "absl/strings/str_format.h"
#include "model/data/edits.h"
#include "model/data/ops/edit_operator.h"
#include "model/data/rng.h"
#include "model/motion/motion_file.h"
#include "model/motion/resample.h"
#include "model/softdtw/parallel_for.h"

namespace motionedit::data {
namespace {

namespace fs = std::filesystem;

// Half of the test split's triplets are worded with held-out phrasings.
constexpr double kHeldOutShareOfTest = 0.5;
constexpr int kDrawsPerFamily = 40;

uint64_t HashName(const std::string& s) {
  uint64_t h = 1469598103934665603ULL;  // FNV-1a
  for (unsigned char c : s) h = (h ^ c) * 1099511628211ULL;
  return h;
}

std::string SplitOf(const std::string& name, uint64_t seed) {
  const double u = Rng(Mix64(HashName(name)) ^ seed).Uniform();
  return u < 0.8 ? "train" : u < 0.9 ? "val" : "test";
}

}  // namespace

absl::StatusOr<SourceFolder> LoadSourceFolder(const std::string& dir, double fps) {
  std::error_code ec;
  if (!fs::is_directory(dir, ec)) return absl::NotFoundError(absl::StrFormat("--sources %s is not a folder", dir));
  std::vector<fs::path> paths;
  for (auto it = fs::recursive_directory_iterator(dir, ec); !ec && it != fs::recursive_directory_iterator();
       it.increment(ec)) {
    if (!it->is_regular_file()) continue;
    const std::string ext = absl::AsciiStrToLower(it->path().extension().string());
    if (ext == ".npz" || ext == ".npy" || ext == ".bvh") paths.push_back(it->path());
  }
  if (ec) return absl::InternalError(absl::StrFormat("--sources %s: cannot list it: %s", dir, ec.message()));
  std::sort(paths.begin(), paths.end());
  SourceFolder out;
  for (const fs::path& p : paths) {
    const std::string name = fs::relative(p, dir).generic_string();
    auto loaded = motion::LoadMotionFile(p.string());
    if (!loaded.ok()) {
      out.skipped.push_back(absl::StrFormat("%s: %s", name, loaded.status().message()));
      continue;
    }
    auto m = loaded->motion.fps == fps ? absl::StatusOr<motion::Motion>(loaded->motion)
                                       : motion::Resample(loaded->motion, fps);
    if (!m.ok()) {
      out.skipped.push_back(absl::StrFormat("%s: %s", name, m.status().message()));
      continue;
    }
    if (m->num_frames < fps) {
      out.skipped.push_back(absl::StrFormat("%s: %d frames at %g fps is under one second", name, m->num_frames, fps));
      continue;
    }
    out.clips.push_back({name, "", *std::move(m)});
  }
  if (out.clips.empty())
    return absl::InvalidArgumentError(absl::StrFormat(
        "--sources %s: no usable motion (.npz, .npy or .bvh) in it%s", dir,
        out.skipped.empty() ? "" : absl::StrFormat("; skipped %d, e.g. %s", out.skipped.size(), out.skipped[0])));
  return out;
}

absl::StatusOr<std::vector<Triplet>> GenerateSourceTriplets(const std::vector<SourceClip>& clips,
                                                            const SynthOptions& options) {
  if (clips.empty()) return absl::InvalidArgumentError("no source clips");
  if (absl::Status s = CheckSynthOptions(options); !s.ok()) return s;
  const motion::Skeleton& skeleton = options.skeleton ? *options.skeleton : motion::Skeleton::Default();
  const auto& families = AllEditFamilies();
  const int num_families = static_cast<int>(families.size());
  std::vector<std::string> splits(clips.size());
  for (size_t c = 0; c < clips.size(); ++c) splits[c] = clips[c].split.empty() ? SplitOf(clips[c].name, options.seed) : clips[c].split;

  std::vector<Triplet> out(options.pairs);
  std::vector<std::optional<Triplet>> partners(options.pairs);  // triplet i's other side or opposite edit
  std::vector<absl::Status> errors(options.pairs);
  std::atomic<int> done{0};
  std::mutex progress_mu;
  softdtw::internal::ParallelFor(options.pairs, options.num_threads, [&](int i, int) {
    // same_length_tempo: the generator's tempo targets have another length;
    // an operator's edit takes the place of such a sample.
    const std::string& generator_family = AllEditFamilies()[GeneratorFamily(i)].name;
    const bool generator_tempo = generator_family == "faster" || generator_family == "slower";
    if (Rng::For(options.seed, /*stream=*/11, static_cast<uint64_t>(i)).Chance(options.generator_share) &&
        !(options.same_length_tempo && generator_tempo)) {
      auto t = GenerateTriplet(options, i);
      if (t.ok()) out[i] = *std::move(t);
      else errors[i] = t.status();
      if (options.progress) {
        std::lock_guard<std::mutex> lock(progress_mu);
        options.progress("motions", ++done, options.pairs);
      }
      return;
    }
    Rng rng = Rng::For(options.seed, /*stream=*/10, static_cast<uint64_t>(i));
    // Its own stream: a dataset made without side pairs is drawn as before.
    const bool paired =
        options.side_pairs > 0 && Rng::For(options.seed, /*stream=*/12, static_cast<uint64_t>(i)).Chance(options.side_pairs);
    const bool contrasted = options.contrast_pairs > 0 &&
                            Rng::For(options.seed, /*stream=*/13, static_cast<uint64_t>(i)).Chance(options.contrast_pairs);
    Rng whole_rng = Rng::For(options.seed, /*stream=*/14, static_cast<uint64_t>(i));
    absl::Status last = absl::FailedPreconditionError("no draw");
    bool made = false;
    for (int k = 0; k < num_families && !made; ++k) {
      const int family = (i + k) % num_families;
      for (int draw = 0; draw < kDrawsPerFamily && !made; ++draw) {
        const int c = rng.Int(static_cast<int>(clips.size()));
        const motion::Motion& clip = clips[c].motion;
        const int longest = std::min(options.max_frames, clip.num_frames);
        const int shortest = std::min(longest, static_cast<int>(2 * options.fps));
        // Drawn even for a whole-clip window, so the clip stream stays as without the option.
        int frames = shortest + rng.Int(longest - shortest + 1);
        if (options.whole_clips > 0 && whole_rng.Chance(options.whole_clips)) frames = longest;
        ops::OperatorInput in;
        in.clip = &clip;
        in.start = rng.Int(clip.num_frames - frames + 1);
        in.frames = frames;
        in.skeleton = &skeleton;
        in.max_frames = options.max_frames;
        in.same_length_tempo = options.same_length_tempo;
        in.loop_tempo = options.loop_tempo;
        in.lower_to_hang = options.lower_to_hang;
        const std::string& name = families[family].name;
        // Labels a result of family `fam`; the phrasing's draws come from `phrase_rng`.
        auto label = [&](const ops::OperatorResult& r, Rng phrase_rng, const std::string& id,
                         int fam) -> absl::StatusOr<Triplet> {
          auto t = MakeLabelledTriplet(r.source, r.target, families[fam].timing, skeleton);
          if (!t.ok()) return t.status();
          SampleInfo& info = t->info;
          info.id = id;
          info.split = splits[c];
          info.family = families[fam].name;
          info.action = clips[c].name;
          info.held_out_phrasing = info.split == "test" && phrase_rng.Chance(kHeldOutShareOfTest);
          const Side side = r.side == 0 ? Side::kLeft : Side::kRight;
          info.instruction = PhraseEdit(fam, info.held_out_phrasing, side, r.limb, phrase_rng,
                                        options.extra_phrasings, &info.phrasing, clips[c].name);
          return t;
        };
        const std::string id = absl::StrFormat("src-%06d", i);
        // An operator's refusal draws again; any other error ends triplet i.
        auto fatal = [&](const absl::Status& st) {
          if (st.code() == absl::StatusCode::kFailedPrecondition) {
            last = st;
            return false;
          }
          errors[i] = absl::Status(st.code(), absl::StrFormat("%s: %s", clips[c].name, st.message()));
          return true;
        };
        // Keeps triplet i and its partner (a side pair's other side, a
        // contrast pair's opposite edit).
        auto keep = [&](absl::StatusOr<Triplet> a, absl::StatusOr<Triplet> b) {
          if (!a.ok() || !b.ok()) {
            errors[i] = a.ok() ? b.status() : a.status();
            return;
          }
          out[i] = *std::move(a);
          partners[i] = *std::move(b);
        };
        if (paired && ops::HasSidePairs(name)) {
          auto pair = ops::ApplySidePair(name, in, rng);
          if (!pair.ok()) {
            if (fatal(pair.status())) return;
            continue;
          }
          // The two sides in a drawn order, worded with the same draws (the
          // same phrasing, held out or not, with the other side's word).
          const int first = rng.Int(2);
          const Rng phrase_rng = rng;
          rng.Next();
          keep(label((*pair)[first], phrase_rng, id, family), label((*pair)[1 - first], phrase_rng, id + "-pair", family));
          made = errors[i].ok();
          if (!made) return;
          continue;
        }
        const std::string contrast = contrasted ? ops::ContrastFamily(name) : "";
        if (!contrast.empty()) {
          // Both opposite edits of one window, each with its own draws.
          Rng rng_a = rng, rng_b = Rng(rng.Next());
          rng.Next();
          auto a = ops::ApplyOperator(name, in, rng_a);
          auto b = a.ok() ? ops::ApplyOperator(contrast, in, rng_b) : a;
          if (!b.ok()) {
            if (fatal(b.status())) return;
            continue;
          }
          if (a->source.poses != b->source.poses || a->source.trans != b->source.trans) {
            last = absl::FailedPreconditionError(absl::StrFormat("%s and %s edit different sources", name, contrast));
            continue;
          }
          keep(label(*a, rng_a, id, family), label(*b, rng_b, id + "-contrast", *EditFamilyIndex(contrast)));
          made = errors[i].ok();
          if (!made) return;
          continue;
        }
        auto r = ops::ApplyOperator(name, in, rng);
        if (!r.ok()) {
          if (fatal(r.status())) return;
          continue;
        }
        auto t = label(*r, rng, id, family);
        if (!t.ok()) {
          errors[i] = t.status();
          return;
        }
        out[i] = *std::move(t);
        made = true;
      }
    }
    if (!made)
      errors[i] = absl::FailedPreconditionError(
          absl::StrFormat("no edit operator applies to any window of these clips (last: %s)", last.message()));
    if (options.progress) {
      std::lock_guard<std::mutex> lock(progress_mu);
      options.progress("motions", ++done, options.pairs);
    }
  });
  for (int i = 0; i < options.pairs; ++i)
    if (!errors[i].ok()) return absl::Status(errors[i].code(), absl::StrFormat("triplet %d: %s", i, errors[i].message()));
  // Each partner right after its triplet.
  if (std::any_of(partners.begin(), partners.end(), [](const auto& p) { return p.has_value(); })) {
    std::vector<Triplet> all;
    all.reserve(out.size() * 2);
    for (int i = 0; i < options.pairs; ++i) {
      all.push_back(std::move(out[i]));
      if (partners[i]) all.push_back(*std::move(partners[i]));
    }
    out = std::move(all);
  }
  if (options.compute_softdtw) {
    if (absl::Status s = AddSoftDtwTargets(&out, options.softdtw_gamma, options.num_threads, &options.progress); !s.ok())
      return s;
  }
  return out;
}

}  // namespace motionedit::data
