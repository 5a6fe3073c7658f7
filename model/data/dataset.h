// The edit dataset on disk: DIR/manifest.json (per-sample metadata) plus
// DIR/data.safetensors (features and ground truth), one format for the
// synthetic data and for converted MotionFix. Layout: docs/formats.md,
// "Dataset files".
//
// Dataset is immutable after Load and safe to read from many threads.
#ifndef MOTIONEDIT_MODEL_DATA_DATASET_H_
#define MOTIONEDIT_MODEL_DATA_DATASET_H_

#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "absl/status/statusor.h"
#include "model/motion/features.h"
#include "model/io/safetensors.h"

namespace motionedit::data {

inline constexpr const char* kDatasetFormat = "motionedit-dataset";
inline constexpr int kDatasetVersion = 1;

struct SampleInfo {
  std::string id;
  std::string split;        // "train", "val" or "test"
  std::string instruction;
  std::string family;       // edit family ("" when unknown, e.g. MotionFix)
  std::string action;       // base action ("" when unknown)
  int phrasing = -1;
  bool held_out_phrasing = false;
  int64_t source_start = 0, source_frames = 0;  // rows in source_features
  int64_t target_start = 0, target_frames = 0;  // rows in target_features
};

// One triplet with its ground truth, as produced by the generator or read back.
struct Triplet {
  SampleInfo info;
  motion::Features source, target;
  bool has_labels = false;  // changed joints/frames and similarity present
  std::array<uint8_t, motion::kNumJoints> changed_joints{};
  std::vector<uint8_t> source_frame_changed, target_frame_changed, frame_similarity;
  bool has_softdtw = false;
  std::array<double, motion::kNumRotationChannels> sdtw_raw{}, sdtw_divergence{}, sdtw_debiased{};
  // RetimeSourceToTarget: the source's frames before it was retimed (0: never
  // retimed; the source's own frames count). Not stored in datasets.
  int source_frames_before_retime = 0;
};

struct DatasetMeta {
  std::string origin = "synthetic";  // or "motionfix"
  double fps = 30.0;
  double softdtw_gamma = 10.0;
  uint64_t seed = 0;               // generator seed (synthetic)
  double pose_variety = 0.0;       // generator pose variety (synthetic; SynthOptions)
  double gait_variety = 0.0;       // generator gait variety (synthetic; SynthOptions)
  double variety_share = 1.0;      // share of triplets given the varieties (synthetic; SynthOptions)
  double generator_share = 0.0;    // share of generator triplets mixed into source triplets (sources)
  bool same_length_tempo = false;  // tempo edits keep the source's length (sources)
  bool loop_tempo = false;         // a faster edit continues a clip that ends too soon by its last cycle (sources)
  bool lower_to_hang = false;      // lower_arm straightens the elbow and lowers a bent arm in place (sources)
  double min_arm_rise = 0.0;       // least wrist move of a generator arm edit, m (SynthOptions)
  bool shared_squat_depth = false; // generator squat edits share one source-depth range (SynthOptions)
  double side_pairs = 0.0;         // share of operator arm edits made for both sides (sources; SynthOptions)
  double contrast_pairs = 0.0;     // share of operator edits made with their opposite (sources; SynthOptions)
  double whole_clips = 0.0;        // share of operator triplets on a whole clip's window (sources; SynthOptions)
  std::string sources;             // the source folder (sources)
  std::string extra_phrasings;     // the file of added training phrasings ("" = the table's alone)
  std::string labels = "derived";  // how the labels were made
};

// Writes atomically: into DIR.tmp-<pid>, then renames over DIR.
absl::Status WriteDataset(const std::string& dir, const std::vector<Triplet>& triplets,
                          const DatasetMeta& meta);

class Dataset {
 public:
  static absl::StatusOr<Dataset> Load(const std::string& dir);

  size_t size() const { return samples_.size(); }
  const DatasetMeta& meta() const { return meta_; }
  const SampleInfo& info(size_t i) const { return samples_[i]; }
  const std::vector<SampleInfo>& samples() const { return samples_; }
  // Materialises sample i (copies its rows out of the tensors).
  Triplet Get(size_t i) const;
  bool has_labels() const { return has_labels_; }
  bool has_softdtw() const { return has_softdtw_; }
  // Indices of the samples in a split.
  std::vector<size_t> Split(const std::string& name) const;

 private:
  DatasetMeta meta_;
  std::vector<SampleInfo> samples_;
  std::vector<float> source_, target_;
  std::vector<uint8_t> changed_joints_, source_changed_, target_changed_, similarity_;
  std::vector<double> sdtw_raw_, sdtw_div_, sdtw_deb_;
  bool has_labels_ = false, has_softdtw_ = false;
};

}  // namespace motionedit::data

#endif  // MOTIONEDIT_MODEL_DATA_DATASET_H_
