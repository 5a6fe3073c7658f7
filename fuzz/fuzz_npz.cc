// libFuzzer target: .npz archives held in memory (model/motion/npz.h,
// io::NpzReader::FromBuffer, libzip underneath). Every listed key is read as raw
// bytes, as a numeric array and as a string scalar.
#include "fuzz/fuzz_util.h"
#include "model/io/npz.h"

namespace io = motionedit::io;

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  absl::StatusOr<io::NpzReader> npz =
      io::NpzReader::FromBuffer(std::string(motionedit::fuzz::AsText(data, size)), "fuzz.npz");
  if (!npz.ok()) return 0;
  for (const std::string& key : npz->keys()) {
    FUZZ_CHECK(npz->Contains(key));  // every listed key can be asked for
    const absl::StatusOr<std::string> raw = npz->ReadBytes(key);
    const absl::StatusOr<io::NpyArray> array = npz->Read(key);
    if (array.ok()) FUZZ_CHECK(raw.ok());
    (void)npz->ReadString(key);
  }
  // A key the archive does not hold is an error, not a crash; the archive
  // may hold this one too (fuzz_util.h).
  if (!npz->Contains(motionedit::fuzz::kAbsentNpzKey))
    FUZZ_CHECK(!npz->ReadBytes(motionedit::fuzz::kAbsentNpzKey).ok());
  return 0;
}
