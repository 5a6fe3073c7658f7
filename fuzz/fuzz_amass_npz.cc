// libFuzzer target: AMASS-style motions from .npz archives
// (model/motion/amass_npz.h, MotionFromAmassNpz on io::NpzReader::FromBuffer). A
// motion that is read must be valid (ValidateMotion); it is then encoded as
// features, as the client does with a source.
#include "fuzz/fuzz_util.h"
#include "model/motion/amass_npz.h"
#include "model/motion/features.h"

using namespace motionedit::motion;  // NOLINT
namespace io = motionedit::io;

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  absl::StatusOr<io::NpzReader> npz =
      io::NpzReader::FromBuffer(std::string(motionedit::fuzz::AsText(data, size)), "fuzz.npz");
  if (!npz.ok()) return 0;
  const absl::StatusOr<Motion> motion = MotionFromAmassNpz(*npz);
  if (!motion.ok()) return 0;
  FUZZ_CHECK(ValidateMotion(*motion).ok());
  (void)EncodeFeatures(*motion, Skeleton::Default());
  return 0;
}
