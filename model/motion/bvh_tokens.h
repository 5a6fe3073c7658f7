// The BVH text reader shared by the SMPL importer (bvh.h) and the any-rig
// importer (bvh_rig.h): whitespace-separated tokens with their line numbers,
// and typed reads whose errors name the source and the line. A value type
// over a view of the text (the text must outlive it); not thread-safe.
#ifndef MOTIONEDIT_MODEL_MOTION_BVH_TOKENS_H_
#define MOTIONEDIT_MODEL_MOTION_BVH_TOKENS_H_

#include <string_view>
#include <vector>

#include "absl/status/status.h"
#include "model/motion/rotation.h"

namespace motionedit::motion {

// The channels a BVH joint may list.
enum class BvhChannel { kXpos, kYpos, kZpos, kXrot, kYrot, kZrot };

class BvhTokens {
 public:
  BvhTokens(std::string_view text, std::string_view source);

  // InvalidArgument "source:line: what" at the current token.
  absl::Status Error(std::string_view what) const;
  bool AtEnd() const { return pos_ >= tokens_.size(); }
  std::string_view Peek() const { return AtEnd() ? std::string_view() : tokens_[pos_].text; }
  void Skip() { ++pos_; }
  size_t remaining() const { return tokens_.size() - pos_; }
  absl::Status Expect(std::string_view word);
  absl::Status NextNumber(double* out);  // finite numbers only
  absl::Status NextInt(int* out);
  absl::Status NextVec3(Vec3* v);
  // "Xposition" ... "Zrotation"; false for another word.
  static bool ParseChannel(std::string_view word, BvhChannel* out);

 private:
  struct Token {
    std::string_view text;
    int line;
  };
  std::vector<Token> tokens_;
  std::string_view source_;
  size_t pos_ = 0;
};

}  // namespace motionedit::motion

#endif  // MOTIONEDIT_MODEL_MOTION_BVH_TOKENS_H_
