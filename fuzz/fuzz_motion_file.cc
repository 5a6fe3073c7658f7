// libFuzzer target: reading any supported motion file by path
// (model/motion/motion_file.h, LoadMotionFile). The input is written to a
// scratch file whose extension follows its first bytes: "PK" -> .npz (AMASS),
// "\x93NUMPY" -> .npy (N x 207 features, decoded), anything else -> .bvh. A
// motion that is read must be valid (ValidateMotion).
#include "fuzz/fuzz_util.h"
#include "model/motion/motion_file.h"

using namespace motionedit::motion;  // NOLINT

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  static motionedit::fuzz::ScratchFile npz("input.npz"), npy("input.npy"), bvh("input.bvh");
  const std::string_view bytes = motionedit::fuzz::AsText(data, size);
  motionedit::fuzz::ScratchFile& file =
      bytes.substr(0, 2) == "PK" ? npz : bytes.substr(0, 6) == "\x93NUMPY" ? npy : bvh;
  ReadOptions options;
  options.default_npz_fps = 30;  // read on past a missing frame rate
  const absl::StatusOr<LoadedMotion> loaded = LoadMotionFile(file.Write(bytes), options);
  if (!loaded.ok()) return 0;
  FUZZ_CHECK(ValidateMotion(loaded->motion).ok());
  return 0;
}
