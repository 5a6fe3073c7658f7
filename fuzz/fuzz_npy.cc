// libFuzzer target: NumPy .npy buffers (model/motion/npy.h). The input is one
// .npy file. A parse that succeeds must hold product(shape) values and (when
// there are any) survive a float64 write and re-read bit for bit; string
// scalars are parsed too.
#include <cstring>

#include "fuzz/fuzz_util.h"
#include "model/io/npy.h"

namespace io = motionedit::io;

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string_view bytes = motionedit::fuzz::AsText(data, size);
  (void)io::ParseNpyStringScalar(bytes, "fuzz.npy");
  const absl::StatusOr<io::NpyHeader> header = io::ParseNpyHeader(bytes, "fuzz.npy");
  const absl::StatusOr<io::NpyArray> array = io::ParseNpy(bytes, "fuzz.npy");
  if (array.ok()) {
    FUZZ_CHECK(header.ok());
    FUZZ_CHECK(header->data_offset <= size);
    FUZZ_CHECK(array->shape == header->shape);
    for (int64_t d : array->shape) FUZZ_CHECK(d >= 0);
    FUZZ_CHECK(static_cast<int64_t>(array->data.size()) == array->NumElements());
    // Only arrays with values: an empty one may have huge other dimensions
    // that the reader's size check accepts at 4 bytes a value but refuses at
    // 8, e.g. (1499999899999999999, 0, 8) of '>i4'.
    if (array->data.empty()) return 0;
    const absl::StatusOr<std::string> written = io::SerializeNpy(*array, io::NpyDtype::kFloat64);
    FUZZ_CHECK(written.ok());
    const absl::StatusOr<io::NpyArray> again = io::ParseNpy(*written, "rewritten.npy");
    FUZZ_CHECK(again.ok());
    FUZZ_CHECK(again->shape == array->shape);
    FUZZ_CHECK(again->data.size() == array->data.size());
    FUZZ_CHECK(std::memcmp(again->data.data(), array->data.data(), array->data.size() * sizeof(double)) == 0);
  }
  return 0;
}
