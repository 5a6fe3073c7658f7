// Word dropout, a training-time augmentation of the instructions
// (docs/training.md, "Word dropout"): each space-separated word is left out
// with probability p, so that the text encoder learns that each content word
// carries the edit, not only a whole memorised phrasing.
//
// A pure function of its inputs (randomness only from `seed`); thread-safe.
#ifndef MOTIONEDIT_MODEL_TRAIN_WORD_DROPOUT_H_
#define MOTIONEDIT_MODEL_TRAIN_WORD_DROPOUT_H_

#include <cstdint>
#include <string>
#include <vector>

namespace motionedit::train {

// Each instruction with every word dropped independently with probability p
// (0 <= p < 1). An instruction of one word, or one whose draw would drop every
// word, keeps one word drawn uniformly, so no instruction becomes empty (the
// text-dropout events of SampleConditionDropout stay the only empty ones).
// The same seed gives the same result; p = 0 returns the input unchanged.
std::vector<std::string> DropWords(const std::vector<std::string>& instructions, double p, uint64_t seed);

}  // namespace motionedit::train

#endif  // MOTIONEDIT_MODEL_TRAIN_WORD_DROPOUT_H_
