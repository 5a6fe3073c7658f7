// The frozen word-vector table of the `learned` text encoder and the rules
// that turn an instruction into its rows (plain C++, no LibTorch).
//
// Table file (safetensors, written once by scripts/fetch_word_vectors; see
// docs/text.md): `vectors` F16 or F32 [V, dim]; `words` U8 [N], the V words
// in row order, UTF-8, each followed by one NUL byte; metadata "format" =
// "motionedit-word-vectors/1" (optional; other keys informative).
//
// Instruction -> words: lower-cased; runs of letters/digits, with an inner
// apostrophe or hyphen kept between two of them, are candidate words, the
// rest separates them. A candidate found in the table is used as is;
// otherwise hyphenated compounds are split; contractions expanded ("n't" ->
// stem + "not", with can't/won't/shan't -> can/will/shall; "'re" -> are,
// "'ve" -> have, "'ll" -> will, "'m" -> am, "'d" -> would; "'s" dropped);
// other apostrophes removed; numbers 0..999 spelled out ("90" -> ninety);
// whatever is still not in the table maps to kUnknownWord (the encoder's
// learned UNK vector).
//
// Ownership: shared (std::shared_ptr<const WordVectorTable>) between the
// encoders that use it; immutable after construction, so every method is
// thread-safe.
#ifndef MOTIONEDIT_MODEL_TEXT_WORD_VECTORS_H_
#define MOTIONEDIT_MODEL_TEXT_WORD_VECTORS_H_

#include <cstdint>
#include <memory>
#include <string>
#include <string_view>
#include <unordered_map>
#include <vector>

#include "absl/status/status.h"
#include "absl/status/statusor.h"

namespace motionedit::text {

inline constexpr int kUnknownWord = -1;
inline constexpr char kWordVectorsFormat[] = "motionedit-word-vectors/1";

// The table's path: $MOTIONEDIT_WORD_VECTORS when set and non-empty, else
// ${XDG_CACHE_HOME:-$HOME/.cache}/motionedit/glove-100d.safetensors (where
// scripts/fetch_word_vectors writes it). The file may not exist.
std::string DefaultWordVectorsPath();

// Candidate words of an instruction (lower-cased, punctuation removed, inner
// apostrophes/hyphens kept), before any table lookup.
std::vector<std::string> SplitInstructionWords(std::string_view text);

// One word of a tokenised instruction: the table's word (or the unresolved
// text) and its row, kUnknownWord when absent.
struct WordToken {
  std::string word;
  int row = kUnknownWord;
};

class WordVectorTable {
 public:
  // Loads a table file; errors name the file and the tensor.
  static absl::StatusOr<std::shared_ptr<const WordVectorTable>> Load(const std::string& path);
  // A table from memory (tests, tools): `vectors` holds words.size() x dim
  // floats, row-major. Words must be unique, non-empty, without NUL.
  static absl::StatusOr<std::shared_ptr<const WordVectorTable>> FromVectors(
      std::vector<std::string> words, std::vector<float> vectors, int dim,
      std::string source = "in-memory word table");

  int size() const { return static_cast<int>(words_.size()); }
  int dim() const { return dim_; }
  // The path it was loaded from (or the FromVectors name).
  const std::string& source() const { return source_; }
  // ContentHash over dim, words and vector bytes ("fnv1a64:..."); identifies
  // the table in a checkpoint's config.
  const std::string& content_hash() const { return content_hash_; }

  // Row of an exact (already normalised) word, or kUnknownWord.
  int Find(std::string_view word) const;
  const std::string& word(int row) const { return words_[row]; }
  // Copies row `row` (dim floats) to `out`; zeros for kUnknownWord.
  void CopyRow(int row, float* out) const;

  // The instruction's words by the rules above, at most max_words (the rest
  // is dropped). InvalidArgument when nothing is left after normalisation.
  absl::StatusOr<std::vector<WordToken>> Tokenize(std::string_view text, int max_words) const;

 private:
  WordVectorTable() = default;
  WordVectorTable(const WordVectorTable&) = delete;  // index_ holds views into words_
  WordVectorTable& operator=(const WordVectorTable&) = delete;
  void Resolve(const std::string& candidate, std::vector<WordToken>* out) const;
  void ResolveNoHyphen(const std::string& part, std::vector<WordToken>* out) const;

  std::string source_;
  std::string content_hash_;
  int dim_ = 0;
  bool f16_ = false;            // storage: half bits or floats
  std::vector<uint16_t> half_;  // size() x dim when f16_
  std::vector<float> floats_;   // size() x dim otherwise
  std::vector<std::string> words_;
  std::unordered_map<std::string_view, int> index_;  // views into words_
};

// Writes a table file in the format above (`dtype` "F16" or "F32"), as
// scripts/convert_word_vectors.js does; for tests and tools.
absl::Status WriteWordVectorTable(const std::string& path, const std::vector<std::string>& words,
                                  const std::vector<float>& vectors, int dim,
                                  const std::string& dtype = "F16");

}  // namespace motionedit::text

#endif  // MOTIONEDIT_MODEL_TEXT_WORD_VECTORS_H_
