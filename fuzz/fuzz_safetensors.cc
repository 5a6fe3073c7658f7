// libFuzzer target: safetensors files (model/motion/safetensors.h). The input
// is parsed from memory (io::SafeTensorsFile::Parse) and loaded from a scratch file
// (io::SafeTensorsFile::Load, which reads tensors straight from the file): both
// must agree. Every tensor of a parsed file converts (ToDoubles, ToFloats,
// ToInt64s for integer dtypes) and the file survives a write and re-parse.
#include "fuzz/fuzz_util.h"
#include "model/io/safetensors.h"

namespace io = motionedit::io;

namespace {

bool SameTensors(const io::TensorMap& a, const io::TensorMap& b) {
  if (a.size() != b.size()) return false;
  for (auto i = a.begin(), j = b.begin(); i != a.end(); ++i, ++j)
    if (i->first != j->first || i->second.dtype != j->second.dtype || i->second.shape != j->second.shape ||
        i->second.bytes != j->second.bytes)
      return false;
  return true;
}

bool IsFloatDtype(const std::string& d) { return d == "F64" || d == "F32" || d == "F16" || d == "BF16"; }

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  static motionedit::fuzz::ScratchFile scratch("input.safetensors");
  const std::string_view bytes = motionedit::fuzz::AsText(data, size);
  const absl::StatusOr<io::SafeTensorsFile> parsed = io::SafeTensorsFile::Parse(bytes, "fuzz.safetensors");
  const absl::StatusOr<io::SafeTensorsFile> loaded = io::SafeTensorsFile::Load(scratch.Write(bytes));
  FUZZ_CHECK(parsed.ok() == loaded.ok());
  if (!parsed.ok()) return 0;
  FUZZ_CHECK(SameTensors(parsed->tensors(), loaded->tensors()));
  FUZZ_CHECK(parsed->metadata() == loaded->metadata());

  bool writable = true;
  for (const auto& [name, t] : parsed->tensors()) {
    FUZZ_CHECK(parsed->Contains(name) && parsed->Get(name).ok());
    const absl::StatusOr<size_t> item = io::SafeTensorsDtypeSize(t.dtype);
    FUZZ_CHECK(item.ok());
    const size_t values = t.bytes.size() / *item;
    const absl::StatusOr<std::vector<double>> d = t.ToDoubles();
    FUZZ_CHECK(d.ok() && d->size() == values);
    const absl::StatusOr<std::vector<float>> f = t.ToFloats();
    FUZZ_CHECK(f.ok() && f->size() == values);
    const absl::StatusOr<std::vector<int64_t>> i = t.ToInt64s();
    FUZZ_CHECK(i.ok() == !IsFloatDtype(t.dtype));
    if (i.ok()) FUZZ_CHECK(i->size() == values);
    FUZZ_CHECK(t.NumElements() == static_cast<int64_t>(values));
    if (name.empty()) writable = false;  // io::SerializeSafeTensors refuses empty names
  }
  if (writable) {
    const absl::StatusOr<std::string> written = io::SerializeSafeTensors(parsed->tensors(), parsed->metadata());
    FUZZ_CHECK(written.ok());
    const absl::StatusOr<io::SafeTensorsFile> again = io::SafeTensorsFile::Parse(*written, "rewritten.safetensors");
    FUZZ_CHECK(again.ok());
    FUZZ_CHECK(SameTensors(again->tensors(), parsed->tensors()));
    FUZZ_CHECK(again->metadata() == parsed->metadata());
  }
  return 0;
}
