// Content hash of frozen inputs that a checkpoint references by path instead
// of storing them (the word-vector table, CLIP's text weights): 64-bit FNV-1a
// over the bytes fed in, printed as "fnv1a64:<16 hex digits>". An identity
// check against a swapped or re-generated file, not a cryptographic hash.
// Value type; not thread-safe (one hasher per thread).
#ifndef MOTIONEDIT_MODEL_TEXT_CONTENT_HASH_H_
#define MOTIONEDIT_MODEL_TEXT_CONTENT_HASH_H_

#include <cstdint>
#include <string>
#include <string_view>

namespace motionedit::text {

class ContentHash {
 public:
  void Update(std::string_view bytes);
  void Update(const void* data, size_t size);
  // Feeds a string followed by a NUL, so that field boundaries count.
  void UpdateField(std::string_view field);
  std::string Hex() const;

 private:
  uint64_t state_ = 14695981039346656037ull;
};

}  // namespace motionedit::text

#endif  // MOTIONEDIT_MODEL_TEXT_CONTENT_HASH_H_
