#include "model/text/clip_tokenizer.h"

#include <algorithm>
#include <climits>
#include <fstream>
#include <sstream>
#include <unordered_set>

#include <nlohmann/json.hpp>

#include "absl/strings/str_cat.h"
#include "model/text/unicode_text.h"

namespace motionedit::text {
namespace {

// CLIP uses the first 49152 - 256 - 2 merges of its BPE file.
constexpr int kMaxMerges = 49152 - 256 - 2;

absl::StatusOr<std::string> ReadFile(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return absl::NotFoundError(absl::StrCat("cannot open ", path));
  std::ostringstream s;
  s << in.rdbuf();
  if (in.bad()) return absl::DataLossError(absl::StrCat("cannot read ", path));
  return s.str();
}

bool IsContraction(const std::vector<char32_t>& t, size_t i, size_t* len) {
  if (t[i] != '\'' || i + 1 >= t.size()) return false;
  const char32_t a = t[i + 1];
  const char32_t b = i + 2 < t.size() ? t[i + 2] : 0;
  if (a == 's' || a == 't' || a == 'm' || a == 'd') {
    *len = 2;
    return true;
  }
  if ((a == 'r' && b == 'e') || (a == 'v' && b == 'e') || (a == 'l' && b == 'l')) {
    *len = 3;
    return true;
  }
  return false;
}

}  // namespace

std::string ClipByteToUnicode(unsigned char byte) {
  const auto printable = [](int b) {
    return (b >= '!' && b <= '~') || (b >= 0xA1 && b <= 0xAC) || (b >= 0xAE && b <= 0xFF);
  };
  char32_t code = byte;
  if (!printable(byte)) {
    int n = 0;
    for (int b = 0; b < byte; ++b)
      if (!printable(b)) ++n;
    code = 256 + n;
  }
  std::string out;
  AppendUtf8(code, &out);
  return out;
}

absl::StatusOr<ClipTokenizer> ClipTokenizer::Load(const std::string& vocab_json_path,
                                                  const std::string& merges_txt_path,
                                                  int max_tokens) {
  absl::StatusOr<std::string> vocab = ReadFile(vocab_json_path);
  if (!vocab.ok()) return vocab.status();
  absl::StatusOr<std::string> merges = ReadFile(merges_txt_path);
  if (!merges.ok()) return merges.status();
  return FromStrings(*vocab, *merges, max_tokens, vocab_json_path, merges_txt_path);
}

absl::StatusOr<ClipTokenizer> ClipTokenizer::FromStrings(std::string_view vocab_json,
                                                         std::string_view merges_txt,
                                                         int max_tokens,
                                                         const std::string& vocab_name,
                                                         const std::string& merges_name) {
  if (max_tokens < 2)
    return absl::InvalidArgumentError(
        absl::StrCat("CLIP tokenizer: max_tokens must be >= 2, got ", max_tokens));
  ClipTokenizer tok;
  tok.max_tokens_ = max_tokens;

  nlohmann::json vocab;
  try {
    vocab = nlohmann::json::parse(vocab_json.begin(), vocab_json.end());
  } catch (const nlohmann::json::parse_error& e) {
    return absl::InvalidArgumentError(absl::StrCat(vocab_name, ": invalid JSON: ", e.what()));
  }
  if (!vocab.is_object())
    return absl::InvalidArgumentError(
        absl::StrCat(vocab_name, ": expected a JSON object {token: id}"));
  std::unordered_set<int> ids;
  for (auto it = vocab.begin(); it != vocab.end(); ++it) {
    if (!it.value().is_number_integer() || it.value().get<int64_t>() < 0 ||
        it.value().get<int64_t>() >= INT_MAX)
      return absl::InvalidArgumentError(absl::StrCat(vocab_name, ": token '", it.key(), "' has id ",
                                                     it.value().dump(),
                                                     ", expected a non-negative integer"));
    const int id = it.value().get<int>();
    if (!ids.insert(id).second)
      return absl::InvalidArgumentError(
          absl::StrCat(vocab_name, ": id ", id, " is used twice (token '", it.key(), "')"));
    tok.vocab_.emplace(it.key(), id);
    tok.vocab_size_ = std::max(tok.vocab_size_, id + 1);
  }
  for (const char* special : {kClipBos, kClipEos})
    if (!tok.vocab_.count(special))
      return absl::InvalidArgumentError(
          absl::StrCat(vocab_name, ": missing the special token ", special));
  tok.bos_id_ = tok.vocab_.at(kClipBos);
  tok.eos_id_ = tok.vocab_.at(kClipEos);

  size_t pos = 0;
  int line_no = 0;
  while (pos < merges_txt.size() && tok.num_merges() < kMaxMerges) {
    size_t end = merges_txt.find('\n', pos);
    if (end == std::string_view::npos) end = merges_txt.size();
    std::string line(merges_txt.substr(pos, end - pos));
    pos = end + 1;
    ++line_no;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    if (line_no == 1 && line.substr(0, 8) == "#version") continue;
    if (line.empty()) continue;
    const size_t sp = line.find(' ');
    if (sp == std::string::npos || sp == 0 || sp + 1 == line.size() ||
        line.find(' ', sp + 1) != std::string::npos)
      return absl::InvalidArgumentError(
          absl::StrCat(merges_name, ":", line_no,
                       ": expected two symbols separated by one space, got '", line, "'"));
    const std::string merged = absl::StrCat(line.substr(0, sp), line.substr(sp + 1));
    if (!tok.vocab_.count(merged))
      return absl::InvalidArgumentError(absl::StrCat(merges_name, ":", line_no, ": merge '", line,
                                                     "' makes '", merged, "', which ", vocab_name,
                                                     " does not contain"));
    tok.ranks_.emplace(line, tok.num_merges());
  }
  return tok;
}

std::vector<std::string> ClipTokenizer::PreTokenize(std::string_view text) {
  // Normalise: whitespace runs -> one space, trimmed, lower-cased.
  std::vector<char32_t> t;
  for (char32_t c : DecodeUtf8(text)) {
    if (IsSpace(c)) {
      if (!t.empty() && t.back() != ' ') t.push_back(' ');
    } else {
      t.push_back(ToLower(c));
    }
  }
  if (!t.empty() && t.back() == ' ') t.pop_back();

  std::vector<std::string> pieces;
  size_t i = 0;
  while (i < t.size()) {
    const char32_t c = t[i];
    size_t end = i + 1;
    size_t len = 0;
    if (c == ' ') {
      ++i;
      continue;
    } else if (IsContraction(t, i, &len)) {
      end = i + len;
    } else if (IsLetter(c)) {
      while (end < t.size() && IsLetter(t[end])) ++end;
    } else if (IsDigit(c)) {
      // One digit per piece, as CLIP's [\p{N}].
    } else {
      while (end < t.size() && t[end] != ' ' && !IsLetter(t[end]) && !IsDigit(t[end])) ++end;
    }
    pieces.push_back(EncodeUtf8(std::vector<char32_t>(t.begin() + i, t.begin() + end)));
    i = end;
  }
  return pieces;
}

std::vector<std::string> ClipTokenizer::Bpe(std::string_view piece) const {
  std::vector<std::string> word;
  for (char b : piece) word.push_back(ClipByteToUnicode(static_cast<unsigned char>(b)));
  if (word.empty()) return word;
  word.back() += "</w>";
  while (word.size() > 1) {
    int best_rank = INT_MAX;
    size_t best = 0;
    for (size_t k = 0; k + 1 < word.size(); ++k) {
      auto it = ranks_.find(absl::StrCat(word[k], " ", word[k + 1]));
      if (it != ranks_.end() && it->second < best_rank) {
        best_rank = it->second;
        best = k;
      }
    }
    if (best_rank == INT_MAX) break;
    // Merge every occurrence of the best pair, left to right.
    const std::string first = word[best], second = word[best + 1];
    std::vector<std::string> merged;
    merged.reserve(word.size());
    for (size_t k = 0; k < word.size();) {
      if (k + 1 < word.size() && word[k] == first && word[k + 1] == second) {
        merged.push_back(first + second);
        k += 2;
      } else {
        merged.push_back(word[k]);
        ++k;
      }
    }
    word.swap(merged);
  }
  return word;
}

absl::StatusOr<std::vector<int>> ClipTokenizer::EncodeWords(std::string_view text) const {
  std::vector<int> ids;
  for (const std::string& piece : PreTokenize(text)) {
    for (const std::string& symbol : Bpe(piece)) {
      auto it = vocab_.find(symbol);
      if (it == vocab_.end())
        return absl::InvalidArgumentError(absl::StrCat(
            "CLIP tokenizer: the vocabulary has no token '", symbol, "' (in '", piece, "')"));
      ids.push_back(it->second);
    }
  }
  return ids;
}

absl::StatusOr<ClipTokens> ClipTokenizer::Encode(std::string_view text) const {
  absl::StatusOr<std::vector<int>> words = EncodeWords(text);
  if (!words.ok()) return words.status();
  const size_t keep = std::min(words->size(), static_cast<size_t>(max_tokens_ - 2));
  ClipTokens out;
  out.ids.reserve(max_tokens_);
  out.ids.push_back(bos_id_);
  out.ids.insert(out.ids.end(), words->begin(), words->begin() + keep);
  out.eot_index = static_cast<int>(out.ids.size());
  out.ids.push_back(eos_id_);
  out.ids.resize(max_tokens_, 0);
  return out;
}

}  // namespace motionedit::text
