// NumPy .npz archives (a zip of .npy members, stored or deflated, as written by
// np.savez / np.savez_compressed), read and written with libzip.
//
// Reading is lazy: opening reads only the zip directory, and a member is
// decompressed and parsed when it is requested, so members of unsupported
// dtypes (AMASS's `gender` as '<U6', say) are harmless unless asked for.
#ifndef MOTIONEDIT_MODEL_IO_NPZ_H_
#define MOTIONEDIT_MODEL_IO_NPZ_H_

#include <memory>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "model/io/npy.h"

namespace motionedit::io {

// An open .npz archive. Movable, not copyable; owns the underlying zip handle
// (and, for FromBuffer, the bytes). All methods are thread-safe: reads are
// serialised by an internal mutex.
class NpzReader {
 public:
  // Opens a file; fails (naming the path) when it is missing or not a zip.
  static absl::StatusOr<NpzReader> Open(const std::string& path);
  // Opens an archive held in memory; `source` names it in error messages.
  static absl::StatusOr<NpzReader> FromBuffer(std::string bytes,
                                              std::string source = "npz buffer");

  NpzReader(NpzReader&&) noexcept;
  NpzReader& operator=(NpzReader&&) noexcept;
  ~NpzReader();

  // The path (or source name) the archive was opened from.
  const std::string& source() const;
  // Member names with the ".npy" suffix removed, in archive order.
  const std::vector<std::string>& keys() const;
  bool Contains(std::string_view key) const;

  // Raw bytes of the member `key` (".npy" suffix optional). NotFound listing
  // the available keys when absent.
  absl::StatusOr<std::string> ReadBytes(std::string_view key) const;
  // The member parsed as a numeric array; errors name the archive and key.
  absl::StatusOr<NpyArray> Read(std::string_view key) const;
  // The member as a single string (e.g. `gender`), see ParseNpyStringScalar.
  absl::StatusOr<std::string> ReadString(std::string_view key) const;

 private:
  struct Impl;
  explicit NpzReader(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

// One array to write, stored as member "<key>.npy".
struct NpzMember {
  NpzMember() = default;
  NpzMember(std::string key, NpyArray array, NpyDtype dtype = NpyDtype::kFloat64)
      : key(std::move(key)), array(std::move(array)), dtype(dtype) {}
  // A member stored from pre-serialised .npy bytes.
  static NpzMember Raw(std::string key, std::string npy_bytes) {
    NpzMember m;
    m.key = std::move(key);
    m.raw_npy = std::move(npy_bytes);
    return m;
  }

  std::string key;
  NpyArray array;
  NpyDtype dtype = NpyDtype::kFloat64;
  // Pre-serialised .npy bytes (e.g. a string array); when non-empty they are
  // stored as they are and `array`/`dtype` are ignored.
  std::string raw_npy;
};

// Writes an archive in np.savez layout (members stored) or, with `compressed`,
// np.savez_compressed layout (deflated). The file appears atomically (libzip
// writes a temporary file and renames it). Fails on empty or duplicate keys or
// arrays whose data does not match their shape. Thread-safe.
absl::Status WriteNpz(const std::string& path, const std::vector<NpzMember>& members,
                      bool compressed = false);

}  // namespace motionedit::io

#endif  // MOTIONEDIT_MODEL_IO_NPZ_H_
