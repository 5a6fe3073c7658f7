#include "model/tools/data_command.h"

#include <cstdio>
#include <iostream>
#include <map>
#include <mutex>

#include "absl/flags/flag.h"
#include "absl/strings/str_format.h"
#include "absl/strings/str_split.h"
#include "model/data/dataset.h"
#include "model/data/ground_truth.h"
#include "model/data/ops/posed.h"
#include "model/data/source_distance.h"
#include "model/data/source_maker.h"
#include "model/data/sources.h"
#include "model/data/stats.h"
#include "model/data/synth.h"
#include "model/softdtw/target_mode.h"
#include "model/tools/progress_bar.h"
#include "nlohmann/json.hpp"

ABSL_FLAG(std::string, out, "", "data synth: output dataset directory; data stats: statistics file to write");
ABSL_FLAG(int, pairs, 1000, "data synth: number of triplets to generate");
ABSL_FLAG(uint64_t, seed, 1, "data synth: generator seed");
ABSL_FLAG(double, pose_variety, 0.0,
          "data synth: spread of how bodies carry their poses, 0..1 (arm twist, spine bend, offsets; "
          "docs/dataset.md)");
ABSL_FLAG(double, gait_variety, 0.0,
          "data synth: spread of how walks and jogs are carried, 0..1 (knee and hip swing, the pelvis's surge; "
          "docs/dataset.md)");
ABSL_FLAG(double, variety_share, 1.0,
          "data synth: share of triplets, 0..1, that get the pose and gait variety (the rest are the plain "
          "generator's)");
ABSL_FLAG(std::string, sources, "",
          "data synth: make the triplets from the motions in this folder (.npz, .npy, .bvh, recursively) with the "
          "edit operators instead of the procedural generator (docs/dataset.md)");
ABSL_FLAG(double, generator_share, 0.0,
          "data synth --sources: share of triplets, 0..1, that are the procedural generator's (the rest are "
          "operator edits of the source clips)");
ABSL_FLAG(bool, same_length_tempo, false,
          "data synth --sources: faster/slower edits keep the source's length (more or less of the clip in the same "
          "frames), and the generator's tempo samples are replaced by operator edits");
ABSL_FLAG(bool, loop_tempo, false,
          "data synth --sources --same_length_tempo: a faster edit whose clip ends too soon continues the clip by its "
          "own last cycle instead of drawing another window");
ABSL_FLAG(bool, lower_to_hang, false,
          "data synth --sources: lower_arm brings the arm towards a hang (the elbow straightens 60-95 %) and lowers a "
          "bent arm whose upper arm hangs where it is, instead of raising it first");
ABSL_FLAG(double, min_arm_rise, 0.0,
          "data synth: the least a generator arm edit (raise_arm, lower_arm) moves its wrist, metres (75th "
          "percentile of its height above the pelvis); a draw that moves it less is drawn again. 0 = as drawn");
ABSL_FLAG(bool, shared_squat_depth, false,
          "data synth: generator squat edits (deeper, shallower) start from squats of one depth range, so the "
          "source's depth does not tell the direction (docs/dataset.md)");
ABSL_FLAG(double, side_pairs, 0.0,
          "data synth --sources: share of operator arm edits, 0..1, made for both arms from one source window "
          "(a second triplet '<id>-pair' each), so only the instruction's side word tells them apart");
ABSL_FLAG(double, contrast_pairs, 0.0,
          "data synth --sources: share of operator edits with an opposite (faster/slower, turn left/right, ...), "
          "0..1, made with that opposite edit of the same window too (a second triplet '<id>-contrast' each)");
ABSL_FLAG(double, whole_clips, 0.0,
          "data synth --sources: share of operator triplets, 0..1, whose window is the whole clip (up to 10 s) "
          "instead of a drawn length, so long clips are as common in training as users send them");
ABSL_FLAG(std::string, phrasings, "",
          "data synth: a JSON file of training phrasings to add to the table's, family -> [template], or "
          "several, comma-separated (e.g. assets/data/phrasings_blind_s19.json; docs/dataset.md)");
ABSL_FLAG(int, clips, 1000, "data sources: number of source clips to write");
ABSL_FLAG(double, free_arms, 0.0,
          "data sources: share of clips, 0..1, whose arms (one or both) gesture freely instead of following the "
          "action (docs/dataset.md)");
ABSL_FLAG(double, joint_variety, 0.0,
          "data sources: 0..1, how far every limb joint is carried off the generator's axes (resting offsets, "
          "forearm twist, a slow drift on the arms; docs/dataset.md)");
ABSL_FLAG(double, gamma, 10.0, "Soft-DTW temperature for the targets");
ABSL_FLAG(int, threads, 0, "worker threads (0 = all cores)");
ABSL_FLAG(int, index, 0, "data inspect: sample index");
ABSL_FLAG(bool, json, false, "data inspect: print JSON");
ABSL_FLAG(std::string, mode, "raw", "data inspect: Soft-DTW target mode (raw, divergence, debiased)");
ABSL_FLAG(std::string, split, "", "split: data stats: for the normalisation statistics (default train, all = every split); data distance and eval: the measured one (default test)");
ABSL_FLAG(std::string, stats, "",
          "data distance: the normalisation statistics to measure against (a checkpoint's stats.safetensors)");
ABSL_FLAG(bool, progress, true, "show a progress bar on long work");

namespace motionedit::tools {

const char kDataUsage[] =
    "  data synth --out DIR --pairs N --seed S [--pose_variety V] [--gait_variety V] [--variety_share S] [--min_arm_rise M] [--shared_squat_depth] [--phrasings FILE] [--gamma G] [--threads T]\n"
    "      generate the synthetic edit dataset\n"
    "  data synth --sources DIR --out DIR --pairs N --seed S [--generator_share S [--pose_variety V ...]] [--same_length_tempo [--loop_tempo]] [--lower_to_hang] [--side_pairs S] [--contrast_pairs S] [--whole_clips S]\n"
    "      make edit triplets from any folder of motions with the edit operators\n"
    "  data sources --out DIR --clips N --seed S [--free_arms S] [--joint_variety V] [--threads T]\n"
    "      write varied source clips (layered actions, resting angles, drifting speed, jitter, mirrors)\n"
    "  data inspect DIR --index I [--json] [--mode raw|divergence|debiased]\n"
    "      print one sample: instruction, lengths, features, Soft-DTW targets, masks\n"
    "  data stats DIR [--split train] [--out stats.safetensors]\n"
    "      summarise a dataset; write feature normalisation statistics\n"
    "  data targets DIR [--gamma G]\n"
    "      (re)compute labels and Soft-DTW targets of a dataset (e.g. converted MotionFix)\n"
    "  data distance DIR --stats FILE [--split test|train|all]\n"
    "      how far a split's sources lie from a model's statistics (the source distance's quantiles per joint group)\n";

namespace {

using nlohmann::json;

int Fail(const absl::Status& s) {
  std::fprintf(stderr, "motionedit-train: error: %s\n", std::string(s.message()).c_str());
  return 1;
}
int Usage(const std::string& msg) {
  std::fprintf(stderr, "motionedit-train: error: %s\nusage:\n%s", msg.c_str(), kDataUsage);
  return 2;
}

int Synth() {
  const std::string out = absl::GetFlag(FLAGS_out);
  if (out.empty()) return Usage("data synth needs --out DIR");
  data::SynthOptions opt;
  opt.pairs = absl::GetFlag(FLAGS_pairs);
  opt.seed = absl::GetFlag(FLAGS_seed);
  opt.softdtw_gamma = absl::GetFlag(FLAGS_gamma);
  opt.pose_variety = absl::GetFlag(FLAGS_pose_variety);
  opt.gait_variety = absl::GetFlag(FLAGS_gait_variety);
  opt.variety_share = absl::GetFlag(FLAGS_variety_share);
  opt.min_arm_rise = absl::GetFlag(FLAGS_min_arm_rise);
  opt.shared_squat_depth = absl::GetFlag(FLAGS_shared_squat_depth);
  opt.num_threads = absl::GetFlag(FLAGS_threads);
  data::ExtraPhrasings extra;
  const std::string phrasings = absl::GetFlag(FLAGS_phrasings);
  // One file or several, comma-separated: each family's templates in the files' order.
  for (absl::string_view file : absl::StrSplit(phrasings, ',', absl::SkipEmpty())) {
    std::vector<std::string> dropped;
    auto read = data::ReadExtraPhrasings(std::string(file), &dropped);
    if (!read.ok()) return Fail(read.status());
    for (const std::string& d : dropped) std::fprintf(stderr, "dropped (too near a held-out phrasing) %s\n", d.c_str());
    for (auto& [family, templates] : *read)
      extra[family].insert(extra[family].end(), templates.begin(), templates.end());
    opt.extra_phrasings = &extra;
  }
  std::map<std::string, std::unique_ptr<ProgressBar>> bars;
  const bool show = absl::GetFlag(FLAGS_progress);
  opt.progress = [&](const char* stage, int64_t done, int64_t total) {
    auto& bar = bars[stage];
    if (!bar) bar = std::make_unique<ProgressBar>(stage, show);
    bar->Update(done, total);
    if (done == total) bar->Finish();
  };
  const std::string sources = absl::GetFlag(FLAGS_sources);
  if (sources.empty() && (absl::GetFlag(FLAGS_generator_share) != 0 || absl::GetFlag(FLAGS_same_length_tempo) ||
                          absl::GetFlag(FLAGS_loop_tempo) || absl::GetFlag(FLAGS_lower_to_hang) ||
                          absl::GetFlag(FLAGS_side_pairs) != 0 ||
                          absl::GetFlag(FLAGS_contrast_pairs) != 0 || absl::GetFlag(FLAGS_whole_clips) != 0))
    return Usage(
        "--generator_share, --same_length_tempo, --loop_tempo, --lower_to_hang, --side_pairs, --contrast_pairs and "
        "--whole_clips "
        "apply to triplets from --sources DIR");
  if (!sources.empty()) {
    opt.generator_share = absl::GetFlag(FLAGS_generator_share);
    opt.same_length_tempo = absl::GetFlag(FLAGS_same_length_tempo);
    opt.loop_tempo = absl::GetFlag(FLAGS_loop_tempo);
    opt.lower_to_hang = absl::GetFlag(FLAGS_lower_to_hang);
    opt.side_pairs = absl::GetFlag(FLAGS_side_pairs);
    opt.contrast_pairs = absl::GetFlag(FLAGS_contrast_pairs);
    opt.whole_clips = absl::GetFlag(FLAGS_whole_clips);
    if (opt.loop_tempo && !opt.same_length_tempo)
      return Usage("--loop_tempo continues clips for same-length tempo edits; it needs --same_length_tempo");
    if (opt.generator_share == 0 &&
        (opt.pose_variety != 0 || opt.gait_variety != 0 || opt.variety_share != 1 || opt.shared_squat_depth))
      return Usage("--pose_variety, --gait_variety, --variety_share and --shared_squat_depth shape the procedural "
                   "generator; with --sources they need --generator_share > 0");
  }
  // A value out of range is a usage error, named before a large folder is read.
  if (absl::Status s = data::CheckSynthOptions(opt); !s.ok()) return Usage(std::string(s.message()));
  absl::StatusOr<std::vector<data::Triplet>> triplets;
  data::DatasetMeta meta;
  if (!sources.empty()) {
    auto folder = data::LoadSourceFolder(sources, opt.fps);
    if (!folder.ok()) return Fail(folder.status());
    for (const std::string& why : folder->skipped) std::fprintf(stderr, "skipped %s\n", why.c_str());
    std::printf("%zu clips from %s (%zu files skipped)\n", folder->clips.size(), sources.c_str(),
                folder->skipped.size());
    triplets = data::GenerateSourceTriplets(folder->clips, opt);
    meta.origin = opt.generator_share > 0 ? "sources+synthetic" : "sources";
    meta.labels = "operators";
    meta.generator_share = opt.generator_share;
    meta.same_length_tempo = opt.same_length_tempo;
    meta.loop_tempo = opt.loop_tempo;
    meta.lower_to_hang = opt.lower_to_hang;
    meta.side_pairs = opt.side_pairs;
    meta.contrast_pairs = opt.contrast_pairs;
    meta.whole_clips = opt.whole_clips;
    meta.sources = sources;
  } else {
    triplets = data::GenerateTriplets(opt);
    meta.origin = "synthetic";
    meta.labels = "synthetic";
  }
  if (!triplets.ok()) return Fail(triplets.status());
  meta.seed = opt.seed;
  meta.pose_variety = opt.pose_variety;
  meta.gait_variety = opt.gait_variety;
  meta.variety_share = opt.variety_share;
  meta.min_arm_rise = opt.min_arm_rise;
  meta.shared_squat_depth = opt.shared_squat_depth;
  meta.softdtw_gamma = opt.softdtw_gamma;
  meta.extra_phrasings = phrasings;
  if (absl::Status s = data::WriteDataset(out, *triplets, meta); !s.ok()) return Fail(s);
  std::printf("wrote %zu triplets to %s\n", triplets->size(), out.c_str());
  return 0;
}

json FeaturesJson(const motion::Features& f) {
  json rows = json::array();
  for (int i = 0; i < f.num_frames; ++i) rows.push_back(std::vector<float>(f.Frame(i), f.Frame(i) + motion::kFeatureDims));
  return rows;
}

int Inspect(const std::vector<std::string>& args) {
  if (args.size() != 2) return Usage("data inspect needs one dataset directory");
  auto ds = data::Dataset::Load(args[1]);
  if (!ds.ok()) return Fail(ds.status());
  const int index = absl::GetFlag(FLAGS_index);
  if (index < 0 || static_cast<size_t>(index) >= ds->size())
    return Fail(absl::OutOfRangeError(absl::StrFormat("--index %d is out of range: the dataset has %d samples", index, ds->size())));
  auto mode = softdtw::ParseTargetMode(absl::GetFlag(FLAGS_mode));
  if (!mode.ok()) return Fail(mode.status());
  const data::Triplet t = ds->Get(index);
  const auto& sd = *mode == softdtw::TargetMode::kRaw ? t.sdtw_raw
                 : *mode == softdtw::TargetMode::kDivergence ? t.sdtw_divergence : t.sdtw_debiased;
  json j = {{"index", index}, {"id", t.info.id}, {"split", t.info.split}, {"instruction", t.info.instruction},
            {"family", t.info.family}, {"action", t.info.action}, {"held_out_phrasing", t.info.held_out_phrasing},
            {"fps", ds->meta().fps}, {"source_frames", t.source.num_frames}, {"target_frames", t.target.num_frames}};
  if (t.has_softdtw)
    j["softdtw"] = {{"gamma", ds->meta().softdtw_gamma}, {"mode", softdtw::TargetModeName(*mode)},
                    {"channels", "feature dims [15:141]"}, {"values", std::vector<double>(sd.begin(), sd.end())}};
  if (t.has_labels) {
    std::vector<std::string> joints;
    for (int k = 0; k < motion::kNumJoints; ++k)
      if (t.changed_joints[k]) joints.push_back(k == 0 ? "root" : motion::kJointNames[k]);
    j["ground_truth"] = {{"changed_joints", joints},
                         {"changed_joint_mask", std::vector<int>(t.changed_joints.begin(), t.changed_joints.end())},
                         {"source_frame_changed", std::vector<int>(t.source_frame_changed.begin(), t.source_frame_changed.end())},
                         {"target_frame_changed", std::vector<int>(t.target_frame_changed.begin(), t.target_frame_changed.end())},
                         {"frame_similarity", std::vector<int>(t.frame_similarity.begin(), t.frame_similarity.end())},
                         {"similarity_classes", {"kept", "partial", "changed"}}};
  }
  if (absl::GetFlag(FLAGS_json)) {
    j["source_features"] = FeaturesJson(t.source);
    j["target_features"] = FeaturesJson(t.target);
    std::cout << j.dump() << "\n";
    return 0;
  }
  std::printf("sample %d (%s, %s split)\n  instruction: %s\n  family: %s   action: %s%s\n",
              index, t.info.id.c_str(), t.info.split.c_str(), t.info.instruction.c_str(), t.info.family.c_str(),
              t.info.action.c_str(), t.info.held_out_phrasing ? "   (held-out phrasing)" : "");
  std::printf("  frames: source %d, target %d at %.0f fps\n", t.source.num_frames, t.target.num_frames, ds->meta().fps);
  if (t.has_labels) {
    std::string names;
    for (const auto& n : j["ground_truth"]["changed_joints"]) names += " " + n.get<std::string>();
    int changed = 0;
    for (auto v : t.source_frame_changed) changed += v;
    std::printf("  changed joints:%s\n  changed source frames: %d of %d\n", names.empty() ? " none" : names.c_str(),
                changed, t.source.num_frames);
  }
  if (t.has_softdtw) {
    double lo = sd[0], hi = sd[0];
    for (double v : sd) lo = std::min(lo, v), hi = std::max(hi, v);
    std::printf("  soft-dtw (%s, gamma %g): min %.3f max %.3f over 126 channels\n",
                std::string(softdtw::TargetModeName(*mode)).c_str(), ds->meta().softdtw_gamma, lo, hi);
  }
  return 0;
}

int Stats(const std::vector<std::string>& args) {
  if (args.size() != 2) return Usage("data stats needs one dataset directory");
  auto ds = data::Dataset::Load(args[1]);
  if (!ds.ok()) return Fail(ds.status());
  std::map<std::string, int> splits, families, actions;
  int64_t src_frames = 0, tgt_frames = 0, held_out = 0;
  for (const auto& s : ds->samples()) {
    ++splits[s.split];
    ++families[s.family.empty() ? "(unknown)" : s.family];
    ++actions[s.action.empty() ? "(unknown)" : s.action];
    src_frames += s.source_frames;
    tgt_frames += s.target_frames;
    held_out += s.held_out_phrasing;
  }
  std::printf("%s: %zu triplets (origin %s, %.0f fps)\n", args[1].c_str(), ds->size(), ds->meta().origin.c_str(), ds->meta().fps);
  std::printf("splits:");
  for (const auto& [k, v] : splits) std::printf(" %s %d", k.c_str(), v);
  std::printf("\nframes: source %lld (mean %.1f), target %lld (mean %.1f); held-out phrasings %lld\n",
              static_cast<long long>(src_frames), double(src_frames) / std::max<size_t>(1, ds->size()),
              static_cast<long long>(tgt_frames), double(tgt_frames) / std::max<size_t>(1, ds->size()),
              static_cast<long long>(held_out));
  std::printf("families:");
  for (const auto& [k, v] : families) std::printf(" %s %d", k.c_str(), v);
  std::printf("\nactions:");
  for (const auto& [k, v] : actions) std::printf(" %s %d", k.c_str(), v);
  std::printf("\nlabels: %s   soft-dtw targets: %s\n", ds->has_labels() ? "yes" : "no", ds->has_softdtw() ? "yes" : "no");
  auto st = data::ComputeFeatureStats(*ds, absl::GetFlag(FLAGS_split).empty() ? "train" : absl::GetFlag(FLAGS_split) == "all" ? "" : absl::GetFlag(FLAGS_split));
  if (!st.ok()) return Fail(st.status());
  int constant = 0, floored = 0;
  for (int d = 0; d < motion::kFeatureDims; ++d) {
    constant += st->raw_std[d] < data::kConstantStd;
    floored += st->raw_std[d] >= data::kConstantStd && st->raw_std[d] < data::kMinStd;
  }
  std::printf("feature statistics over %lld frames: %d constant dims (passed through), %d floored at std %.2g\n",
              static_cast<long long>(st->frames), constant, floored, data::kMinStd);
  const std::string out = absl::GetFlag(FLAGS_out);
  if (!out.empty()) {
    if (absl::Status s = data::WriteFeatureStats(out, *st); !s.ok()) return Fail(s);
    std::printf("wrote %s\n", out.c_str());
  }
  return 0;
}

// How far a split's sources lie from the statistics (the server's source
// distance): the distribution the warning threshold is set on.
int Distance(const std::vector<std::string>& args) {
  if (args.size() != 2) return Usage("data distance needs one dataset directory");
  const std::string stats_path = absl::GetFlag(FLAGS_stats);
  if (stats_path.empty()) return Usage("data distance needs --stats FILE (a checkpoint's stats.safetensors)");
  auto stats = data::ReadFeatureStats(stats_path);
  if (!stats.ok()) return Fail(stats.status());
  auto ds = data::Dataset::Load(args[1]);
  if (!ds.ok()) return Fail(ds.status());
  const std::string split = absl::GetFlag(FLAGS_split).empty() ? "test" : absl::GetFlag(FLAGS_split);
  std::array<std::vector<double>, data::kNumJointGroups> groups;
  std::vector<double> worst;
  std::map<std::string, int> worst_group;
  int above = 0;
  for (size_t i = 0; i < ds->size(); ++i) {
    if (split != "all" && ds->samples()[i].split != split) continue;
    const data::SourceDistance d = data::ComputeSourceDistance(*stats, ds->Get(i).source);
    for (int g = 0; g < data::kNumJointGroups; ++g) groups[g].push_back(d.group[g]);
    worst.push_back(d.group[d.worst()]);
    ++worst_group[data::JointGroupNames()[d.worst()]];
    above += worst.back() > data::kSourceDistanceWarn;
  }
  if (worst.empty()) return Fail(absl::NotFoundError(absl::StrFormat("%s has no '%s' samples", args[1], split)));
  std::printf("%s, %s split: %zu sources against %s\n", args[1].c_str(), split.c_str(), worst.size(), stats_path.c_str());
  std::printf("%-10s %7s %7s %7s %7s\n", "group", "p50", "p90", "p99", "max");
  auto row = [](const char* name, const std::vector<double>& v) {
    std::printf("%-10s %7.2f %7.2f %7.2f %7.2f\n", name, data::ops::Quantile(v, 0.5), data::ops::Quantile(v, 0.9),
                data::ops::Quantile(v, 0.99), data::ops::Quantile(v, 1.0));
  };
  for (int g = 0; g < data::kNumJointGroups; ++g) row(data::JointGroupNames()[g], groups[g]);
  row("worst", worst);
  std::printf("worst group:");
  for (const auto& [k, v] : worst_group) std::printf(" %s %d", k.c_str(), v);
  std::printf("\nabove the warning threshold %.1f: %d of %zu\n", data::kSourceDistanceWarn, above, worst.size());
  return 0;
}

int Targets(const std::vector<std::string>& args) {
  if (args.size() != 2) return Usage("data targets needs one dataset directory");
  auto ds = data::Dataset::Load(args[1]);
  if (!ds.ok()) return Fail(ds.status());
  std::vector<data::Triplet> triplets;
  ProgressBar bar("labels", absl::GetFlag(FLAGS_progress));
  for (size_t i = 0; i < ds->size(); ++i) {
    data::Triplet t = ds->Get(i);
    auto labels = data::LabelEdit(t.source, t.target, /*timing=*/false);
    if (!labels.ok()) return Fail(absl::InvalidArgumentError(absl::StrFormat("sample %s: %s", t.info.id, labels.status().message())));
    t.has_labels = true;
    t.changed_joints = labels->changed_joints;
    t.source_frame_changed = labels->source_frame_changed;
    t.target_frame_changed = labels->target_frame_changed;
    t.frame_similarity = labels->frame_similarity;
    triplets.push_back(std::move(t));
    bar.Update(i + 1, ds->size());
  }
  bar.Finish();
  ProgressBar sbar("soft-dtw", absl::GetFlag(FLAGS_progress));
  data::SynthOptions::Progress progress = [&](const char*, int64_t d, int64_t n) { sbar.Update(d, n); };
  if (absl::Status s = data::AddSoftDtwTargets(&triplets, absl::GetFlag(FLAGS_gamma), absl::GetFlag(FLAGS_threads), &progress); !s.ok())
    return Fail(s);
  sbar.Finish();
  data::DatasetMeta meta = ds->meta();
  meta.softdtw_gamma = absl::GetFlag(FLAGS_gamma);
  if (meta.labels != "synthetic") meta.labels = "derived";
  if (absl::Status s = data::WriteDataset(args[1], triplets, meta); !s.ok()) return Fail(s);
  std::printf("labelled %zu triplets in %s\n", triplets.size(), args[1].c_str());
  return 0;
}

}  // namespace

int Sources() {
  const std::string out = absl::GetFlag(FLAGS_out);
  if (out.empty()) return Usage("data sources needs --out DIR");
  data::SynthOptions defaults;
  if (absl::Status s = data::WriteSourceClips(out, absl::GetFlag(FLAGS_seed), absl::GetFlag(FLAGS_clips), defaults.fps,
                                              defaults.max_frames, absl::GetFlag(FLAGS_threads),
                                              {.free_arms = absl::GetFlag(FLAGS_free_arms),
                                               .joint_rest = absl::GetFlag(FLAGS_joint_variety)});
      !s.ok())
    return Fail(s);
  std::printf("wrote %d source clips to %s\n", absl::GetFlag(FLAGS_clips), out.c_str());
  return 0;
}

int RunDataCommand(const std::vector<std::string>& args) {
  if (args.empty()) return Usage("data needs a verb: synth, sources, inspect, stats, targets or distance");
  const std::string& verb = args[0];
  if (verb == "synth") return args.size() == 1 ? Synth() : Usage("data synth takes no positional arguments");
  if (verb == "sources") return args.size() == 1 ? Sources() : Usage("data sources takes no positional arguments");
  if (verb == "inspect") return Inspect(args);
  if (verb == "stats") return Stats(args);
  if (verb == "targets") return Targets(args);
  if (verb == "distance") return Distance(args);
  return Usage("unknown data verb '" + verb + "'");
}

}  // namespace motionedit::tools
