#include "model/data/dataset.h"


#include <filesystem>
#include <fstream>
#include <sstream>

#include "absl/strings/str_format.h"
#include "model/io/atomic_dir.h"
#include "nlohmann/json.hpp"

namespace motionedit::data {
namespace {

namespace fs = std::filesystem;
using io::TensorData;
using nlohmann::json;
constexpr int kC = motion::kNumRotationChannels;

absl::Status WriteText(const fs::path& path, const std::string& text) {
  std::ofstream out(path, std::ios::binary);
  out << text;
  out.close();
  if (!out) return absl::InternalError(absl::StrFormat("cannot write '%s'", path.string()));
  return absl::OkStatus();
}

template <typename T>
absl::Status Expect(const io::SafeTensorsFile& file, const char* name, int64_t rows, int64_t cols,
                    std::vector<T>* out) {
  auto t = file.Get(name);
  if (!t.ok()) return t.status();
  const auto& shape = (*t)->shape;
  const bool ok = cols == 0 ? (shape.size() == 1 && shape[0] == rows)
                            : (shape.size() == 2 && shape[0] == rows && shape[1] == cols);
  if (!ok)
    return absl::InvalidArgumentError(absl::StrFormat(
        "dataset tensor '%s' has the wrong shape (expected [%d%s])", name, rows,
        cols ? absl::StrFormat(", %d", cols) : ""));
  if constexpr (std::is_same_v<T, float>) {
    auto v = (*t)->ToFloats();
    if (!v.ok()) return v.status();
    *out = std::move(*v);
  } else if constexpr (std::is_same_v<T, double>) {
    auto v = (*t)->ToDoubles();
    if (!v.ok()) return v.status();
    *out = std::move(*v);
  } else {
    auto v = (*t)->ToInt64s();
    if (!v.ok()) return v.status();
    out->assign(v->begin(), v->end());
  }
  return absl::OkStatus();
}

}  // namespace

absl::Status WriteDataset(const std::string& dir, const std::vector<Triplet>& triplets,
                          const DatasetMeta& meta) {
  const bool labels = !triplets.empty() && triplets[0].has_labels;
  const bool sdtw = !triplets.empty() && triplets[0].has_softdtw;
  json samples = json::array();
  std::vector<float> src, tgt;
  std::vector<uint8_t> joints, src_changed, tgt_changed, sim;
  std::vector<double> raw, div, deb;
  // Sized once: a large dataset's features are not copied while they grow.
  size_t src_floats = 0, tgt_floats = 0;
  for (const Triplet& t : triplets) src_floats += t.source.data.size(), tgt_floats += t.target.data.size();
  src.reserve(src_floats);
  tgt.reserve(tgt_floats);
  int64_t src_rows = 0, tgt_rows = 0;
  for (size_t i = 0; i < triplets.size(); ++i) {
    const Triplet& t = triplets[i];
    if (t.has_labels != labels || t.has_softdtw != sdtw)
      return absl::InvalidArgumentError(absl::StrFormat(
          "triplet %d: every triplet must carry the same kinds of labels", i));
    for (const auto* f : {&t.source, &t.target})
      if (absl::Status s = motion::ValidateFeatures(*f); !s.ok())
        return absl::InvalidArgumentError(absl::StrFormat("triplet %d: %s", i, s.message()));
    json s = {{"id", t.info.id}, {"split", t.info.split}, {"instruction", t.info.instruction},
              {"family", t.info.family}, {"action", t.info.action}, {"phrasing", t.info.phrasing},
              {"held_out_phrasing", t.info.held_out_phrasing},
              {"source", {{"start", src_rows}, {"frames", t.source.num_frames}}},
              {"target", {{"start", tgt_rows}, {"frames", t.target.num_frames}}}};
    samples.push_back(s);
    src.insert(src.end(), t.source.data.begin(), t.source.data.end());
    tgt.insert(tgt.end(), t.target.data.begin(), t.target.data.end());
    src_rows += t.source.num_frames;
    tgt_rows += t.target.num_frames;
    if (labels) {
      if (static_cast<int>(t.source_frame_changed.size()) != t.source.num_frames ||
          static_cast<int>(t.frame_similarity.size()) != t.source.num_frames ||
          static_cast<int>(t.target_frame_changed.size()) != t.target.num_frames)
        return absl::InvalidArgumentError(absl::StrFormat("triplet %d: label lengths disagree with frames", i));
      joints.insert(joints.end(), t.changed_joints.begin(), t.changed_joints.end());
      src_changed.insert(src_changed.end(), t.source_frame_changed.begin(), t.source_frame_changed.end());
      tgt_changed.insert(tgt_changed.end(), t.target_frame_changed.begin(), t.target_frame_changed.end());
      sim.insert(sim.end(), t.frame_similarity.begin(), t.frame_similarity.end());
    }
    if (sdtw) {
      raw.insert(raw.end(), t.sdtw_raw.begin(), t.sdtw_raw.end());
      div.insert(div.end(), t.sdtw_divergence.begin(), t.sdtw_divergence.end());
      deb.insert(deb.end(), t.sdtw_debiased.begin(), t.sdtw_debiased.end());
    }
  }
  const int64_t p = static_cast<int64_t>(triplets.size());
  io::TensorMap tensors;
  tensors["source_features"] = TensorData::FromFloats({src_rows, motion::kFeatureDims}, src);
  std::vector<float>().swap(src);  // the tensor holds its own copy
  tensors["target_features"] = TensorData::FromFloats({tgt_rows, motion::kFeatureDims}, tgt);
  std::vector<float>().swap(tgt);
  if (labels) {
    tensors["changed_joints"] = TensorData::FromUint8s({p, motion::kNumJoints}, joints);
    tensors["source_frame_changed"] = TensorData::FromUint8s({src_rows}, src_changed);
    tensors["target_frame_changed"] = TensorData::FromUint8s({tgt_rows}, tgt_changed);
    tensors["frame_similarity"] = TensorData::FromUint8s({src_rows}, sim);
  }
  if (sdtw) {
    tensors["sdtw_raw"] = TensorData::FromDoubles({p, kC}, raw);
    tensors["sdtw_divergence"] = TensorData::FromDoubles({p, kC}, div);
    tensors["sdtw_debiased"] = TensorData::FromDoubles({p, kC}, deb);
  }
  json manifest = {
      {"format", kDatasetFormat}, {"version", kDatasetVersion}, {"origin", meta.origin},
      {"fps", meta.fps}, {"feature_dims", motion::kFeatureDims}, {"seed", meta.seed},
      {"pose_variety", meta.pose_variety}, {"gait_variety", meta.gait_variety},
      {"variety_share", meta.variety_share}, {"generator_share", meta.generator_share},
      {"same_length_tempo", meta.same_length_tempo}, {"loop_tempo", meta.loop_tempo},
      {"lower_to_hang", meta.lower_to_hang},
      {"min_arm_rise", meta.min_arm_rise}, {"shared_squat_depth", meta.shared_squat_depth},
      {"side_pairs", meta.side_pairs}, {"contrast_pairs", meta.contrast_pairs}, {"whole_clips", meta.whole_clips}, {"sources", meta.sources},
      {"extra_phrasings", meta.extra_phrasings},
      {"labels", labels ? json(meta.labels) : json(nullptr)},
      {"similarity_classes", {"kept", "partial", "changed"}},
      {"softdtw", sdtw ? json{{"gamma", meta.softdtw_gamma},
                              {"channels", "local rotations, feature dims [15:141]"},
                              {"modes", {"raw", "divergence", "debiased"}}}
                       : json(nullptr)},
      {"num_samples", p}, {"samples", samples}};

  auto staging = io::CreateStagingDirectory(dir);
  if (!staging.ok()) return staging.status();
  const fs::path tmp(*staging);
  if (absl::Status s = io::WriteSafeTensors((tmp / "data.safetensors").string(), tensors,
                                                {{"format", kDatasetFormat}});
      !s.ok())
    return s;
  if (absl::Status s = WriteText(tmp / "manifest.json", manifest.dump(1)); !s.ok()) return s;
  return io::CommitStagingDirectory(*staging, dir);
}

absl::StatusOr<Dataset> Dataset::Load(const std::string& dir) {
  const fs::path root(dir);
  std::ifstream in(root / "manifest.json", std::ios::binary);
  if (!in) return absl::NotFoundError(absl::StrFormat("'%s' is not a dataset: no manifest.json", dir));
  std::stringstream ss;
  ss << in.rdbuf();
  json m = json::parse(ss.str(), nullptr, false);
  if (m.is_discarded() || !m.is_object())
    return absl::InvalidArgumentError(absl::StrFormat("%s/manifest.json is not valid JSON", dir));
  if (m.value("format", "") != kDatasetFormat)
    return absl::InvalidArgumentError(absl::StrFormat("%s/manifest.json: format is not '%s'", dir, kDatasetFormat));
  if (m.value("version", 0) != kDatasetVersion)
    return absl::InvalidArgumentError(absl::StrFormat("%s: unsupported dataset version %d", dir, m.value("version", 0)));
  Dataset d;
  try {
    d.meta_.origin = m.value("origin", "unknown");
    d.meta_.fps = m.value("fps", 30.0);
    d.meta_.seed = m.value("seed", uint64_t{0});
    d.meta_.pose_variety = m.value("pose_variety", 0.0);
    d.meta_.gait_variety = m.value("gait_variety", 0.0);
    d.meta_.variety_share = m.value("variety_share", 1.0);
    d.meta_.generator_share = m.value("generator_share", 0.0);
    d.meta_.same_length_tempo = m.value("same_length_tempo", false);
    d.meta_.loop_tempo = m.value("loop_tempo", false);
    d.meta_.lower_to_hang = m.value("lower_to_hang", false);
    d.meta_.min_arm_rise = m.value("min_arm_rise", 0.0);
    d.meta_.shared_squat_depth = m.value("shared_squat_depth", false);
    d.meta_.side_pairs = m.value("side_pairs", 0.0);
    d.meta_.contrast_pairs = m.value("contrast_pairs", 0.0);
    d.meta_.whole_clips = m.value("whole_clips", 0.0);
    d.meta_.sources = m.value("sources", std::string());
    d.meta_.extra_phrasings = m.value("extra_phrasings", std::string());
    if (m.contains("labels") && m["labels"].is_string()) d.meta_.labels = m["labels"].get<std::string>();
    if (m.contains("softdtw") && m["softdtw"].is_object()) d.meta_.softdtw_gamma = m["softdtw"].value("gamma", 10.0);
    for (const auto& s : m.at("samples")) {
      SampleInfo info;
      info.id = s.at("id").get<std::string>();
      info.split = s.value("split", "train");
      info.instruction = s.at("instruction").get<std::string>();
      info.family = s.value("family", "");
      info.action = s.value("action", "");
      info.phrasing = s.value("phrasing", -1);
      info.held_out_phrasing = s.value("held_out_phrasing", false);
      info.source_start = s.at("source").at("start").get<int64_t>();
      info.source_frames = s.at("source").at("frames").get<int64_t>();
      info.target_start = s.at("target").at("start").get<int64_t>();
      info.target_frames = s.at("target").at("frames").get<int64_t>();
      d.samples_.push_back(std::move(info));
    }
  } catch (const json::exception& e) {
    return absl::InvalidArgumentError(absl::StrFormat("%s/manifest.json: %s", dir, e.what()));
  }
  auto file = io::SafeTensorsFile::Load((root / "data.safetensors").string());
  if (!file.ok()) return file.status();
  int64_t src_rows = 0, tgt_rows = 0;
  for (const auto& s : d.samples_) {
    if (s.source_frames <= 0 || s.target_frames <= 0 || s.source_start < 0 || s.target_start < 0)
      return absl::InvalidArgumentError(absl::StrFormat("%s: sample '%s' has invalid frame ranges", dir, s.id));
    src_rows = std::max(src_rows, s.source_start + s.source_frames);
    tgt_rows = std::max(tgt_rows, s.target_start + s.target_frames);
  }
  auto src = file->Get("source_features");
  auto tgt = file->Get("target_features");
  if (!src.ok()) return src.status();
  if (!tgt.ok()) return tgt.status();
  if ((*src)->shape.size() != 2 || (*src)->shape[0] < src_rows || (*tgt)->shape.size() != 2 ||
      (*tgt)->shape[0] < tgt_rows)
    return absl::InvalidArgumentError(absl::StrFormat("%s: features are shorter than the manifest's frame ranges", dir));
  const int64_t sr = (*src)->shape[0], tr = (*tgt)->shape[0];
  const int64_t p = static_cast<int64_t>(d.samples_.size());
  if (absl::Status s = Expect(*file, "source_features", sr, motion::kFeatureDims, &d.source_); !s.ok()) return s;
  if (absl::Status s = Expect(*file, "target_features", tr, motion::kFeatureDims, &d.target_); !s.ok()) return s;
  d.has_labels_ = file->Contains("changed_joints");
  if (d.has_labels_) {
    if (auto s = Expect(*file, "changed_joints", p, motion::kNumJoints, &d.changed_joints_); !s.ok()) return s;
    if (auto s = Expect(*file, "source_frame_changed", sr, 0, &d.source_changed_); !s.ok()) return s;
    if (auto s = Expect(*file, "target_frame_changed", tr, 0, &d.target_changed_); !s.ok()) return s;
    if (auto s = Expect(*file, "frame_similarity", sr, 0, &d.similarity_); !s.ok()) return s;
  }
  d.has_softdtw_ = file->Contains("sdtw_raw");
  if (d.has_softdtw_) {
    if (auto s = Expect(*file, "sdtw_raw", p, kC, &d.sdtw_raw_); !s.ok()) return s;
    if (auto s = Expect(*file, "sdtw_divergence", p, kC, &d.sdtw_div_); !s.ok()) return s;
    if (auto s = Expect(*file, "sdtw_debiased", p, kC, &d.sdtw_deb_); !s.ok()) return s;
  }
  return d;
}

Triplet Dataset::Get(size_t i) const {
  const SampleInfo& s = samples_[i];
  Triplet t;
  t.info = s;
  auto rows = [&](const std::vector<float>& all, int64_t start, int64_t frames, motion::Features* f) {
    f->fps = meta_.fps;
    f->num_frames = static_cast<int>(frames);
    f->data.assign(all.begin() + start * motion::kFeatureDims,
                   all.begin() + (start + frames) * motion::kFeatureDims);
  };
  rows(source_, s.source_start, s.source_frames, &t.source);
  rows(target_, s.target_start, s.target_frames, &t.target);
  t.has_labels = has_labels_;
  if (has_labels_) {
    std::copy_n(changed_joints_.begin() + i * motion::kNumJoints, motion::kNumJoints, t.changed_joints.begin());
    t.source_frame_changed.assign(source_changed_.begin() + s.source_start,
                                  source_changed_.begin() + s.source_start + s.source_frames);
    t.frame_similarity.assign(similarity_.begin() + s.source_start,
                              similarity_.begin() + s.source_start + s.source_frames);
    t.target_frame_changed.assign(target_changed_.begin() + s.target_start,
                                  target_changed_.begin() + s.target_start + s.target_frames);
  }
  t.has_softdtw = has_softdtw_;
  if (has_softdtw_) {
    std::copy_n(sdtw_raw_.begin() + i * kC, kC, t.sdtw_raw.begin());
    std::copy_n(sdtw_div_.begin() + i * kC, kC, t.sdtw_divergence.begin());
    std::copy_n(sdtw_deb_.begin() + i * kC, kC, t.sdtw_debiased.begin());
  }
  return t;
}

std::vector<size_t> Dataset::Split(const std::string& name) const {
  std::vector<size_t> out;
  for (size_t i = 0; i < samples_.size(); ++i)
    if (samples_[i].split == name) out.push_back(i);
  return out;
}

}  // namespace motionedit::data
