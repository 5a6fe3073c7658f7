// safetensors files (https://github.com/huggingface/safetensors format):
//   8 bytes   little-endian uint64 N, the header length
//   N bytes   JSON header {name: {"dtype", "shape", "data_offsets": [begin, end]},
//             "__metadata__": {string: string}} (optional metadata), padded with spaces
//   rest      tensor data, little-endian, C order; offsets relative to its start
//
// Read dtypes: F64 F32 F16 BF16 I64 I32 I16 I8 U8 BOOL (U16/U32/U64 too). Write
// any of these from raw bytes; typed constructors exist for F32 F64 I64 I32 U8.
// Validation on read: header length beyond the file, bad JSON, unknown dtype,
// negative shape, offsets out of range, not matching shape x dtype size,
// overlapping or leaving holes; each error names the tensor.
#ifndef MOTIONEDIT_MODEL_IO_SAFETENSORS_H_
#define MOTIONEDIT_MODEL_IO_SAFETENSORS_H_

#include <cstdint>
#include <map>
#include <string>
#include <string_view>
#include <vector>

#include "absl/status/status.h"
#include "absl/status/statusor.h"

namespace motionedit::io {

// Size in bytes of one element of a safetensors dtype ("F32" -> 4);
// InvalidArgument for an unknown dtype.
absl::StatusOr<size_t> SafeTensorsDtypeSize(std::string_view dtype);

// One tensor: dtype name, shape and its little-endian bytes. Plain value type.
struct TensorData {
  std::string dtype;
  std::vector<int64_t> shape;
  std::vector<uint8_t> bytes;

  // Product of the dimensions (1 for shape []).
  int64_t NumElements() const;
  // Converted copies of the values. ToFloats/ToDoubles accept every dtype
  // (F16/BF16 widened, integers and BOOL converted); ToInt64s accepts integer
  // and BOOL dtypes only. Fail when bytes.size() disagrees with shape x dtype.
  absl::StatusOr<std::vector<float>> ToFloats() const;
  absl::StatusOr<std::vector<double>> ToDoubles() const;
  absl::StatusOr<std::vector<int64_t>> ToInt64s() const;

  // Typed constructors; `values` must hold product(shape) elements (checked
  // when the tensor is written).
  static TensorData FromFloats(std::vector<int64_t> shape, const std::vector<float>& values);
  static TensorData FromDoubles(std::vector<int64_t> shape, const std::vector<double>& values);
  static TensorData FromInt64s(std::vector<int64_t> shape, const std::vector<int64_t>& values);
  static TensorData FromInt32s(std::vector<int64_t> shape, const std::vector<int32_t>& values);
  static TensorData FromUint8s(std::vector<int64_t> shape, const std::vector<uint8_t>& values);
};

// A parsed safetensors file held in memory. Immutable after Load/Parse: safe
// to read from several threads.
class SafeTensorsFile {
 public:
  // Reads the header, then each tensor straight from the file (memory use is
  // one copy of the data). Errors name the path.
  static absl::StatusOr<SafeTensorsFile> Load(const std::string& path);
  // Parses a whole file held in memory; `source` names it in errors.
  static absl::StatusOr<SafeTensorsFile> Parse(std::string_view bytes,
                                               std::string_view source = "safetensors buffer");

  // Tensor names in sorted order.
  std::vector<std::string> names() const;
  bool Contains(std::string_view name) const;
  // NotFound naming the tensor (and the file) when absent.
  absl::StatusOr<const TensorData*> Get(std::string_view name) const;
  const std::map<std::string, TensorData, std::less<>>& tensors() const { return tensors_; }
  const std::map<std::string, std::string>& metadata() const { return metadata_; }
  const std::string& source() const { return source_; }

 private:
  std::string source_;
  std::map<std::string, TensorData, std::less<>> tensors_;
  std::map<std::string, std::string> metadata_;
};

using TensorMap = std::map<std::string, TensorData, std::less<>>;

// Serialises tensors (in sorted name order, data contiguous) and metadata; the
// header is padded with spaces to a multiple of 8 bytes. Fails on an unknown
// dtype, an empty name, the reserved name "__metadata__", or bytes that do not
// match shape x dtype size (naming the tensor). Thread-safe.
absl::StatusOr<std::string> SerializeSafeTensors(
    const TensorMap& tensors, const std::map<std::string, std::string>& metadata = {});

// Serialises and writes atomically (temporary file beside `path`, then
// rename), tensor by tensor: the file is never held in memory whole.
absl::Status WriteSafeTensors(const std::string& path, const TensorMap& tensors,
                              const std::map<std::string, std::string>& metadata = {});

}  // namespace motionedit::io

#endif  // MOTIONEDIT_MODEL_IO_SAFETENSORS_H_
