#include "model/io/npy.h"

#include <unistd.h>

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <iterator>
#include <limits>
#include <utility>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "absl/strings/str_join.h"

namespace motionedit::io {
namespace {

constexpr char kMagic[] = "\x93NUMPY";
constexpr size_t kMagicLen = 6;

bool HostIsLittleEndian() {
  const uint16_t probe = 1;
  uint8_t first;
  std::memcpy(&first, &probe, 1);
  return first == 1;
}

// --- The header is a Python dict literal; a tiny parser for the subset NumPy
// writes: string keys, string / True / False / tuple-of-int values. ---
class DictParser {
 public:
  DictParser(std::string_view text, std::string_view source) : t_(text), source_(source) {}

  absl::Status Parse(NpyHeader* h) {
    SkipWs();
    if (!Eat('{')) return Error("header does not start with '{'");
    bool have_descr = false, have_fortran = false, have_shape = false;
    while (true) {
      SkipWs();
      if (Eat('}')) break;
      std::string key;
      if (absl::Status s = ParseString(&key); !s.ok()) return s;
      SkipWs();
      if (!Eat(':')) return Error(absl::StrCat("expected ':' after key '", key, "'"));
      SkipWs();
      if (key == "descr") {
        if (Peek() == '[')
          return absl::InvalidArgumentError(absl::StrFormat(
              "%s: unsupported dtype: structured (record) arrays are not supported", source_));
        if (absl::Status s = ParseString(&h->descr); !s.ok()) return s;
        have_descr = true;
      } else if (key == "fortran_order") {
        if (absl::Status s = ParseBool(&h->fortran_order); !s.ok()) return s;
        have_fortran = true;
      } else if (key == "shape") {
        if (absl::Status s = ParseShape(&h->shape); !s.ok()) return s;
        have_shape = true;
      } else {
        return Error(absl::StrCat("unexpected header key '", key, "'"));
      }
      SkipWs();
      if (Eat(',')) continue;
      SkipWs();
      if (Eat('}')) break;
      return Error("expected ',' or '}' in header dict");
    }
    if (!have_descr || !have_fortran || !have_shape)
      return Error("header lacks one of 'descr', 'fortran_order', 'shape'");
    return absl::OkStatus();
  }

 private:
  char Peek() const { return pos_ < t_.size() ? t_[pos_] : '\0'; }
  bool Eat(char c) {
    if (Peek() != c) return false;
    ++pos_;
    return true;
  }
  void SkipWs() {
    while (pos_ < t_.size() && std::isspace(static_cast<unsigned char>(t_[pos_]))) ++pos_;
  }
  absl::Status Error(std::string_view what) const {
    return absl::InvalidArgumentError(
        absl::StrFormat("%s: malformed .npy header: %s (header: %s)", source_, what, t_));
  }
  absl::Status ParseString(std::string* out) {
    const char q = Peek();
    if (q != '\'' && q != '"') return Error("expected a quoted string");
    ++pos_;
    const size_t end = t_.find(q, pos_);
    if (end == std::string_view::npos) return Error("unterminated string");
    *out = std::string(t_.substr(pos_, end - pos_));
    pos_ = end + 1;
    return absl::OkStatus();
  }
  absl::Status ParseBool(bool* out) {
    if (t_.substr(pos_, 4) == "True") {
      pos_ += 4;
      *out = true;
    } else if (t_.substr(pos_, 5) == "False") {
      pos_ += 5;
      *out = false;
    } else {
      return Error("fortran_order is neither True nor False");
    }
    return absl::OkStatus();
  }
  absl::Status ParseShape(std::vector<int64_t>* shape) {
    shape->clear();
    if (!Eat('(')) return Error("shape is not a tuple");
    while (true) {
      SkipWs();
      if (Eat(')')) return absl::OkStatus();
      if (!std::isdigit(static_cast<unsigned char>(Peek())))
        return Error("shape entries must be non-negative integers");
      int64_t v = 0;
      while (std::isdigit(static_cast<unsigned char>(Peek()))) {
        if (v > (std::numeric_limits<int64_t>::max() - 9) / 10) return Error("shape entry too large");
        v = v * 10 + (t_[pos_++] - '0');
      }
      Eat('L');  // Python 2 long suffix
      shape->push_back(v);
      SkipWs();
      if (Eat(',')) continue;
      SkipWs();
      if (Eat(')')) return absl::OkStatus();
      return Error("expected ',' or ')' in shape");
    }
  }

  std::string_view t_;
  std::string_view source_;
  size_t pos_ = 0;
};

// A parsed descr: byte order, kind ('f', 'i', 'u', 'b', 'U', 'S', ...) and size.
struct DtypeInfo {
  char kind = 0;
  int size = 0;     // bytes per element ('U': bytes, i.e. 4 * chars)
  bool swap = false;  // stored in the non-host byte order
};

absl::StatusOr<DtypeInfo> ParseDescr(const std::string& descr, std::string_view source,
                                     bool allow_strings) {
  auto unsupported = [&](std::string_view why) {
    return absl::InvalidArgumentError(
        absl::StrFormat("%s: unsupported dtype '%s'%s", source, descr, why));
  };
  size_t i = 0;
  char order = '=';
  if (!descr.empty() && std::strchr("<>|=", descr[0]) != nullptr) order = descr[i++];
  if (i >= descr.size()) return unsupported("");
  DtypeInfo info;
  info.kind = descr[i++];
  const std::string digits = descr.substr(i);
  if (digits.empty() || digits.size() > 6 ||
      digits.find_first_not_of("0123456789") != std::string::npos)
    return unsupported(" (object, datetime or other non-numeric dtype)");
  const int count = std::stoi(digits);
  const bool little_file = order == '<' || ((order == '=' || order == '|') && HostIsLittleEndian());
  info.swap = little_file != HostIsLittleEndian();
  if (info.kind == 'U' || info.kind == 'S') {
    if (!allow_strings) return unsupported(" (string arrays are not numeric)");
    info.size = info.kind == 'U' ? 4 * count : count;
    return info;
  }
  info.size = count;
  const bool ok = (info.kind == 'f' && (count == 2 || count == 4 || count == 8)) ||
                  ((info.kind == 'i' || info.kind == 'u') &&
                   (count == 1 || count == 2 || count == 4 || count == 8)) ||
                  (info.kind == 'b' && count == 1);
  if (!ok)
    return unsupported(" (supported: f2 f4 f8, i1-i8, u1-u8, b1, either byte order)");
  return info;
}

template <typename T>
T LoadRaw(const uint8_t* p, bool swap) {
  uint8_t buf[sizeof(T)];
  std::memcpy(buf, p, sizeof(T));
  if (swap)
    for (size_t a = 0, b = sizeof(T) - 1; a < b; ++a, --b) std::swap(buf[a], buf[b]);
  T v;
  std::memcpy(&v, buf, sizeof(T));
  return v;
}

double LoadElement(const uint8_t* p, const DtypeInfo& d) {
  switch (d.kind) {
    case 'f':
      if (d.size == 2) return HalfBitsToFloat(LoadRaw<uint16_t>(p, d.swap));
      if (d.size == 4) return LoadRaw<float>(p, d.swap);
      return LoadRaw<double>(p, d.swap);
    case 'i':
      if (d.size == 1) return static_cast<int8_t>(p[0]);
      if (d.size == 2) return LoadRaw<int16_t>(p, d.swap);
      if (d.size == 4) return LoadRaw<int32_t>(p, d.swap);
      return static_cast<double>(LoadRaw<int64_t>(p, d.swap));
    case 'u':
      if (d.size == 1) return p[0];
      if (d.size == 2) return LoadRaw<uint16_t>(p, d.swap);
      if (d.size == 4) return LoadRaw<uint32_t>(p, d.swap);
      return static_cast<double>(LoadRaw<uint64_t>(p, d.swap));
    default:  // 'b'
      return p[0] != 0 ? 1.0 : 0.0;
  }
}

// Number of elements of `shape`, failing on overflow.
absl::StatusOr<int64_t> CountElements(const std::vector<int64_t>& shape, int item_size,
                                      std::string_view source) {
  int64_t n = 1;
  const int64_t limit = std::numeric_limits<int64_t>::max() / std::max(item_size, 1);
  for (int64_t d : shape) {
    if (d < 0) return absl::InvalidArgumentError(absl::StrFormat("%s: negative dimension", source));
    if (d != 0 && n > limit / d)
      return absl::InvalidArgumentError(absl::StrFormat("%s: array is too large", source));
    n *= d;
  }
  return n;
}

std::string ShapeText(const std::vector<int64_t>& shape) {
  if (shape.size() == 1) return absl::StrCat("(", shape[0], ",)");
  return absl::StrCat("(", absl::StrJoin(shape, ", "), ")");
}

void AppendCodePointUtf8(uint32_t cp, std::string* out) {
  if (cp < 0x80) {
    out->push_back(static_cast<char>(cp));
  } else if (cp < 0x800) {
    out->push_back(static_cast<char>(0xC0 | (cp >> 6)));
    out->push_back(static_cast<char>(0x80 | (cp & 0x3F)));
  } else if (cp < 0x10000) {
    out->push_back(static_cast<char>(0xE0 | (cp >> 12)));
    out->push_back(static_cast<char>(0x80 | ((cp >> 6) & 0x3F)));
    out->push_back(static_cast<char>(0x80 | (cp & 0x3F)));
  } else if (cp <= 0x10FFFF) {
    out->push_back(static_cast<char>(0xF0 | (cp >> 18)));
    out->push_back(static_cast<char>(0x80 | ((cp >> 12) & 0x3F)));
    out->push_back(static_cast<char>(0x80 | ((cp >> 6) & 0x3F)));
    out->push_back(static_cast<char>(0x80 | (cp & 0x3F)));
  } else {
    out->append("\xEF\xBF\xBD");  // U+FFFD for an invalid code point
  }
}

}  // namespace

int64_t NpyArray::NumElements() const {
  int64_t n = 1;
  for (int64_t d : shape) n *= d;
  return n;
}

std::string NpyArray::ShapeString() const { return ShapeText(shape); }

NpyArray NpyArray::Scalar(double value) {
  NpyArray a;
  a.data = {value};
  a.dtype = "<f8";
  return a;
}

absl::StatusOr<NpyHeader> ParseNpyHeader(std::string_view bytes, std::string_view source) {
  if (bytes.size() < kMagicLen + 4 || bytes.substr(0, kMagicLen) != std::string_view(kMagic, kMagicLen))
    return absl::InvalidArgumentError(
        absl::StrFormat("%s: not a .npy file (missing \\x93NUMPY magic)", source));
  NpyHeader h;
  h.major_version = static_cast<uint8_t>(bytes[6]);
  size_t header_len, prefix;
  const auto* u = reinterpret_cast<const uint8_t*>(bytes.data());
  if (h.major_version == 1) {
    header_len = u[8] | (u[9] << 8);
    prefix = 10;
  } else if (h.major_version == 2 || h.major_version == 3) {
    if (bytes.size() < 12)
      return absl::InvalidArgumentError(absl::StrFormat("%s: truncated .npy header", source));
    header_len = static_cast<size_t>(u[8]) | (static_cast<size_t>(u[9]) << 8) |
                 (static_cast<size_t>(u[10]) << 16) | (static_cast<size_t>(u[11]) << 24);
    prefix = 12;
  } else {
    return absl::InvalidArgumentError(absl::StrFormat(
        "%s: unsupported .npy format version %d.%d (1, 2 and 3 are supported)", source,
        h.major_version, static_cast<uint8_t>(bytes[7])));
  }
  if (header_len > bytes.size() - prefix)
    return absl::InvalidArgumentError(absl::StrFormat(
        "%s: truncated .npy header (%d bytes announced, %d present)", source, header_len,
        bytes.size() - prefix));
  DictParser parser(bytes.substr(prefix, header_len), source);
  if (absl::Status s = parser.Parse(&h); !s.ok()) return s;
  h.data_offset = prefix + header_len;
  return h;
}

absl::StatusOr<NpyArray> ParseNpy(std::string_view bytes, std::string_view source) {
  absl::StatusOr<NpyHeader> h = ParseNpyHeader(bytes, source);
  if (!h.ok()) return h.status();
  absl::StatusOr<DtypeInfo> d = ParseDescr(h->descr, source, /*allow_strings=*/false);
  if (!d.ok()) return d.status();
  absl::StatusOr<int64_t> n = CountElements(h->shape, d->size, source);
  if (!n.ok()) return n.status();
  const size_t need = static_cast<size_t>(*n) * d->size;
  const size_t have = bytes.size() - h->data_offset;
  if (have < need)
    return absl::InvalidArgumentError(absl::StrFormat(
        "%s: truncated .npy data: shape %s of '%s' needs %d bytes, %d present", source,
        ShapeText(h->shape), h->descr, need, have));
  NpyArray out;
  out.shape = h->shape;
  out.dtype = h->descr;
  out.data.resize(static_cast<size_t>(*n));
  const auto* base = reinterpret_cast<const uint8_t*>(bytes.data()) + h->data_offset;
  if (!h->fortran_order || h->shape.size() < 2) {
    for (int64_t i = 0; i < *n; ++i) out.data[i] = LoadElement(base + i * d->size, *d);
    return out;
  }
  // Fortran order: element (i0, ..., ik) is stored at i0 + d0 * (i1 + d1 * ...).
  const size_t rank = h->shape.size();
  std::vector<int64_t> fstride(rank, 1), index(rank, 0);
  for (size_t j = 1; j < rank; ++j) fstride[j] = fstride[j - 1] * h->shape[j - 1];
  int64_t foff = 0;
  for (int64_t i = 0; i < *n; ++i) {
    out.data[i] = LoadElement(base + foff * d->size, *d);
    for (size_t j = rank; j-- > 0;) {  // advance the C-order counter
      if (++index[j] < h->shape[j]) {
        foff += fstride[j];
        break;
      }
      foff -= fstride[j] * (index[j] - 1);
      index[j] = 0;
    }
  }
  return out;
}

absl::StatusOr<std::string> ParseNpyStringScalar(std::string_view bytes, std::string_view source) {
  absl::StatusOr<NpyHeader> h = ParseNpyHeader(bytes, source);
  if (!h.ok()) return h.status();
  absl::StatusOr<DtypeInfo> d = ParseDescr(h->descr, source, /*allow_strings=*/true);
  if (!d.ok()) return d.status();
  if (d->kind != 'U' && d->kind != 'S')
    return absl::InvalidArgumentError(
        absl::StrFormat("%s: expected a string array, found dtype '%s'", source, h->descr));
  absl::StatusOr<int64_t> n = CountElements(h->shape, d->size, source);
  if (!n.ok()) return n.status();
  if (*n != 1)
    return absl::InvalidArgumentError(absl::StrFormat(
        "%s: expected a single string, found shape %s", source, ShapeText(h->shape)));
  if (bytes.size() - h->data_offset < static_cast<size_t>(d->size))
    return absl::InvalidArgumentError(absl::StrFormat("%s: truncated .npy data", source));
  const auto* p = reinterpret_cast<const uint8_t*>(bytes.data()) + h->data_offset;
  std::string out;
  if (d->kind == 'S') {
    out.assign(reinterpret_cast<const char*>(p), d->size);
    out.erase(out.find_last_not_of('\0') + 1);
    return out;
  }
  for (int c = 0; c < d->size / 4; ++c) {
    const uint32_t cp = LoadRaw<uint32_t>(p + 4 * c, d->swap);
    if (cp == 0) break;
    AppendCodePointUtf8(cp, &out);
  }
  return out;
}

absl::StatusOr<std::string> SerializeNpy(const NpyArray& array, NpyDtype dtype) {
  for (int64_t dim : array.shape)
    if (dim < 0) return absl::InvalidArgumentError("npy write: negative dimension");
  if (static_cast<int64_t>(array.data.size()) != array.NumElements())
    return absl::InvalidArgumentError(absl::StrFormat(
        "npy write: shape %s needs %d values, got %d", array.ShapeString(),
        array.NumElements(), array.data.size()));
  const bool f4 = dtype == NpyDtype::kFloat32;
  std::string dict = absl::StrFormat("{'descr': '%s', 'fortran_order': False, 'shape': %s, }",
                                     f4 ? "<f4" : "<f8", ShapeText(array.shape));
  // Pad with spaces so that the data starts on a 64-byte boundary; end with '\n'.
  size_t prefix = kMagicLen + 2 + 2;
  if (prefix + dict.size() + 1 > 65535) prefix = kMagicLen + 2 + 4;
  const size_t total = (prefix + dict.size() + 1 + 63) / 64 * 64;
  dict.append(total - prefix - dict.size() - 1, ' ');
  dict.push_back('\n');
  std::string out(kMagic, kMagicLen);
  const size_t hl = dict.size();
  if (prefix == 10) {
    out += {'\x01', '\x00', static_cast<char>(hl & 0xFF), static_cast<char>((hl >> 8) & 0xFF)};
  } else {
    out += {'\x02', '\x00', static_cast<char>(hl & 0xFF), static_cast<char>((hl >> 8) & 0xFF),
            static_cast<char>((hl >> 16) & 0xFF), static_cast<char>((hl >> 24) & 0xFF)};
  }
  out += dict;
  const size_t item = f4 ? 4 : 8;
  const size_t start = out.size();
  out.resize(start + array.data.size() * item);
  char* dst = out.data() + start;
  const bool swap = !HostIsLittleEndian();
  for (size_t i = 0; i < array.data.size(); ++i, dst += item) {
    if (f4) {
      const float v = static_cast<float>(array.data[i]);
      std::memcpy(dst, &v, 4);
    } else {
      std::memcpy(dst, &array.data[i], 8);
    }
    if (swap) std::reverse(dst, dst + item);
  }
  return out;
}

absl::StatusOr<std::string> ReadFileBytes(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in)
    return absl::NotFoundError(absl::StrFormat("cannot open '%s': %s", path, std::strerror(errno)));
  std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  if (in.bad()) return absl::DataLossError(absl::StrFormat("error reading '%s'", path));
  return bytes;
}

absl::Status WriteFileBytesAtomic(const std::string& path, std::string_view bytes) {
  return WriteFilePiecesAtomic(path, {bytes});
}

absl::Status WriteFilePiecesAtomic(const std::string& path, const std::vector<std::string_view>& pieces) {
  const std::string tmp = absl::StrCat(path, ".tmp-", ::getpid());
  std::FILE* f = std::fopen(tmp.c_str(), "wb");
  if (f == nullptr)
    return absl::PermissionDeniedError(
        absl::StrFormat("cannot write '%s': %s", path, std::strerror(errno)));
  bool wrote = true;
  for (std::string_view piece : pieces)
    wrote = wrote && std::fwrite(piece.data(), 1, piece.size(), f) == piece.size();
  const bool closed = std::fclose(f) == 0;
  if (!wrote || !closed) {
    std::remove(tmp.c_str());
    return absl::DataLossError(absl::StrFormat("error writing '%s'", path));
  }
  if (std::rename(tmp.c_str(), path.c_str()) != 0) {
    const int err = errno;
    std::remove(tmp.c_str());
    return absl::PermissionDeniedError(
        absl::StrFormat("cannot write '%s': %s", path, std::strerror(err)));
  }
  return absl::OkStatus();
}

absl::StatusOr<NpyArray> ReadNpyFile(const std::string& path) {
  absl::StatusOr<std::string> bytes = ReadFileBytes(path);
  if (!bytes.ok()) return bytes.status();
  return ParseNpy(*bytes, path);
}

absl::Status WriteNpyFile(const std::string& path, const NpyArray& array, NpyDtype dtype) {
  absl::StatusOr<std::string> bytes = SerializeNpy(array, dtype);
  if (!bytes.ok())
    return absl::Status(bytes.status().code(), absl::StrCat(path, ": ", bytes.status().message()));
  return WriteFileBytesAtomic(path, *bytes);
}

float HalfBitsToFloat(uint16_t bits) {
  const bool negative = (bits & 0x8000) != 0;
  const int exponent = (bits >> 10) & 0x1F;
  const uint32_t mantissa = bits & 0x3FF;
  float value;
  if (exponent == 0) {
    value = std::ldexp(static_cast<float>(mantissa), -24);  // zero or subnormal
  } else if (exponent == 31) {
    value = mantissa != 0 ? std::numeric_limits<float>::quiet_NaN()
                          : std::numeric_limits<float>::infinity();
  } else {
    const uint32_t f = (static_cast<uint32_t>(exponent - 15 + 127) << 23) | (mantissa << 13);
    std::memcpy(&value, &f, 4);
  }
  return negative ? -value : value;
}

float BFloat16BitsToFloat(uint16_t bits) {
  const uint32_t f = static_cast<uint32_t>(bits) << 16;
  float value;
  std::memcpy(&value, &f, 4);
  return value;
}

}  // namespace motionedit::io
