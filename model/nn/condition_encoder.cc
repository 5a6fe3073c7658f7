#include "model/nn/condition_encoder.h"

namespace motionedit::nn {

std::unique_ptr<ConditionEncoder> MakeConditionEncoder(const ModelConfig& config,
                                                       const ConditionEncoder::Registrar& add) {
  switch (config.architecture) {
    case Architecture::kFusion:
      return MakeFusionCondition(config, add);
    case Architecture::kSimMotionEdit:
      return MakeSimMotionEditCondition(config, add);
    case Architecture::kTmed:
      return MakeTmedCondition(config, add);
  }
  return nullptr;
}

}  // namespace motionedit::nn
