// The inference engine: the narrow API the server drives, and the heart of
// performance. A request becomes a *slot* — its conditions encoded once (the
// m and tm branches; the unconditional u branch is one cached null condition),
// its noisy state x_t, its own timestep, sampler state and random generator.
// Step() runs the denoiser over all active slots x the guidance branches each
// needs (slots at different steps share it through per-sample timesteps) —
// on CUDA one batch padded to the longest, the short u rows as their own
// forward; on the CPU cache-sized chunks of rows padded to canonical lengths,
// on a worker thread per core (denoise_plan.h) — then each slot's guided
// sampler update. Slots join
// (Add) and leave (finish, Cancel) between steps: continuous batching.
//
// The EditEngine (edit_engine.h) on a LibTorch model. Ownership and threads:
// one Engine per model, owned by the thread that runs it (the server's engine
// thread); no method is thread-safe (the CPU chunks run on the engine's own
// workers inside Step). Results of a request do not depend on what else is
// batched with it (per-slot generators, masks): exactly on the CPU, whatever
// the chunking and worker count (canonical padding), up to float rounding on
// CUDA.
#ifndef MOTIONEDIT_MODEL_ENGINE_ENGINE_H_
#define MOTIONEDIT_MODEL_ENGINE_ENGINE_H_

#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "absl/status/statusor.h"
#include "model/diffusion/sampler.h"
#include "model/diffusion/schedule.h"
#include "model/engine/edit_engine.h"
#include "model/engine/edit_request.h"
#include "model/engine/worker_pool.h"
#include "model/nn/checkpoint.h"

namespace motionedit::engine {

class Engine final : public EditEngine {
 public:
  // Takes ownership of the loaded checkpoint (model moved to the device).
  static absl::StatusOr<std::unique_ptr<Engine>> Create(nn::Checkpoint checkpoint, const EngineOptions& options);

  // Validates the request (InvalidArgument naming the field) and admits it:
  // encodes its conditions and draws its start noise. Returns the slot id.
  absl::StatusOr<int64_t> Add(const EditRequest& request) override;
  // One batched denoising step of every active slot; finished slots leave.
  std::vector<SlotEvent> Step() override;
  // Removes a slot (client cancel, deadline); false if it is not active.
  bool Cancel(int64_t slot) override;

  int active() const override { return static_cast<int>(slots_.size()); }
  // The options' limits narrowed to the model: max_frames to its max_frames,
  // max_steps to the schedule's timesteps.
  const Limits& limits() const override { return limits_; }
  const ModelDescription& description() const override { return description_; }
  // Denoiser rows run so far (slots × the guidance branches they need, summed
  // over steps): the engine's unit of work.
  int64_t rows_denoised() const { return rows_denoised_; }
  const nn::ModelConfig& config() const { return checkpoint_.config; }
  const EngineOptions& options() const { return options_; }
  torch::Device device() const { return device_; }
  int max_frames() const { return limits_.max_frames; }

  ~Engine();

 private:
  struct Slot;
  Engine(nn::Checkpoint checkpoint, const EngineOptions& options, torch::Device device,
         std::shared_ptr<const diffusion::Schedule> schedule);
  // Add and Step without the exception guard (engine.cc).
  absl::StatusOr<int64_t> AddSlot(const EditRequest& request);
  std::vector<SlotEvent> StepSlots();
  // The denoiser's output rows [len, 207] for rows described by (slot,
  // condition row: -1 = null, 0 = m, 1 = tm, timestep): one big padded batch
  // on CUDA (the u rows as their own forward), planned chunks on the CPU.
  struct Row {
    Slot* slot;
    int cond_row;
    int64_t t;
  };
  std::vector<torch::Tensor> DenoiseRows(const std::vector<Row>& rows);
  std::vector<torch::Tensor> DenoiseBatched(const std::vector<Row>& rows);
  std::vector<torch::Tensor> DenoiseChunked(const std::vector<Row>& rows);
  absl::StatusOr<EditResult> Finish(Slot& slot);
  motion::Features ToFeatures(const torch::Tensor& normalised, double fps) const;
  // The normalised target a diffusion state `x` stands for (x + source with
  // source_residual, else x).
  torch::Tensor ToTarget(const Slot& slot, const torch::Tensor& x) const;

  nn::Checkpoint checkpoint_;
  EngineOptions options_;
  torch::Device device_;
  Limits limits_;
  ModelDescription description_;
  std::shared_ptr<const diffusion::Schedule> schedule_;
  torch::Tensor mean_, std_;  // [207] on device
  torch::Tensor first_mean_, first_std_;  // [3]: frame 0's translation slot (undefined for v1 statistics)
  nn::Condition null_;        // cached unconditional branch (one row)
  // The batched [u | m | tm] condition of the last Step, reused while the set
  // of active slots is unchanged (conditions never change during a request).
  std::vector<int64_t> batch_ids_;
  // The u rows (null condition: one token) and the m + tm rows (full source)
  // run as two forwards so the short u rows are not padded to the source length.
  nn::Condition batch_u_cond_, batch_mt_cond_;
  std::map<int64_t, std::unique_ptr<Slot>> slots_;
  nn::Condition null_padded_;           // null_ with its tokens padded (CPU chunks)
  std::unique_ptr<WorkerPool> workers_;  // CPU chunks' threads (null on CUDA)
  int64_t next_id_ = 1;
  int64_t rows_denoised_ = 0;
};

}  // namespace motionedit::engine

#endif  // MOTIONEDIT_MODEL_ENGINE_ENGINE_H_
