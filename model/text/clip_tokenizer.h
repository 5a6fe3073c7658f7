// CLIP's byte-level BPE tokenizer, from a Hugging Face CLIP directory's
// vocab.json (token -> id) and merges.txt (optional "#version" first line,
// then one "left right" merge per line in rank order). Rules (docs/text.md):
// whitespace collapsed and trimmed, lower-cased; split like CLIP's regex into
// contractions ('s 't 're 've 'm 'll 'd), letter runs, single digits and runs
// of other non-space characters; each piece's UTF-8 bytes mapped through
// CLIP's bytes_to_unicode table, "</w>" added to its last symbol, merged by
// rank; then <|startoftext|> ... <|endoftext|>, truncated to max_tokens with
// the end token kept, padded with id 0. Special-token strings inside the text
// are ordinary text (an instruction cannot inject an end token).
//
// Value type, immutable after Load: every method is const and thread-safe.
#ifndef MOTIONEDIT_MODEL_TEXT_CLIP_TOKENIZER_H_
#define MOTIONEDIT_MODEL_TEXT_CLIP_TOKENIZER_H_

#include <string>
#include <string_view>
#include <unordered_map>
#include <vector>

#include "absl/status/statusor.h"

namespace motionedit::text {

inline constexpr int kClipContextLength = 77;
inline constexpr char kClipBos[] = "<|startoftext|>";
inline constexpr char kClipEos[] = "<|endoftext|>";

// One tokenised text: max_tokens ids (bos, BPE tokens, eos, then 0 padding)
// and the position of the eos token.
struct ClipTokens {
  std::vector<int> ids;
  int eot_index = 0;
};

// CLIP's bytes_to_unicode(): the printable byte b -> U+00b, others -> U+0100 + k.
// Returned as UTF-8.
std::string ClipByteToUnicode(unsigned char byte);

class ClipTokenizer {
 public:
  // Reads both files; errors name the file (and line for merges.txt / the
  // JSON position for vocab.json).
  static absl::StatusOr<ClipTokenizer> Load(const std::string& vocab_json_path,
                                            const std::string& merges_txt_path,
                                            int max_tokens = kClipContextLength);
  // Same from the files' contents; the names are used in errors.
  static absl::StatusOr<ClipTokenizer> FromStrings(std::string_view vocab_json,
                                                   std::string_view merges_txt, int max_tokens,
                                                   const std::string& vocab_name = "vocab.json",
                                                   const std::string& merges_name = "merges.txt");

  // CLIP's pre-tokenisation (normalised text split into pieces, before BPE).
  static std::vector<std::string> PreTokenize(std::string_view text);
  // BPE symbols of one pre-token (as in vocab.json, last one ending "</w>").
  std::vector<std::string> Bpe(std::string_view piece) const;
  // BPE token ids of a text, without bos/eos and without truncation.
  // InvalidArgument if a symbol is missing from the vocabulary (cannot happen
  // with a complete CLIP vocabulary).
  absl::StatusOr<std::vector<int>> EncodeWords(std::string_view text) const;
  // bos + tokens + eos, truncated and padded to max_tokens.
  absl::StatusOr<ClipTokens> Encode(std::string_view text) const;

  int bos_id() const { return bos_id_; }
  int eos_id() const { return eos_id_; }
  int max_tokens() const { return max_tokens_; }
  // 1 + the largest id in vocab.json (the embedding must have this many rows).
  int vocab_size() const { return vocab_size_; }
  int num_merges() const { return static_cast<int>(ranks_.size()); }

 private:
  std::unordered_map<std::string, int> vocab_;
  std::unordered_map<std::string, int> ranks_;  // "left right" -> rank
  int bos_id_ = 0;
  int eos_id_ = 0;
  int max_tokens_ = kClipContextLength;
  int vocab_size_ = 0;
};

}  // namespace motionedit::text

#endif  // MOTIONEDIT_MODEL_TEXT_CLIP_TOKENIZER_H_
