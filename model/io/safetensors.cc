#include "model/io/safetensors.h"

#include <algorithm>
#include <cstring>
#include <fstream>
#include <limits>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "absl/strings/str_join.h"
#include "model/io/npy.h"
#include "nlohmann/json.hpp"

namespace motionedit::io {
namespace {

// The reference implementation refuses headers above 100 MB.
constexpr uint64_t kMaxHeaderBytes = 100'000'000;
constexpr char kMetadataKey[] = "__metadata__";

// Little-endian loads/stores of the unsigned integer of the same size as T,
// reinterpreted as T; independent of the host byte order.
template <typename T>
T LoadLE(const uint8_t* p) {
  uint64_t u = 0;
  for (size_t i = 0; i < sizeof(T); ++i) u |= static_cast<uint64_t>(p[i]) << (8 * i);
  T v;
  if constexpr (sizeof(T) == 1) {
    const uint8_t b = static_cast<uint8_t>(u);
    std::memcpy(&v, &b, 1);
  } else if constexpr (sizeof(T) == 2) {
    const uint16_t b = static_cast<uint16_t>(u);
    std::memcpy(&v, &b, 2);
  } else if constexpr (sizeof(T) == 4) {
    const uint32_t b = static_cast<uint32_t>(u);
    std::memcpy(&v, &b, 4);
  } else {
    std::memcpy(&v, &u, 8);
  }
  return v;
}

template <typename T>
std::vector<uint8_t> StoreAllLE(const std::vector<T>& values) {
  std::vector<uint8_t> out(values.size() * sizeof(T));
  for (size_t k = 0; k < values.size(); ++k) {
    uint64_t u = 0;
    if constexpr (sizeof(T) == 1) {
      uint8_t b;
      std::memcpy(&b, &values[k], 1);
      u = b;
    } else if constexpr (sizeof(T) == 4) {
      uint32_t b;
      std::memcpy(&b, &values[k], 4);
      u = b;
    } else {
      std::memcpy(&u, &values[k], 8);
    }
    for (size_t i = 0; i < sizeof(T); ++i) out[k * sizeof(T) + i] = static_cast<uint8_t>(u >> (8 * i));
  }
  return out;
}

// Element i of a tensor as double (every dtype) or int64 (integer dtypes).
double ElementAsDouble(const std::string& dtype, const uint8_t* p) {
  if (dtype == "F64") return LoadLE<double>(p);
  if (dtype == "F32") return LoadLE<float>(p);
  if (dtype == "F16") return HalfBitsToFloat(LoadLE<uint16_t>(p));
  if (dtype == "BF16") return BFloat16BitsToFloat(LoadLE<uint16_t>(p));
  if (dtype == "I64") return static_cast<double>(LoadLE<int64_t>(p));
  if (dtype == "I32") return LoadLE<int32_t>(p);
  if (dtype == "I16") return LoadLE<int16_t>(p);
  if (dtype == "I8") return static_cast<int8_t>(p[0]);
  if (dtype == "U64") return static_cast<double>(LoadLE<uint64_t>(p));
  if (dtype == "U32") return LoadLE<uint32_t>(p);
  if (dtype == "U16") return LoadLE<uint16_t>(p);
  if (dtype == "U8") return p[0];
  return p[0] != 0 ? 1.0 : 0.0;  // BOOL
}

// Checks bytes.size() against shape x dtype size; returns the element size.
absl::StatusOr<size_t> CheckedElementSize(const TensorData& t, std::string_view what) {
  absl::StatusOr<size_t> size = SafeTensorsDtypeSize(t.dtype);
  if (!size.ok()) return absl::InvalidArgumentError(absl::StrFormat("%s: %s", what, size.status().message()));
  uint64_t n = 1;
  for (int64_t d : t.shape) {
    if (d < 0) return absl::InvalidArgumentError(absl::StrFormat("%s: negative dimension", what));
    if (d != 0 && n > std::numeric_limits<uint64_t>::max() / *size / static_cast<uint64_t>(d))
      return absl::InvalidArgumentError(absl::StrFormat("%s: shape is too large", what));
    n *= static_cast<uint64_t>(d);
  }
  if (n * *size != t.bytes.size())
    return absl::InvalidArgumentError(absl::StrFormat(
        "%s: shape [%s] of %s needs %d bytes, has %d", what, absl::StrJoin(t.shape, ", "),
        t.dtype, n * *size, t.bytes.size()));
  return *size;
}

struct Entry {
  std::string name;
  std::string dtype;
  std::vector<int64_t> shape;
  uint64_t begin = 0, end = 0;
};

absl::StatusOr<int64_t> JsonNonNegative(const nlohmann::json& v) {
  if (v.is_number_unsigned() && v.get<uint64_t>() <= static_cast<uint64_t>(std::numeric_limits<int64_t>::max()))
    return static_cast<int64_t>(v.get<uint64_t>());
  if (v.is_number_integer() && v.get<int64_t>() >= 0) return v.get<int64_t>();
  return absl::InvalidArgumentError("not a non-negative integer");
}

// Parses and validates the JSON header against a data section of `data_size`.
absl::Status ParseHeader(std::string_view text, uint64_t data_size, std::string_view source,
                         std::vector<Entry>* entries, std::map<std::string, std::string>* metadata) {
  const nlohmann::json doc = nlohmann::json::parse(text.begin(), text.end(), nullptr,
                                                   /*allow_exceptions=*/false);
  if (doc.is_discarded() || !doc.is_object())
    return absl::InvalidArgumentError(
        absl::StrFormat("%s: safetensors header is not a valid JSON object", source));
  for (auto it = doc.begin(); it != doc.end(); ++it) {
    const std::string& name = it.key();
    const nlohmann::json& v = it.value();
    if (name == kMetadataKey) {
      if (!v.is_object())
        return absl::InvalidArgumentError(absl::StrFormat("%s: __metadata__ is not an object", source));
      for (auto m = v.begin(); m != v.end(); ++m) {
        if (!m.value().is_string())
          return absl::InvalidArgumentError(absl::StrFormat(
              "%s: __metadata__ value of '%s' is not a string", source, m.key()));
        (*metadata)[m.key()] = m.value().get<std::string>();
      }
      continue;
    }
    auto bad = [&](std::string_view what) {
      return absl::InvalidArgumentError(absl::StrFormat("%s: tensor '%s': %s", source, name, what));
    };
    if (!v.is_object()) return bad("header entry is not an object");
    Entry e;
    e.name = name;
    if (!v.contains("dtype") || !v["dtype"].is_string()) return bad("missing string 'dtype'");
    e.dtype = v["dtype"].get<std::string>();
    absl::StatusOr<size_t> elem = SafeTensorsDtypeSize(e.dtype);
    if (!elem.ok()) return bad(std::string(elem.status().message()));
    if (!v.contains("shape") || !v["shape"].is_array()) return bad("missing array 'shape'");
    uint64_t count = 1;
    for (const auto& d : v["shape"]) {
      absl::StatusOr<int64_t> dim = JsonNonNegative(d);
      if (!dim.ok()) return bad("shape entries must be non-negative integers");
      if (*dim != 0 && count > std::numeric_limits<uint64_t>::max() / *elem / static_cast<uint64_t>(*dim))
        return bad("shape is too large");
      count *= static_cast<uint64_t>(*dim);
      e.shape.push_back(*dim);
    }
    if (!v.contains("data_offsets") || !v["data_offsets"].is_array() || v["data_offsets"].size() != 2)
      return bad("missing 'data_offsets' [begin, end]");
    absl::StatusOr<int64_t> b = JsonNonNegative(v["data_offsets"][0]);
    absl::StatusOr<int64_t> en = JsonNonNegative(v["data_offsets"][1]);
    if (!b.ok() || !en.ok() || *b > *en)
      return bad("data_offsets must be non-negative integers with begin <= end");
    e.begin = static_cast<uint64_t>(*b);
    e.end = static_cast<uint64_t>(*en);
    if (e.end > data_size)
      return bad(absl::StrFormat("data_offsets [%d, %d] run past the data section (%d bytes)",
                                 e.begin, e.end, data_size));
    if (e.end - e.begin != count * *elem)
      return bad(absl::StrFormat(
          "data_offsets [%d, %d] span %d bytes but shape [%s] of %s needs %d", e.begin, e.end,
          e.end - e.begin, absl::StrJoin(e.shape, ", "), e.dtype, count * *elem));
    entries->push_back(std::move(e));
  }
  // The data section must be covered exactly: no overlaps, no holes.
  std::vector<const Entry*> order;
  for (const Entry& e : *entries) order.push_back(&e);
  std::sort(order.begin(), order.end(), [](const Entry* a, const Entry* b) {
    return a->begin != b->begin ? a->begin < b->begin : a->end < b->end;
  });
  uint64_t cursor = 0;
  const Entry* prev = nullptr;
  for (const Entry* e : order) {
    if (e->begin < cursor)
      return absl::InvalidArgumentError(absl::StrFormat(
          "%s: tensor '%s' data_offsets [%d, %d] overlap tensor '%s' (ends at %d)", source,
          e->name, e->begin, e->end, prev->name, cursor));
    if (e->begin > cursor)
      return absl::InvalidArgumentError(absl::StrFormat(
          "%s: tensor '%s' starts at %d, leaving a hole after byte %d", source, e->name,
          e->begin, cursor));
    cursor = e->end;
    prev = e;
  }
  if (cursor != data_size)
    return absl::InvalidArgumentError(absl::StrFormat(
        "%s: tensors cover %d bytes but the data section has %d", source, cursor, data_size));
  return absl::OkStatus();
}

absl::StatusOr<uint64_t> ParseHeaderLength(const uint8_t* p, uint64_t file_size,
                                           std::string_view source) {
  if (file_size < 8)
    return absl::InvalidArgumentError(
        absl::StrFormat("%s: too short for a safetensors file (%d bytes)", source, file_size));
  const uint64_t n = LoadLE<uint64_t>(p);
  if (n > file_size - 8)
    return absl::InvalidArgumentError(absl::StrFormat(
        "%s: safetensors header length %d runs past the end of the file (%d bytes)", source, n,
        file_size));
  if (n > kMaxHeaderBytes)
    return absl::InvalidArgumentError(
        absl::StrFormat("%s: safetensors header length %d is too large", source, n));
  return n;
}

}  // namespace

absl::StatusOr<size_t> SafeTensorsDtypeSize(std::string_view dtype) {
  if (dtype == "F64" || dtype == "I64" || dtype == "U64") return 8;
  if (dtype == "F32" || dtype == "I32" || dtype == "U32") return 4;
  if (dtype == "F16" || dtype == "BF16" || dtype == "I16" || dtype == "U16") return 2;
  if (dtype == "I8" || dtype == "U8" || dtype == "BOOL") return 1;
  return absl::InvalidArgumentError(absl::StrFormat(
      "unknown dtype '%s' (supported: F64 F32 F16 BF16 I64 I32 I16 I8 U64 U32 U16 U8 BOOL)",
      dtype));
}

int64_t TensorData::NumElements() const {
  int64_t n = 1;
  for (int64_t d : shape) n *= d;
  return n;
}

absl::StatusOr<std::vector<double>> TensorData::ToDoubles() const {
  absl::StatusOr<size_t> size = CheckedElementSize(*this, "tensor");
  if (!size.ok()) return size.status();
  std::vector<double> out(bytes.size() / *size);
  for (size_t i = 0; i < out.size(); ++i) out[i] = ElementAsDouble(dtype, &bytes[i * *size]);
  return out;
}

absl::StatusOr<std::vector<float>> TensorData::ToFloats() const {
  absl::StatusOr<size_t> size = CheckedElementSize(*this, "tensor");
  if (!size.ok()) return size.status();
  std::vector<float> out(bytes.size() / *size);
  if (dtype == "F32") {
    for (size_t i = 0; i < out.size(); ++i) out[i] = LoadLE<float>(&bytes[i * 4]);
  } else {
    for (size_t i = 0; i < out.size(); ++i)
      out[i] = static_cast<float>(ElementAsDouble(dtype, &bytes[i * *size]));
  }
  return out;
}

absl::StatusOr<std::vector<int64_t>> TensorData::ToInt64s() const {
  absl::StatusOr<size_t> size = CheckedElementSize(*this, "tensor");
  if (!size.ok()) return size.status();
  if (dtype == "F64" || dtype == "F32" || dtype == "F16" || dtype == "BF16")
    return absl::InvalidArgumentError(
        absl::StrFormat("tensor has floating-point dtype %s, expected an integer dtype", dtype));
  std::vector<int64_t> out(bytes.size() / *size);
  for (size_t i = 0; i < out.size(); ++i) {
    const uint8_t* p = &bytes[i * *size];
    if (dtype == "I64") out[i] = LoadLE<int64_t>(p);
    else if (dtype == "U64") out[i] = static_cast<int64_t>(LoadLE<uint64_t>(p));
    else out[i] = static_cast<int64_t>(ElementAsDouble(dtype, p));  // exact for <= 32 bits
  }
  return out;
}

TensorData TensorData::FromFloats(std::vector<int64_t> shape, const std::vector<float>& values) {
  return {"F32", std::move(shape), StoreAllLE(values)};
}
TensorData TensorData::FromDoubles(std::vector<int64_t> shape, const std::vector<double>& values) {
  return {"F64", std::move(shape), StoreAllLE(values)};
}
TensorData TensorData::FromInt64s(std::vector<int64_t> shape, const std::vector<int64_t>& values) {
  return {"I64", std::move(shape), StoreAllLE(values)};
}
TensorData TensorData::FromInt32s(std::vector<int64_t> shape, const std::vector<int32_t>& values) {
  return {"I32", std::move(shape), StoreAllLE(values)};
}
TensorData TensorData::FromUint8s(std::vector<int64_t> shape, const std::vector<uint8_t>& values) {
  return {"U8", std::move(shape), values};
}

absl::StatusOr<SafeTensorsFile> SafeTensorsFile::Parse(std::string_view bytes,
                                                       std::string_view source) {
  const auto* u = reinterpret_cast<const uint8_t*>(bytes.data());
  absl::StatusOr<uint64_t> n = ParseHeaderLength(u, bytes.size(), source);
  if (!n.ok()) return n.status();
  std::vector<Entry> entries;
  SafeTensorsFile file;
  file.source_ = std::string(source);
  const uint64_t data_start = 8 + *n;
  if (absl::Status s = ParseHeader(bytes.substr(8, *n), bytes.size() - data_start, source,
                                   &entries, &file.metadata_);
      !s.ok())
    return s;
  for (Entry& e : entries) {
    TensorData t{std::move(e.dtype), std::move(e.shape),
                 std::vector<uint8_t>(u + data_start + e.begin, u + data_start + e.end)};
    file.tensors_.emplace(std::move(e.name), std::move(t));
  }
  return file;
}

absl::StatusOr<SafeTensorsFile> SafeTensorsFile::Load(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return absl::NotFoundError(absl::StrFormat("cannot open '%s'", path));
  in.seekg(0, std::ios::end);
  const uint64_t file_size = static_cast<uint64_t>(in.tellg());
  in.seekg(0);
  uint8_t len_bytes[8] = {0};
  if (file_size >= 8) in.read(reinterpret_cast<char*>(len_bytes), 8);
  absl::StatusOr<uint64_t> n = ParseHeaderLength(len_bytes, file_size, path);
  if (!n.ok()) return n.status();
  std::string header(*n, '\0');
  if (!in.read(header.data(), static_cast<std::streamsize>(*n)))
    return absl::DataLossError(absl::StrFormat("%s: cannot read the header", path));
  std::vector<Entry> entries;
  SafeTensorsFile file;
  file.source_ = path;
  const uint64_t data_start = 8 + *n;
  if (absl::Status s = ParseHeader(header, file_size - data_start, path, &entries, &file.metadata_);
      !s.ok())
    return s;
  for (Entry& e : entries) {
    TensorData t{std::move(e.dtype), std::move(e.shape), std::vector<uint8_t>(e.end - e.begin)};
    in.seekg(static_cast<std::streamoff>(data_start + e.begin));
    if (!t.bytes.empty() &&
        !in.read(reinterpret_cast<char*>(t.bytes.data()), static_cast<std::streamsize>(t.bytes.size())))
      return absl::DataLossError(absl::StrFormat("%s: cannot read tensor '%s'", path, e.name));
    file.tensors_.emplace(std::move(e.name), std::move(t));
  }
  return file;
}

std::vector<std::string> SafeTensorsFile::names() const {
  std::vector<std::string> out;
  for (const auto& [name, t] : tensors_) out.push_back(name);
  return out;
}

bool SafeTensorsFile::Contains(std::string_view name) const {
  return tensors_.find(name) != tensors_.end();
}

absl::StatusOr<const TensorData*> SafeTensorsFile::Get(std::string_view name) const {
  auto it = tensors_.find(name);
  if (it == tensors_.end())
    return absl::NotFoundError(absl::StrFormat("%s: no tensor '%s'", source_, name));
  return &it->second;
}

namespace {

// The file's first part: the header's length (8 bytes, little-endian), then
// the header, space-padded to a multiple of 8. The tensors' bytes follow in
// the map's order.
absl::StatusOr<std::string> SerializeHeader(const TensorMap& tensors,
                                            const std::map<std::string, std::string>& metadata) {
  nlohmann::ordered_json header = nlohmann::ordered_json::object();
  if (!metadata.empty()) {
    nlohmann::ordered_json meta = nlohmann::ordered_json::object();
    for (const auto& [k, v] : metadata) meta[k] = v;
    header[kMetadataKey] = std::move(meta);
  }
  uint64_t offset = 0;
  for (const auto& [name, t] : tensors) {
    if (name.empty() || name == kMetadataKey)
      return absl::InvalidArgumentError(absl::StrFormat("invalid tensor name '%s'", name));
    absl::StatusOr<size_t> size = CheckedElementSize(t, absl::StrFormat("tensor '%s'", name));
    if (!size.ok()) return size.status();
    nlohmann::ordered_json entry;
    entry["dtype"] = t.dtype;
    entry["shape"] = t.shape;
    entry["data_offsets"] = {offset, offset + t.bytes.size()};
    header[name] = std::move(entry);
    offset += t.bytes.size();
  }
  std::string text = header.dump(-1, ' ', /*ensure_ascii=*/false,
                                 nlohmann::ordered_json::error_handler_t::replace);
  text.append((8 - text.size() % 8) % 8, ' ');
  std::string out(8, '\0');
  const uint64_t n = text.size();
  for (int i = 0; i < 8; ++i) out[i] = static_cast<char>((n >> (8 * i)) & 0xFF);
  out += text;
  return out;
}

std::string_view BytesOf(const TensorData& t) {
  return {reinterpret_cast<const char*>(t.bytes.data()), t.bytes.size()};
}

}  // namespace

absl::StatusOr<std::string> SerializeSafeTensors(const TensorMap& tensors,
                                                 const std::map<std::string, std::string>& metadata) {
  absl::StatusOr<std::string> out = SerializeHeader(tensors, metadata);
  if (!out.ok()) return out.status();
  size_t total = out->size();
  for (const auto& [name, t] : tensors) total += t.bytes.size();
  out->reserve(total);
  for (const auto& [name, t] : tensors) out->append(BytesOf(t));
  return out;
}

absl::Status WriteSafeTensors(const std::string& path, const TensorMap& tensors,
                              const std::map<std::string, std::string>& metadata) {
  // Written piece by piece: a dataset's tensors are not copied into one buffer first.
  absl::StatusOr<std::string> header = SerializeHeader(tensors, metadata);
  if (!header.ok())
    return absl::Status(header.status().code(), absl::StrCat(path, ": ", header.status().message()));
  std::vector<std::string_view> pieces = {*header};
  for (const auto& [name, t] : tensors) pieces.push_back(BytesOf(t));
  return WriteFilePiecesAtomic(path, pieces);
}

}  // namespace motionedit::io
