// The sampler registry: every sampler's canonical name, its accepted aliases
// and its default number of steps. The one list that the engine, the server's
// flags and request checks, ModelInfo, the evaluation's --sampling and the
// benches use. No LibTorch: torch-free code may include it. Immutable static
// data; thread-safe.
#ifndef MOTIONEDIT_MODEL_DIFFUSION_SAMPLER_NAMES_H_
#define MOTIONEDIT_MODEL_DIFFUSION_SAMPLER_NAMES_H_

#include <string>
#include <vector>

#include "absl/status/statusor.h"
#include "absl/strings/string_view.h"

namespace motionedit::diffusion {

struct SamplerInfo {
  std::string name;                  // canonical: "ddpm", "ddim", "dpmpp2m"
  std::vector<std::string> aliases;  // also accepted (case-insensitive)
  int default_steps = 0;             // steps when a request asks for 0
};

// In order: ddpm (the paper's sampler), ddim, dpmpp2m.
const std::vector<SamplerInfo>& Samplers();
// The canonical names in registry order.
std::vector<std::string> SamplerNames();
// "ddpm, ddim or dpmpp2m": the names for error messages and help text.
std::string SamplerNameList();
// The canonical name for a name or alias (case-insensitive); an error naming
// the accepted names for anything else.
absl::StatusOr<std::string> CanonicalSamplerName(absl::string_view name);
// The default steps of a sampler (name or alias); 0 for an unknown name.
int DefaultSteps(absl::string_view name);

}  // namespace motionedit::diffusion

#endif  // MOTIONEDIT_MODEL_DIFFUSION_SAMPLER_NAMES_H_
