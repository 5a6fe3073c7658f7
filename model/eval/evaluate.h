// The evaluation protocol (docs/evaluation.md): for every test triplet
// (source, instruction, target) each model edits the source with each
// sampling setting, and the generated motions are scored against the targets
// and sources: retrieval (generated-to-target, generated-to-source; within
// shuffled batches of 32 and over the whole set), FID between generated and
// target embeddings, edit success, preservation error and the joint head's
// ROC-AUC; with the reference rows ground truth (generated = target) and
// identity (generated = source).
//
// Evaluate owns the engines it creates and runs on the calling thread.
#ifndef MOTIONEDIT_MODEL_EVAL_EVALUATE_H_
#define MOTIONEDIT_MODEL_EVAL_EVALUATE_H_

#include <functional>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "absl/status/statusor.h"
#include "model/data/dataset.h"
#include "model/engine/engine.h"
#include "model/eval/embedder.h"
#include "model/eval/metrics.h"

namespace motionedit::eval {

struct Sampling {
  std::string sampler = "dpmpp2m";
  int steps = 20;
  double guidance_text = -1;    // < 0: the model's default
  double guidance_motion = -1;  // < 0: the model's default
  std::string Name() const;  // "dpmpp2m-20", or "dpmpp2m-20@2:1" with guidance scales
};
// "ddpm-300,dpmpp2m-20,dpmpp2m-20@2:1" -> settings (SAMPLER-STEPS, optionally
// @TEXT:MOTION guidance scales); errors name the bad item.
absl::StatusOr<std::vector<Sampling>> ParseSamplings(const std::string& list);

struct EvalOptions {
  std::string split = "test";
  int skip = 0;                  // leave out the split's first `skip` samples (a disjoint slice)
  int limit = 0;                 // > 0: the first `limit` samples of the split (after `skip`)
  std::vector<Sampling> samplings = {Sampling{}};
  int retrieval_batch = 32;
  uint64_t seed = 1;             // sampling seeds (seed * 1000003 + place in the split) and batch shuffles
  int band = 8;                  // alignment band, frames (0.27 s at 30 fps)
  int max_slots = 32;            // edits denoised together
  engine::EngineOptions engine;
  // Non-empty: write every source, target and edit there (motion_dump.h).
  std::string motions_dir;
  // Called after every finished edit: (done, total) over all models and samplings.
  std::function<void(int, int)> progress;
};

struct MetricRow {
  std::string name;       // "ground truth", "identity (source)" or the model's name
  std::string kind;       // "reference" or "model"
  std::string sampling;   // "" for references
  std::string checkpoint; // the model folder
  RetrievalScores g2t_batch, g2s_batch, g2t_all, g2s_all;
  double fid = 0;
  double edit_success = 0;   // %, over the triplets with changed joints
  int edit_success_n = 0;
  double preservation_cm = 0;  // mean aligned error on the unchanged body joints, cm
  int preservation_n = 0;
  std::optional<double> joint_auc;  // with a joint head
  std::map<std::string, double> success_by_family;  // %
  double success_held_out = 0, success_seen = 0;    // % by phrasing kind
  double seconds = 0;  // generation wall time
  // Per triplet of the report's sample_ids (same order): aligned distance to
  // the target on the changed joints and on the kept ones, cm (-1 = none).
  std::vector<double> changed_cm, kept_cm;
};

struct EvalReport {
  std::string dataset, split, embedder;
  int samples = 0;
  EvalOptions options;
  std::vector<MetricRow> rows;
  std::vector<std::string> sample_ids, sample_families, sample_instructions;  // the evaluated triplets
};

// model_dirs: checkpoint folders (nn::LoadCheckpoint). The embedder defaults to
// KinematicDctEmbedder.
absl::StatusOr<EvalReport> Evaluate(const std::vector<std::string>& model_dirs, const std::string& dataset_dir,
                                    const EvalOptions& options, const MotionEmbedder* embedder = nullptr);

std::string ReportToJson(const EvalReport& report);
std::string ReportToMarkdown(const EvalReport& report);

}  // namespace motionedit::eval

#endif  // MOTIONEDIT_MODEL_EVAL_EVALUATE_H_
