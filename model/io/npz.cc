#include "model/io/npz.h"

#include <zip.h>

#include <algorithm>
#include <mutex>
#include <set>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "absl/strings/str_join.h"

namespace motionedit::io {
namespace {

constexpr std::string_view kNpySuffix = ".npy";

bool HasNpySuffix(std::string_view s) {
  return s.size() >= kNpySuffix.size() && s.substr(s.size() - kNpySuffix.size()) == kNpySuffix;
}
// Refuse members that claim to be larger than this when decompressed.
constexpr zip_uint64_t kMaxMemberBytes = zip_uint64_t{16} << 30;

std::string ZipErrorText(int code) {
  zip_error_t error;
  zip_error_init_with_code(&error, code);
  std::string text = zip_error_strerror(&error);
  zip_error_fini(&error);
  return text;
}

}  // namespace

struct NpzReader::Impl {
  std::string source;
  std::string buffer;  // the archive, for FromBuffer; empty for files
  zip_t* archive = nullptr;
  std::vector<std::string> keys;
  std::vector<zip_uint64_t> indices;  // zip index of keys[i]
  mutable std::mutex mu;              // guards use of `archive`

  ~Impl() {
    if (archive != nullptr) zip_discard(archive);
  }

  absl::Status ListMembers() {
    const zip_int64_t n = zip_get_num_entries(archive, 0);
    std::set<std::string> seen;
    for (zip_int64_t i = 0; i < n; ++i) {
      const char* name = zip_get_name(archive, i, ZIP_FL_ENC_GUESS);
      if (name == nullptr) continue;
      std::string key = name;
      if (key.empty() || key.back() == '/') continue;  // directory entry
      if (HasNpySuffix(key)) key.resize(key.size() - kNpySuffix.size());
      if (!seen.insert(key).second)
        return absl::InvalidArgumentError(
            absl::StrFormat("%s: key '%s' appears twice in the archive", source, key));
      keys.push_back(std::move(key));
      indices.push_back(static_cast<zip_uint64_t>(i));
    }
    return absl::OkStatus();
  }

  // A listed key as it is first (member "a.npy.npy" is key "a.npy"), then
  // without a ".npy" suffix.
  int Find(std::string_view key) const {
    for (size_t i = 0; i < keys.size(); ++i)
      if (keys[i] == key) return static_cast<int>(i);
    if (!HasNpySuffix(key)) return -1;
    key.remove_suffix(kNpySuffix.size());
    for (size_t i = 0; i < keys.size(); ++i)
      if (keys[i] == key) return static_cast<int>(i);
    return -1;
  }
};

NpzReader::NpzReader(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
NpzReader::NpzReader(NpzReader&&) noexcept = default;
NpzReader& NpzReader::operator=(NpzReader&&) noexcept = default;
NpzReader::~NpzReader() = default;

absl::StatusOr<NpzReader> NpzReader::Open(const std::string& path) {
  auto impl = std::make_unique<Impl>();
  impl->source = path;
  int error = 0;
  impl->archive = zip_open(path.c_str(), ZIP_RDONLY, &error);
  if (impl->archive == nullptr) {
    if (error == ZIP_ER_NOENT || error == ZIP_ER_OPEN)
      return absl::NotFoundError(absl::StrFormat("cannot open '%s': %s", path, ZipErrorText(error)));
    return absl::InvalidArgumentError(
        absl::StrFormat("'%s' is not a readable .npz (zip) archive: %s", path, ZipErrorText(error)));
  }
  if (absl::Status s = impl->ListMembers(); !s.ok()) return s;
  return NpzReader(std::move(impl));
}

absl::StatusOr<NpzReader> NpzReader::FromBuffer(std::string bytes, std::string source) {
  auto impl = std::make_unique<Impl>();
  impl->source = std::move(source);
  impl->buffer = std::move(bytes);
  zip_error_t error;
  zip_error_init(&error);
  zip_source_t* src =
      zip_source_buffer_create(impl->buffer.data(), impl->buffer.size(), /*freep=*/0, &error);
  if (src != nullptr) {
    impl->archive = zip_open_from_source(src, ZIP_RDONLY, &error);
    if (impl->archive == nullptr) zip_source_free(src);
  }
  if (impl->archive == nullptr) {
    const std::string text = zip_error_strerror(&error);
    zip_error_fini(&error);
    return absl::InvalidArgumentError(
        absl::StrFormat("%s is not a readable .npz (zip) archive: %s", impl->source, text));
  }
  zip_error_fini(&error);
  if (absl::Status s = impl->ListMembers(); !s.ok()) return s;
  return NpzReader(std::move(impl));
}

const std::string& NpzReader::source() const { return impl_->source; }
const std::vector<std::string>& NpzReader::keys() const { return impl_->keys; }
bool NpzReader::Contains(std::string_view key) const { return impl_->Find(key) >= 0; }

absl::StatusOr<std::string> NpzReader::ReadBytes(std::string_view key) const {
  const int i = impl_->Find(key);
  if (i < 0)
    return absl::NotFoundError(absl::StrFormat("%s: no key '%s' (keys: %s)", impl_->source, key,
                                               absl::StrJoin(impl_->keys, ", ")));
  std::lock_guard<std::mutex> lock(impl_->mu);
  const zip_uint64_t index = impl_->indices[i];
  zip_stat_t st;
  zip_stat_init(&st);
  if (zip_stat_index(impl_->archive, index, 0, &st) != 0 || !(st.valid & ZIP_STAT_SIZE))
    return absl::DataLossError(absl::StrFormat("%s: cannot stat member '%s': %s", impl_->source,
                                               key, zip_strerror(impl_->archive)));
  if (st.size > kMaxMemberBytes)
    return absl::ResourceExhaustedError(absl::StrFormat(
        "%s: member '%s' is too large (%d bytes)", impl_->source, key, st.size));
  zip_file_t* file = zip_fopen_index(impl_->archive, index, 0);
  if (file == nullptr)
    return absl::DataLossError(absl::StrFormat("%s: cannot open member '%s': %s", impl_->source,
                                               key, zip_strerror(impl_->archive)));
  // Read in chunks rather than trusting the declared size up front: a corrupt
  // directory entry then costs only what really decompresses.
  constexpr zip_uint64_t kChunk = zip_uint64_t{1} << 20;
  std::string out;
  out.reserve(static_cast<size_t>(std::min(st.size, 64 * kChunk)));
  zip_uint64_t done = 0;
  while (done < st.size) {
    const zip_uint64_t want = std::min(kChunk, st.size - done);
    out.resize(static_cast<size_t>(done + want));
    const zip_int64_t n = zip_fread(file, out.data() + done, want);
    if (n < 0) {
      const std::string text = zip_error_strerror(zip_file_get_error(file));
      zip_fclose(file);
      return absl::DataLossError(absl::StrFormat("%s: error reading member '%s': %s",
                                                 impl_->source, key, text));
    }
    done += static_cast<zip_uint64_t>(n);
    if (n == 0) break;
  }
  out.resize(static_cast<size_t>(done));
  // zip_fclose reports CRC mismatches of the member.
  const int close_error = zip_fclose(file);
  if (done != st.size || close_error != 0)
    return absl::DataLossError(absl::StrFormat("%s: member '%s' is truncated or corrupt%s",
                                               impl_->source, key,
                                               close_error != 0 ? absl::StrCat(" (", ZipErrorText(close_error), ")") : ""));
  return out;
}

absl::StatusOr<NpyArray> NpzReader::Read(std::string_view key) const {
  absl::StatusOr<std::string> bytes = ReadBytes(key);
  if (!bytes.ok()) return bytes.status();
  return ParseNpy(*bytes, absl::StrFormat("%s: key '%s'", impl_->source, key));
}

absl::StatusOr<std::string> NpzReader::ReadString(std::string_view key) const {
  absl::StatusOr<std::string> bytes = ReadBytes(key);
  if (!bytes.ok()) return bytes.status();
  return ParseNpyStringScalar(*bytes, absl::StrFormat("%s: key '%s'", impl_->source, key));
}

absl::Status WriteNpz(const std::string& path, const std::vector<NpzMember>& members,
                      bool compressed) {
  // Serialise everything first: libzip reads the buffers only at zip_close.
  if (members.empty())
    return absl::InvalidArgumentError(absl::StrCat(path, ": no arrays to write"));
  std::vector<std::string> blobs;
  std::set<std::string> seen;
  blobs.reserve(members.size());
  for (const NpzMember& m : members) {
    if (m.key.empty()) return absl::InvalidArgumentError(absl::StrCat(path, ": empty npz key"));
    if (!seen.insert(m.key).second)
      return absl::InvalidArgumentError(absl::StrFormat("%s: duplicate npz key '%s'", path, m.key));
    if (!m.raw_npy.empty()) {
      blobs.push_back(m.raw_npy);
      continue;
    }
    absl::StatusOr<std::string> blob = SerializeNpy(m.array, m.dtype);
    if (!blob.ok())
      return absl::InvalidArgumentError(
          absl::StrFormat("%s: key '%s': %s", path, m.key, blob.status().message()));
    blobs.push_back(*std::move(blob));
  }
  int error = 0;
  zip_t* archive = zip_open(path.c_str(), ZIP_CREATE | ZIP_TRUNCATE, &error);
  if (archive == nullptr)
    return absl::PermissionDeniedError(
        absl::StrFormat("cannot create '%s': %s", path, ZipErrorText(error)));
  for (size_t i = 0; i < members.size(); ++i) {
    const std::string name = members[i].key + std::string(kNpySuffix);
    zip_source_t* src = zip_source_buffer(archive, blobs[i].data(), blobs[i].size(), 0);
    zip_int64_t index = src == nullptr ? -1 : zip_file_add(archive, name.c_str(), src, ZIP_FL_ENC_UTF_8);
    if (index < 0) {
      if (src != nullptr) zip_source_free(src);
      const std::string text = zip_strerror(archive);
      zip_discard(archive);
      return absl::InternalError(absl::StrFormat("%s: cannot add '%s': %s", path, name, text));
    }
    if (zip_set_file_compression(archive, static_cast<zip_uint64_t>(index),
                                 compressed ? ZIP_CM_DEFLATE : ZIP_CM_STORE, 0) != 0) {
      const std::string text = zip_strerror(archive);
      zip_discard(archive);
      return absl::InternalError(absl::StrFormat("%s: cannot set compression: %s", path, text));
    }
  }
  if (zip_close(archive) != 0) {
    const std::string text = zip_strerror(archive);
    zip_discard(archive);
    return absl::PermissionDeniedError(absl::StrFormat("cannot write '%s': %s", path, text));
  }
  return absl::OkStatus();
}

}  // namespace motionedit::io
