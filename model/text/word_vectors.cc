#include "model/text/word_vectors.h"

#include <algorithm>
#include <cstdlib>
#include <cstring>

#include "absl/strings/str_cat.h"
#include "model/io/safetensors.h"
#include "model/text/content_hash.h"
#include "model/text/unicode_text.h"

namespace motionedit::text {
namespace {

float HalfToFloat(uint16_t h) {
  const uint32_t sign = static_cast<uint32_t>(h & 0x8000) << 16;
  const uint32_t exp = (h >> 10) & 0x1F;
  uint32_t mant = h & 0x3FF;
  uint32_t bits;
  if (exp == 0) {
    if (mant == 0) {
      bits = sign;
    } else {  // subnormal: normalise
      int e = -1;
      do {
        ++e;
        mant <<= 1;
      } while ((mant & 0x400) == 0);
      bits = sign | static_cast<uint32_t>(127 - 15 - e) << 23 | (mant & 0x3FF) << 13;
    }
  } else if (exp == 0x1F) {
    bits = sign | 0x7F800000u | mant << 13;
  } else {
    bits = sign | (exp - 15 + 127) << 23 | mant << 13;
  }
  float f;
  std::memcpy(&f, &bits, sizeof(f));
  return f;
}

// Float -> half bits, round to nearest even (the converter's rounding).
uint16_t FloatToHalf(float f) {
  uint32_t b;
  std::memcpy(&b, &f, sizeof(b));
  const uint16_t sign = (b >> 16) & 0x8000;
  const int exp = (b >> 23) & 0xFF;
  uint32_t mant = b & 0x7FFFFF;
  if (exp == 0xFF) return sign | 0x7C00 | (mant ? 0x200 : 0);
  const int e = exp - 127 + 15;
  if (e >= 0x1F) return sign | 0x7C00;
  if (e <= 0) {
    if (e < -10) return sign;
    mant |= 0x800000;
    const int shift = 14 - e;
    uint32_t h = mant >> shift;
    const uint32_t rem = mant & ((1u << shift) - 1), half = 1u << (shift - 1);
    if (rem > half || (rem == half && (h & 1))) ++h;
    return sign | static_cast<uint16_t>(h);
  }
  uint32_t h = static_cast<uint32_t>(e) << 10 | mant >> 13;
  const uint32_t rem = mant & 0x1FFF;
  if (rem > 0x1000 || (rem == 0x1000 && (h & 1))) ++h;
  return sign | static_cast<uint16_t>(h);
}

std::string WordBlob(const std::vector<std::string>& words) {
  std::string blob;
  for (const std::string& w : words) {
    blob += w;
    blob.push_back('\0');
  }
  return blob;
}

std::string TableHash(int dim, const std::string& dtype, const std::string& blob,
                      const void* vectors, size_t bytes) {
  ContentHash h;
  h.UpdateField(kWordVectorsFormat);
  h.UpdateField(dtype);
  h.UpdateField(std::to_string(dim));
  h.Update(blob);
  h.Update(vectors, bytes);
  return h.Hex();
}

// 0..999 in words ("forty-five", "one", "hundred", "twenty").
std::vector<std::string> SpellNumber(int n) {
  static const char* kOnes[] = {"zero",    "one",     "two",       "three",    "four",
                                "five",    "six",     "seven",     "eight",    "nine",
                                "ten",     "eleven",  "twelve",    "thirteen", "fourteen",
                                "fifteen", "sixteen", "seventeen", "eighteen", "nineteen"};
  static const char* kTens[] = {"",      "",      "twenty",  "thirty", "forty",
                                "fifty", "sixty", "seventy", "eighty", "ninety"};
  std::vector<std::string> out;
  if (n >= 100) {
    out.push_back(kOnes[n / 100]);
    out.push_back("hundred");
    n %= 100;
    if (n == 0) return out;
  }
  if (n < 20) {
    out.push_back(kOnes[n]);
  } else {
    out.push_back(n % 10 ? absl::StrCat(kTens[n / 10], "-", kOnes[n % 10]) : kTens[n / 10]);
  }
  return out;
}

char32_t NormaliseChar(char32_t c) {
  switch (c) {
    case 0x2018:
    case 0x2019:
    case 0x02BC:
    case 0x0060:
    case 0x00B4:
      return '\'';
    case 0x2010:
    case 0x2011:
      return '-';
    default:
      return ToLower(c);
  }
}

bool IsWordChar(char32_t c) { return IsLetter(c) || IsDigit(c); }

}  // namespace

std::string DefaultWordVectorsPath() {
  const char* env = std::getenv("MOTIONEDIT_WORD_VECTORS");
  if (env && *env) return env;
  std::string cache;
  if (const char* xdg = std::getenv("XDG_CACHE_HOME"); xdg && *xdg) {
    cache = xdg;
  } else if (const char* home = std::getenv("HOME"); home && *home) {
    cache = absl::StrCat(home, "/.cache");
  } else {
    cache = ".cache";
  }
  return absl::StrCat(cache, "/motionedit/glove-100d.safetensors");
}

std::vector<std::string> SplitInstructionWords(std::string_view text) {
  std::vector<char32_t> t;
  for (char32_t c : DecodeUtf8(text)) t.push_back(NormaliseChar(c));
  std::vector<std::string> words;
  std::vector<char32_t> cur;
  for (size_t i = 0; i < t.size(); ++i) {
    const char32_t c = t[i];
    if (IsWordChar(c)) {
      cur.push_back(c);
      continue;
    }
    const bool joiner = (c == '\'' || c == '-') && !cur.empty() && IsWordChar(cur.back()) &&
                        i + 1 < t.size() && IsWordChar(t[i + 1]);
    if (joiner) {
      cur.push_back(c);
      continue;
    }
    if (!cur.empty()) words.push_back(EncodeUtf8(cur));
    cur.clear();
  }
  if (!cur.empty()) words.push_back(EncodeUtf8(cur));
  return words;
}

absl::StatusOr<std::shared_ptr<const WordVectorTable>> WordVectorTable::Load(
    const std::string& path) {
  absl::StatusOr<io::SafeTensorsFile> file = io::SafeTensorsFile::Load(path);
  if (!file.ok()) return file.status();
  const auto bad = [&](const std::string& what) {
    return absl::InvalidArgumentError(absl::StrCat("word-vector table ", path, ": ", what));
  };
  if (auto it = file->metadata().find("format");
      it != file->metadata().end() && it->second != kWordVectorsFormat)
    return bad(absl::StrCat("format '", it->second, "', expected '", kWordVectorsFormat, "'"));
  absl::StatusOr<const io::TensorData*> vectors = file->Get("vectors");
  if (!vectors.ok()) return vectors.status();
  absl::StatusOr<const io::TensorData*> words = file->Get("words");
  if (!words.ok()) return words.status();
  const io::TensorData& v = **vectors;
  const io::TensorData& w = **words;
  if (v.dtype != "F16" && v.dtype != "F32")
    return bad(absl::StrCat("tensor 'vectors' has dtype ", v.dtype, ", expected F16 or F32"));
  if (v.shape.size() != 2 || v.shape[1] <= 0)
    return bad("tensor 'vectors' must have shape [V, dim] with dim > 0");
  if (w.dtype != "U8" || w.shape.size() != 1)
    return bad("tensor 'words' must be U8 [N] (NUL-terminated words)");

  auto table = std::shared_ptr<WordVectorTable>(new WordVectorTable());
  table->source_ = path;
  table->dim_ = static_cast<int>(v.shape[1]);
  const std::string blob(w.bytes.begin(), w.bytes.end());
  if (!blob.empty() && blob.back() != '\0')
    return bad("tensor 'words' does not end with a NUL byte");
  for (size_t pos = 0; pos < blob.size();) {
    const size_t end = blob.find('\0', pos);
    table->words_.push_back(blob.substr(pos, end - pos));
    pos = end + 1;
  }
  if (static_cast<int64_t>(table->words_.size()) != v.shape[0])
    return bad(absl::StrCat("tensor 'words' holds ", table->words_.size(),
                            " words but 'vectors' has ", v.shape[0], " rows"));
  table->f16_ = v.dtype == "F16";
  if (table->f16_) {
    table->half_.resize(v.bytes.size() / 2);
    std::memcpy(table->half_.data(), v.bytes.data(), v.bytes.size());  // little-endian host
  } else {
    table->floats_.resize(v.bytes.size() / 4);
    std::memcpy(table->floats_.data(), v.bytes.data(), v.bytes.size());
  }
  table->content_hash_ = TableHash(table->dim_, v.dtype, blob, v.bytes.data(), v.bytes.size());
  for (int i = 0; i < table->size(); ++i) {
    const std::string& word = table->words_[i];
    if (word.empty()) return bad(absl::StrCat("word #", i, " is empty"));
    if (!table->index_.emplace(word, i).second)
      return bad(absl::StrCat("word '", word, "' appears twice"));
  }
  return std::shared_ptr<const WordVectorTable>(std::move(table));
}

absl::StatusOr<std::shared_ptr<const WordVectorTable>> WordVectorTable::FromVectors(
    std::vector<std::string> words, std::vector<float> vectors, int dim, std::string source) {
  if (dim <= 0) return absl::InvalidArgumentError(absl::StrCat(source, ": dim must be > 0"));
  if (vectors.size() != words.size() * static_cast<size_t>(dim))
    return absl::InvalidArgumentError(absl::StrCat(source, ": ", words.size(), " words x ", dim,
                                                   " needs ", words.size() * dim, " floats, got ",
                                                   vectors.size()));
  auto table = std::shared_ptr<WordVectorTable>(new WordVectorTable());
  table->source_ = std::move(source);
  table->dim_ = dim;
  table->words_ = std::move(words);
  table->floats_ = std::move(vectors);
  for (int i = 0; i < table->size(); ++i) {
    const std::string& word = table->words_[i];
    if (word.empty() || word.find('\0') != std::string::npos)
      return absl::InvalidArgumentError(
          absl::StrCat(table->source_, ": word #", i, " is empty or contains NUL"));
    if (!table->index_.emplace(word, i).second)
      return absl::InvalidArgumentError(
          absl::StrCat(table->source_, ": word '", word, "' appears twice"));
  }
  table->content_hash_ = TableHash(dim, "F32", WordBlob(table->words_), table->floats_.data(),
                                   table->floats_.size() * sizeof(float));
  return std::shared_ptr<const WordVectorTable>(std::move(table));
}

int WordVectorTable::Find(std::string_view word) const {
  auto it = index_.find(word);
  return it == index_.end() ? kUnknownWord : it->second;
}

void WordVectorTable::CopyRow(int row, float* out) const {
  if (row == kUnknownWord) {
    std::fill(out, out + dim_, 0.0f);
    return;
  }
  const size_t base = static_cast<size_t>(row) * dim_;
  if (f16_) {
    for (int d = 0; d < dim_; ++d) out[d] = HalfToFloat(half_[base + d]);
  } else {
    std::memcpy(out, floats_.data() + base, dim_ * sizeof(float));
  }
}

void WordVectorTable::Resolve(const std::string& candidate, std::vector<WordToken>* out) const {
  if (const int row = Find(candidate); row != kUnknownWord) {
    out->push_back({candidate, row});
    return;
  }
  if (candidate.find('-') == std::string::npos) {
    ResolveNoHyphen(candidate, out);
    return;
  }
  size_t pos = 0;
  while (pos <= candidate.size()) {
    size_t end = candidate.find('-', pos);
    if (end == std::string::npos) end = candidate.size();
    if (end > pos) Resolve(candidate.substr(pos, end - pos), out);
    pos = end + 1;
  }
}

void WordVectorTable::ResolveNoHyphen(const std::string& part, std::vector<WordToken>* out) const {
  if (const int row = Find(part); row != kUnknownWord) {
    out->push_back({part, row});
    return;
  }
  if (part.find('\'') != std::string::npos) {
    const auto ends_with = [&](std::string_view s) {
      return part.size() > s.size() && part.compare(part.size() - s.size(), s.size(), s) == 0;
    };
    if (ends_with("n't")) {
      std::string stem = part.substr(0, part.size() - 3);
      if (stem == "ca") stem = "can";
      if (stem == "wo") stem = "will";
      if (stem == "sha") stem = "shall";
      Resolve(stem, out);
      Resolve("not", out);
      return;
    }
    static const std::pair<const char*, const char*> kClitics[] = {
        {"'s", ""},      {"'re", "are"}, {"'ve", "have"},
        {"'ll", "will"}, {"'m", "am"},   {"'d", "would"}};
    for (const auto& [suffix, expansion] : kClitics) {
      if (ends_with(suffix)) {
        Resolve(part.substr(0, part.size() - std::strlen(suffix)), out);
        if (*expansion) Resolve(expansion, out);
        return;
      }
    }
    std::string plain;
    for (char c : part)
      if (c != '\'') plain.push_back(c);
    if (!plain.empty()) Resolve(plain, out);
    return;
  }
  const bool digits = !part.empty() && part.find_first_not_of("0123456789") == std::string::npos;
  if (digits) {
    const size_t nz = part.find_first_not_of('0');
    const std::string value = nz == std::string::npos ? "0" : part.substr(nz);
    if (value.size() <= 3) {
      for (const std::string& w : SpellNumber(std::stoi(value))) Resolve(w, out);
      return;
    }
  }
  out->push_back({part, kUnknownWord});
}

absl::StatusOr<std::vector<WordToken>> WordVectorTable::Tokenize(std::string_view text,
                                                                 int max_words) const {
  if (max_words < 1)
    return absl::InvalidArgumentError(absl::StrCat("max_words must be >= 1, got ", max_words));
  std::vector<WordToken> out;
  for (const std::string& candidate : SplitInstructionWords(text)) {
    Resolve(candidate, &out);
    if (static_cast<int>(out.size()) >= max_words) break;
  }
  if (out.empty())
    return absl::InvalidArgumentError(
        absl::StrCat("instruction '", std::string(text), "' has no words after normalisation"));
  if (static_cast<int>(out.size()) > max_words) out.resize(max_words);
  return out;
}

absl::Status WriteWordVectorTable(const std::string& path, const std::vector<std::string>& words,
                                  const std::vector<float>& vectors, int dim,
                                  const std::string& dtype) {
  if (dim <= 0 || vectors.size() != words.size() * static_cast<size_t>(dim))
    return absl::InvalidArgumentError(
        absl::StrCat(path, ": vectors must hold ", words.size(), " x ", dim, " floats"));
  const int64_t v = static_cast<int64_t>(words.size());
  io::TensorMap tensors;
  if (dtype == "F32") {
    tensors["vectors"] = io::TensorData::FromFloats({v, dim}, vectors);
  } else if (dtype == "F16") {
    io::TensorData t;
    t.dtype = "F16";
    t.shape = {v, dim};
    t.bytes.resize(vectors.size() * 2);
    for (size_t i = 0; i < vectors.size(); ++i) {
      const uint16_t h = FloatToHalf(vectors[i]);
      std::memcpy(&t.bytes[2 * i], &h, 2);  // little-endian host
    }
    tensors["vectors"] = std::move(t);
  } else {
    return absl::InvalidArgumentError(absl::StrCat(path, ": dtype must be F16 or F32"));
  }
  const std::string blob = WordBlob(words);
  tensors["words"] = io::TensorData::FromUint8s({static_cast<int64_t>(blob.size())},
                                                    std::vector<uint8_t>(blob.begin(), blob.end()));
  return io::WriteSafeTensors(
      path, tensors,
      {{"format", kWordVectorsFormat}, {"count", std::to_string(v)}, {"dim", std::to_string(dim)}});
}

}  // namespace motionedit::text
