#include "model/diffusion/sampler_names.h"

#include "absl/strings/ascii.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_join.h"

namespace motionedit::diffusion {

const std::vector<SamplerInfo>& Samplers() {
  static const auto* kSamplers = new std::vector<SamplerInfo>{
      {"ddpm", {}, 300},
      {"ddim", {}, 50},
      {"dpmpp2m", {"dpm++2m", "dpmpp_2m", "dpm-solver++"}, 20},
  };
  return *kSamplers;
}

std::vector<std::string> SamplerNames() {
  std::vector<std::string> names;
  for (const SamplerInfo& s : Samplers()) names.push_back(s.name);
  return names;
}

std::string SamplerNameList() {
  const std::vector<std::string> names = SamplerNames();
  if (names.size() < 2) return absl::StrJoin(names, "");
  return absl::StrCat(absl::StrJoin(names.begin(), names.end() - 1, ", "), " or ", names.back());
}

namespace {

// The entry a name or alias (any case) names; null when none does.
const SamplerInfo* Find(absl::string_view name) {
  const std::string lower = absl::AsciiStrToLower(name);
  for (const SamplerInfo& s : Samplers()) {
    if (lower == s.name) return &s;
    for (const std::string& a : s.aliases)
      if (lower == a) return &s;
  }
  return nullptr;
}

}  // namespace

absl::StatusOr<std::string> CanonicalSamplerName(absl::string_view name) {
  if (const SamplerInfo* s = Find(name)) return s->name;
  return absl::InvalidArgumentError(absl::StrCat("unknown sampler '", name, "' (expected ", SamplerNameList(), ")"));
}

int DefaultSteps(absl::string_view name) {
  const SamplerInfo* s = Find(name);
  return s ? s->default_steps : 0;
}

}  // namespace motionedit::diffusion
