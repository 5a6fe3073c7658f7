// libFuzzer target: BVH text. ParseBvh (our skeleton, model/motion/bvh.h): a
// motion that is read must be valid (ValidateMotion) and can be written back
// (FormatBvh); the written text is parsed again (its result is not compared:
// extreme values need not survive the 6-decimal text). ParseBvhRig and the
// any-rig retargeting (retarget.h): a recognised rig either fails with a status
// or gives a valid motion.
#include "fuzz/fuzz_util.h"
#include "model/motion/bvh.h"
#include "model/motion/bvh_rig.h"
#include "model/motion/retarget.h"

using namespace motionedit::motion;  // NOLINT

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string_view text = motionedit::fuzz::AsText(data, size);
  const absl::StatusOr<BvhRig> rig = ParseBvhRig(text, "fuzz.bvh");
  if (rig.ok()) {
    const absl::StatusOr<JointMap> map = DetectJointMap(*rig);
    if (map.ok()) {
      const absl::StatusOr<Motion> m = RetargetBvhRig(*rig, *map, Skeleton::Default());
      if (m.ok()) FUZZ_CHECK(ValidateMotion(*m).ok());
    }
  }
  const absl::StatusOr<BvhMotion> bvh = ParseBvh(text, "fuzz.bvh");
  if (!bvh.ok()) return 0;
  FUZZ_CHECK(ValidateMotion(bvh->motion).ok());
  const absl::StatusOr<std::string> written = FormatBvh(bvh->motion, bvh->skeleton);
  FUZZ_CHECK(written.ok());
  (void)ParseBvh(*written, "rewritten.bvh");
  return 0;
}
