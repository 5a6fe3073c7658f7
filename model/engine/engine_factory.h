// The one place that knows the concrete engine: loads a model directory
// (nn/checkpoint.h) and returns it behind the torch-free EditEngine
// interface, so that callers (the server) compile without LibTorch headers.
// Thread-safe (each call loads its own model).
#ifndef MOTIONEDIT_MODEL_ENGINE_ENGINE_FACTORY_H_
#define MOTIONEDIT_MODEL_ENGINE_ENGINE_FACTORY_H_

#include <memory>
#include <string>

#include "absl/status/statusor.h"
#include "model/engine/edit_engine.h"

namespace motionedit::engine {

// NotFound / InvalidArgument naming the file when the model cannot be loaded;
// the engine's own errors (an unknown device, no CUDA) otherwise.
absl::StatusOr<std::unique_ptr<EditEngine>> LoadEngine(const std::string& model_dir, const EngineOptions& options);

}  // namespace motionedit::engine

#endif  // MOTIONEDIT_MODEL_ENGINE_ENGINE_FACTORY_H_
