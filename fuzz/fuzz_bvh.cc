// libFuzzer target: BVH text (model/motion/bvh.h, ParseBvh). A motion that is
// read must be valid (ValidateMotion) and can be written back (FormatBvh);
// the written text is parsed again (its result is not compared: extreme
// values need not survive the 6-decimal text).
#include "fuzz/fuzz_util.h"
#include "model/motion/bvh.h"

using namespace motionedit::motion;  // NOLINT

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const absl::StatusOr<BvhMotion> bvh = ParseBvh(motionedit::fuzz::AsText(data, size), "fuzz.bvh");
  if (!bvh.ok()) return 0;
  FUZZ_CHECK(ValidateMotion(bvh->motion).ok());
  const absl::StatusOr<std::string> text = FormatBvh(bvh->motion, bvh->skeleton);
  FUZZ_CHECK(text.ok());
  (void)ParseBvh(*text, "rewritten.bvh");
  return 0;
}
