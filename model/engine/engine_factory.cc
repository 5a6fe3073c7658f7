#include "model/engine/engine_factory.h"

#include "model/engine/engine.h"
#include "model/nn/checkpoint.h"

namespace motionedit::engine {

absl::StatusOr<std::unique_ptr<EditEngine>> LoadEngine(const std::string& model_dir, const EngineOptions& options) {
  auto checkpoint = nn::LoadCheckpoint(model_dir);
  if (!checkpoint.ok()) return checkpoint.status();
  auto engine = Engine::Create(*std::move(checkpoint), options);
  if (!engine.ok()) return engine.status();
  return std::unique_ptr<EditEngine>(*std::move(engine));
}

}  // namespace motionedit::engine
