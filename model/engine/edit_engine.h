// The engine seam: the narrow, torch-free interface the server's scheduler
// drives, its options and its per-step events. The one implementation on a
// model is engine::Engine (engine.h, LibTorch), made by LoadEngine
// (engine_factory.h); tests drive the scheduler with a fake of their own.
//
// Ownership and threads: an EditEngine is owned by the one thread that runs
// it (the server's engine thread); no method is thread-safe. limits() and
// description() are fixed at creation: a caller may copy them once and share
// the copies.
#ifndef MOTIONEDIT_MODEL_ENGINE_EDIT_ENGINE_H_
#define MOTIONEDIT_MODEL_ENGINE_EDIT_ENGINE_H_

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "absl/status/statusor.h"
#include "model/engine/edit_request.h"
#include "model/engine/limits.h"

namespace motionedit::engine {

struct EngineOptions {
  std::string device = "cpu";  // "cpu" or "cuda"
  // What requests may ask for; the engine narrows max_frames to its model's
  // and max_steps to its schedule's timesteps (EditEngine::limits()).
  Limits limits;
  // Intra-op threads of LibTorch's own pool (process-wide; the engine always
  // sets it). 0 = automatic: 1 on the CPU, where the BLAS library (OpenBLAS)
  // already runs one thread per core inside every matrix product and a second
  // pool on the same cores contends with it (measured 5x slower at one slot,
  // docs/performance.md); one per core on CUDA (host-side work only).
  int threads = 0;
  // Leave out the guidance branches a slot's scales give weight 0 (u when
  // s_m = 1, m when s_m = s_t); false runs all three for every slot (tests).
  bool skip_unused_branches = true;
  // Re-anchor every edit's root height so that its planted feet stand on the
  // source's floor (motion/floor_contact.h): the feature integrates the
  // height, and a generated clip otherwise drifts up or down. Not where a
  // request locks the root or frames (the lock keeps the source's height).
  bool anchor_to_floor = true;
  // CPU only (docs/engine.md "CPU chunks"): a step's denoiser rows run as
  // chunks of at most `chunk_rows` rows each (0 = as many as keep a chunk's
  // attention scores in the core's cache, denoise_plan.h), on `cpu_workers`
  // threads (0 = one per core), with the BLAS library held to one thread.
  // Results do not depend on either. On CUDA the step stays one big batch.
  int chunk_rows = 0;
  int cpu_workers = 0;
  // false: the CPU too runs a step as one padded batch (the CUDA path; the
  // benchmark's "before" baseline).
  bool cpu_chunks = true;
};

// What one Step produced for one slot.
struct SlotEvent {
  int64_t slot = 0;
  std::string id;
  int step = 0;  // steps done
  int total_steps = 0;
  std::optional<motion::Features> preview;  // x0 estimate (raw features)
  std::optional<EditResult> result;         // set when the slot finished (and left)
  absl::Status error;                       // a failed slot (it left)
};

// The loaded model, as ModelInfo reports it.
struct ModelDescription {
  std::string name;
  std::string architecture;  // fusion | simmotionedit | tmed
  std::string config_json;
  double guidance_text = 1;   // the model's default scales
  double guidance_motion = 1;
};

class EditEngine {
 public:
  virtual ~EditEngine() = default;

  // Validates the request (ValidateRequest under limits(), then what only
  // the model can check) and admits it as a new slot; returns the slot id.
  virtual absl::StatusOr<int64_t> Add(const EditRequest& request) = 0;
  // One batched denoising step of every active slot; finished slots leave.
  virtual std::vector<SlotEvent> Step() = 0;
  // Removes a slot (client cancel, deadline); false if it is not active.
  virtual bool Cancel(int64_t slot) = 0;
  virtual int active() const = 0;

  virtual const Limits& limits() const = 0;
  virtual const ModelDescription& description() const = 0;
};

}  // namespace motionedit::engine

#endif  // MOTIONEDIT_MODEL_ENGINE_EDIT_ENGINE_H_
