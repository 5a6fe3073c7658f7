#include "model/train/word_dropout.h"

#include <random>

#include "absl/strings/str_join.h"
#include "absl/strings/str_split.h"

namespace motionedit::train {

std::vector<std::string> DropWords(const std::vector<std::string>& instructions, double p, uint64_t seed) {
  if (p <= 0) return instructions;
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> uniform(0.0, 1.0);
  std::vector<std::string> out;
  out.reserve(instructions.size());
  for (const std::string& text : instructions) {
    const std::vector<std::string> words = absl::StrSplit(text, ' ', absl::SkipEmpty());
    std::vector<std::string> kept;
    for (const std::string& w : words)
      if (uniform(rng) >= p) kept.push_back(w);
    if (kept.empty() && !words.empty())
      kept.push_back(words[std::uniform_int_distribution<size_t>(0, words.size() - 1)(rng)]);
    out.push_back(absl::StrJoin(kept, " "));
  }
  return out;
}

}  // namespace motionedit::train
