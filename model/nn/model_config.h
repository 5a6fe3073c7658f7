// The model's configuration: architecture (the paper's `fusion`, and the
// baselines `simmotionedit` and `tmed` as configurations of the same code),
// sizes, text encoder, diffusion settings and ablation switches. Stored as JSON
// beside the weights. Plain value type; thread-safe to copy and read.
#ifndef MOTIONEDIT_MODEL_NN_MODEL_CONFIG_H_
#define MOTIONEDIT_MODEL_NN_MODEL_CONFIG_H_

#include <limits>
#include <string>
#include <vector>

#include "absl/status/statusor.h"
#include "absl/strings/string_view.h"
#include "model/diffusion/schedule.h"
#include "model/text/text_encoder.h"

namespace motionedit::nn {

// The condition encoder (condition_encoder.h; one file per architecture).
enum class Architecture {
  kFusion,         // the paper: joint- and time-anchored transformers + cross-axis fusion
  kSimMotionEdit,  // condition transformer + frame similarity
  kTmed,           // text + linear source projection as DiT tokens
};
// "fusion", "simmotionedit" or "tmed"; anything else is InvalidArgument.
absl::StatusOr<Architecture> ParseArchitecture(absl::string_view name);
const char* ArchitectureName(Architecture architecture);

struct ModelConfig {
  std::string name = "fusion-small";
  Architecture architecture = Architecture::kFusion;  // "architecture" in JSON
  int d_model = 128;
  int heads = 4;
  int ff_mult = 4;          // feed-forward width = ff_mult * d_model
  double dropout = 0.1;
  int time_layers = 2;      // time-anchored transformer (fusion)
  int joint_layers = 2;     // joint-anchored transformer (fusion)
  int cond_layers = 2;      // condition transformer (simmotionedit)
  int fusion_layers = 1;    // 1 = one cross-attention (the paper); >1 = the larger
                            // ablation block: alternating self- and cross-attention
  int dit_layers = 4;
  int max_frames = 300;     // longest sequence (joint-anchored projection length)
  // Not in the paper (docs/model.md, "Relative time"): every frame token (the
  // source's and the noised target's) also carries its position relative to
  // its own clip's length, through a zero-initialised projection, so that a
  // target of another length can find the source frame at the same phase.
  // false = only the absolute frame index (the paper's positional encoding).
  bool relative_time = false;
  // Not in the paper (docs/model.md, "Target on the source's time axis"): the
  // noised target's frame-index encoding counts in source frames, frame i of
  // an Nt-frame target at i (Ns - 1) / (Nt - 1), so that a target of another
  // length lines up with the source at the same phase. No parameters; equal
  // lengths and a dropped source are unchanged. false = the target's own
  // frame index (the paper).
  bool target_on_source_time = false;
  // Not in the paper's code, but its setting (docs/model.md, "The source on
  // the target's time axis"): the paper writes source and target as N frames
  // each; when a request's target length differs from the source's, the
  // engine and the trainer retime the source to the target's frame count
  // (motion::RetimeFeatures) before the model sees it, so frame i of both is
  // the same phase. No parameters; equal lengths are unchanged. false = the
  // source at its own length.
  bool retime_source = false;
  // Not in the paper (Table 4's best setting has the text only in the
  // condition tokens): the DiT's separator token also carries the projected
  // text vector, so the text reaches the denoiser even when the source is
  // dropped. true for every model trained before session 16 (their configs
  // lack the key); the paper presets set it false. No measurement of either
  // on this project's data yet (docs/model.md).
  bool separator_text = true;
  // Not in the paper (docs/model.md, "Source residual"): the diffusion
  // variable is the target minus the source in normalised features (the
  // source on the target's time axis, so this needs retime_source), and the
  // engine adds the source back after the last step. A model that predicts
  // no change keeps the source exactly, on any source. Dropping the source
  // from the condition does not change the variable. false = the target
  // itself (the paper).
  bool source_residual = false;
  // Not in the paper (docs/model.md, "Source input"): the denoiser's target
  // tokens also see the source frame they stand on (the source on the
  // target's time axis, so this needs retime_source), through a projection
  // that starts at zero — as an image editor concatenates the source image to
  // its noisy input. An edit that must undo the source frame by frame (hold a
  // swinging arm still) needs the source's per-frame values, which the
  // condition tokens carry only as attention targets. A dropped source gives
  // zeros. false = the paper (the source only in the condition tokens).
  bool source_input = false;
  // Not in the paper (docs/model.md, "Source gate"): the denoiser's x0
  // estimate also gets z ⊙ s, the aligned source s times a coefficient z the
  // network computes per frame and channel from its last hidden state
  // through a projection that starts at zero. With source_residual, z = −1
  // replaces the source on a channel (hold a swinging arm still: the
  // residual is then a pose, not the swing's negative frame by frame). Needs
  // source_input (the aligned source) and x0 prediction. false = the paper.
  bool source_gate = false;
  // The largest coefficient the source gate may take (z is clamped to at
  // most this). Infinity (absent in JSON) = unbounded, as the gate was made;
  // 0 = the gate can only take the source out (hold), never amplify it.
  double source_gate_max = std::numeric_limits<double>::infinity();
  text::TextEncoderConfig text;
  // Diffusion.
  // "epsilon" (the paper) or "x0" (reference code) in JSON.
  diffusion::Prediction prediction = diffusion::Prediction::kEpsilon;
  int timesteps = 300;
  // Auxiliary tasks and ablations.
  bool similarity_head = true;          // frame-wise similarity (3 classes)
  std::string similarity_on = "fusion"; // "fusion" (the paper) or "time" (ablation B.1)
  bool joint_head = true;               // joint-wise Soft-DTW regression (fusion only)
  std::string joint_target = "softdtw"; // "softdtw" or "l2" (ablation: plain distance)
  std::string sdtw_mode = "divergence"; // raw | divergence | debiased
  double lambda_sim = 0.05;
  double lambda_aux = 0.1;
  // Not in the paper: weight of the root-trajectory loss (docs/training.md);
  // 0 = off, the paper's objective.
  double lambda_traj = 0.0;
  // Not in the paper: weight of the text-joints loss (docs/training.md) — a
  // linear head on the pooled text vector alone predicts the edit's changed
  // joints, so the text encoder must say which body part and which side an
  // instruction names. 0 = no head (the paper's model).
  double lambda_text_joints = 0.0;
  // Not in the paper: weight of the text-family loss (docs/training.md) — a
  // linear head on the pooled text vector alone names the edit family
  // (data::AllEditFamilies), so opposite instructions ("faster" / "slower",
  // "deeper" / "shallower") must part in the text. 0 = no head.
  double lambda_text_family = 0.0;
  // Not in the paper: weight of the text-side loss (docs/training.md) — a
  // linear head on the pooled text vector alone names the body side the edit
  // changes alone (data::ChangedSide; rows changing both sides or neither
  // count nothing), so "left" and "right" must part in the text. 0 = no head.
  double lambda_text_side = 0.0;
  // Not in the paper (docs/model.md, "Word attention"): after its
  // self-attention, every DiT block cross-attends to the instruction's word
  // states (the text encoder's per-token outputs, projected to d_model, plus a
  // learned null word); the attention's output projection starts at zero, so
  // a model with it starts as the same function as one without, and a
  // checkpoint without it is a valid init_from. The paper's condition carries one pooled
  // text vector, which does not keep "left" apart from "right". false = off.
  bool word_attention = false;
  // Not in the paper (docs/model.md, "Tempo input"): the denoiser reads the
  // tempo of the pair, log(source frames / target frames) before retiming
  // (0 = same length), through a small MLP added to the timestep embedding.
  // With retime_source the model otherwise cannot tell a source already
  // played at the target's speed (a shorter target: copy it) from one that
  // keeps its length (play more of the clip in it). The MLP's output layer
  // starts at zero, so a checkpoint without it is a valid init_from. Needs
  // retime_source.
  bool tempo_input = false;
  // Not in the paper: weight of the length loss (docs/training.md) — a linear
  // head on the pooled text vector alone regresses log(target frames /
  // source frames), learned on every row but the tempo edits that keep their
  // length. With it, a request with target_frames 0 gets the length the head
  // asks for when that differs from the source's by more than
  // kLengthPolicyMinRatio (engine/length_policy.h). 0 = no head.
  double lambda_length = 0.0;
  // Guidance defaults.
  double guidance_text = 2.0;
  double guidance_motion = 2.0;
};

// Named presets: "paper" (fusion; 4 + 4 encoder layers, 8 DiT layers, D = 512,
// 8 heads, CLIP ViT-B/32 text), "small" (fusion sized for the CPU), "tiny"
// (tests), and "tmed-small" / "simmotionedit-small" baselines at the small size.
absl::StatusOr<ModelConfig> PresetConfig(const std::string& name);
std::vector<std::string> PresetNames();

absl::StatusOr<ModelConfig> ParseModelConfig(const std::string& json_text);
absl::StatusOr<ModelConfig> LoadModelConfig(const std::string& path);
std::string ModelConfigToJson(const ModelConfig& config);
// Checks ranges and combinations (heads divide d_model, known names, ...).
absl::Status ValidateModelConfig(const ModelConfig& config);

}  // namespace motionedit::nn

#endif  // MOTIONEDIT_MODEL_NN_MODEL_CONFIG_H_
