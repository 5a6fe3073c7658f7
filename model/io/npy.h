// NumPy .npy files (format versions 1.0, 2.0 and 3.0), read from and written to
// memory buffers and files.
//
// Reading converts every supported numeric dtype to double: floats (f2, f4, f8),
// signed and unsigned integers (1, 2, 4, 8 bytes), booleans (b1), in little- or
// big-endian byte order. Fortran-ordered arrays are transposed to C (row-major)
// order. Strings ('<U..', '|S..'), object, complex and structured dtypes are
// rejected as unsupported, except through ParseNpyStringScalar.
//
// All functions are pure (or touch only the named file) and thread-safe.
// Returned values are owned by the caller.
#ifndef MOTIONEDIT_MODEL_IO_NPY_H_
#define MOTIONEDIT_MODEL_IO_NPY_H_

#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include "absl/status/status.h"
#include "absl/status/statusor.h"

namespace motionedit::io {

// A numeric array in C (row-major) order. A 0-d array has an empty shape and one
// element. Plain value type.
struct NpyArray {
  std::vector<int64_t> shape;
  std::vector<double> data;  // product(shape) values, row-major
  std::string dtype;         // the dtype as read, e.g. "<f4"; ignored on write

  // Product of the dimensions (1 for a 0-d array).
  int64_t NumElements() const;
  // "(3, 4)"-style text for error messages.
  std::string ShapeString() const;
  // A 0-d array holding `value`.
  static NpyArray Scalar(double value);
};

// Element type used when writing.
enum class NpyDtype { kFloat32, kFloat64 };

// The parsed header of a .npy buffer.
struct NpyHeader {
  int major_version = 1;
  std::string descr;  // e.g. "<f8", "<U6"
  bool fortran_order = false;
  std::vector<int64_t> shape;
  size_t data_offset = 0;  // where the array data starts in the buffer
};

// Parses only the header (magic, version, header dict). `source` names the
// buffer in error messages (a file path or an npz key).
absl::StatusOr<NpyHeader> ParseNpyHeader(std::string_view bytes,
                                         std::string_view source = "npy buffer");

// Parses a whole .npy buffer into doubles. Fails on unsupported dtypes (the
// message names the dtype), truncated data, or a size that disagrees with the
// shape.
absl::StatusOr<NpyArray> ParseNpy(std::string_view bytes,
                                  std::string_view source = "npy buffer");

// Reads a unicode ('<U..', '>U..') or byte-string ('|S..') array with exactly
// one element (0-d or shape (1,)), e.g. AMASS's `gender`, as UTF-8 with the
// trailing NUL padding removed.
absl::StatusOr<std::string> ParseNpyStringScalar(std::string_view bytes,
                                                 std::string_view source = "npy buffer");

// Serialises as a version 1.0 file (2.0 when the header needs it), C order,
// little-endian. Fails when data.size() does not match the shape.
absl::StatusOr<std::string> SerializeNpy(const NpyArray& array,
                                         NpyDtype dtype = NpyDtype::kFloat64);

// File variants; errors name the path.
absl::StatusOr<NpyArray> ReadNpyFile(const std::string& path);
absl::Status WriteNpyFile(const std::string& path, const NpyArray& array,
                          NpyDtype dtype = NpyDtype::kFloat64);

// Reads a whole file into memory; NotFound when it cannot be opened.
absl::StatusOr<std::string> ReadFileBytes(const std::string& path);
// Writes `bytes` to `path` atomically (a temporary file beside it, then rename).
absl::Status WriteFileBytesAtomic(const std::string& path, std::string_view bytes);
// Writes `pieces`, one after another, to `path` atomically: a file built from
// parts held apart is never first joined in memory.
absl::Status WriteFilePiecesAtomic(const std::string& path, const std::vector<std::string_view>& pieces);

// IEEE 754 half precision and bfloat16 bit patterns to float.
float HalfBitsToFloat(uint16_t bits);
float BFloat16BitsToFloat(uint16_t bits);

}  // namespace motionedit::io

#endif  // MOTIONEDIT_MODEL_IO_NPY_H_
