#include "model/text/unicode_text.h"

namespace motionedit::text {
namespace {

constexpr char32_t kReplacement = 0xFFFD;

bool InRange(char32_t c, char32_t lo, char32_t hi) { return c >= lo && c <= hi; }

// Ranges above U+007F that are neither letters nor digits (punctuation,
// symbols, controls, combining marks): an approximation of the complement of
// \p{L} and \p{N} good enough for tokenising instructions.
bool IsNonLetterRange(char32_t c) {
  if (c < 0x80) return false;
  if (c <= 0x9F) return true;                                    // C1 controls
  if (c <= 0xBF) return !(c == 0xAA || c == 0xB5 || c == 0xBA);  // Latin-1 symbols
  if (c == 0xD7 || c == 0xF7) return true;                       // x and division sign
  if (InRange(c, 0x0300, 0x036F)) return true;                   // combining marks
  if (c == 0x037E || c == 0x0387) return true;                   // Greek punctuation
  if (InRange(c, 0x055A, 0x055F) || c == 0x0589) return true;    // Armenian
  if (c == 0x060C || c == 0x061B || c == 0x061F || InRange(c, 0x066A, 0x066D)) return true;
  if (InRange(c, 0x0964, 0x0965)) return true;  // Devanagari danda
  if (InRange(c, 0x2000, 0x2BFF)) return true;  // punctuation, currency, symbols, arrows, math
  if (InRange(c, 0x2E00, 0x2E7F)) return true;  // supplemental punct.
  if (InRange(c, 0x3000, 0x3004) || InRange(c, 0x3008, 0x3020) || c == 0x3030) return true;
  if (InRange(c, 0xD800, 0xF8FF)) return true;  // surrogates, private use
  if (InRange(c, 0xFE00, 0xFE0F) || InRange(c, 0xFE10, 0xFE1F)) return true;
  if (InRange(c, 0xFE20, 0xFE6F)) return true;                                // marks, small forms
  if (InRange(c, 0xFF01, 0xFF0F) || InRange(c, 0xFF1A, 0xFF20)) return true;  // full-width punct.
  if (InRange(c, 0xFF3B, 0xFF40) || InRange(c, 0xFF5B, 0xFF65)) return true;
  if (InRange(c, 0xFFE0, 0xFFFF)) return true;    // specials, U+FFFD
  if (InRange(c, 0x1F000, 0x1FAFF)) return true;  // emoji and pictographs
  if (InRange(c, 0xE0000, 0xE007F)) return true;  // tags
  return false;
}

}  // namespace

std::vector<char32_t> DecodeUtf8(std::string_view text) {
  std::vector<char32_t> out;
  out.reserve(text.size());
  size_t i = 0;
  while (i < text.size()) {
    const unsigned char b = static_cast<unsigned char>(text[i]);
    int extra = 0;
    char32_t c = 0;
    if (b < 0x80) {
      c = b;
    } else if ((b & 0xE0) == 0xC0 && b >= 0xC2) {
      extra = 1;
      c = b & 0x1F;
    } else if ((b & 0xF0) == 0xE0) {
      extra = 2;
      c = b & 0x0F;
    } else if ((b & 0xF8) == 0xF0 && b <= 0xF4) {
      extra = 3;
      c = b & 0x07;
    } else {
      out.push_back(kReplacement);
      ++i;
      continue;
    }
    bool ok = i + static_cast<size_t>(extra) < text.size();
    for (int k = 1; ok && k <= extra; ++k) {
      const unsigned char t = static_cast<unsigned char>(text[i + k]);
      if ((t & 0xC0) != 0x80)
        ok = false;
      else
        c = (c << 6) | (t & 0x3F);
    }
    // Reject overlong forms, surrogates and values beyond U+10FFFF.
    if (ok && ((extra == 2 && c < 0x800) || (extra == 3 && (c < 0x10000 || c > 0x10FFFF)) ||
               InRange(c, 0xD800, 0xDFFF)))
      ok = false;
    if (!ok) {
      out.push_back(kReplacement);
      ++i;
      continue;
    }
    out.push_back(c);
    i += extra + 1;
  }
  return out;
}

void AppendUtf8(char32_t c, std::string* out) {
  if (c > 0x10FFFF || InRange(c, 0xD800, 0xDFFF)) c = kReplacement;
  if (c < 0x80) {
    out->push_back(static_cast<char>(c));
  } else if (c < 0x800) {
    out->push_back(static_cast<char>(0xC0 | (c >> 6)));
    out->push_back(static_cast<char>(0x80 | (c & 0x3F)));
  } else if (c < 0x10000) {
    out->push_back(static_cast<char>(0xE0 | (c >> 12)));
    out->push_back(static_cast<char>(0x80 | ((c >> 6) & 0x3F)));
    out->push_back(static_cast<char>(0x80 | (c & 0x3F)));
  } else {
    out->push_back(static_cast<char>(0xF0 | (c >> 18)));
    out->push_back(static_cast<char>(0x80 | ((c >> 12) & 0x3F)));
    out->push_back(static_cast<char>(0x80 | ((c >> 6) & 0x3F)));
    out->push_back(static_cast<char>(0x80 | (c & 0x3F)));
  }
}

std::string EncodeUtf8(const std::vector<char32_t>& chars) {
  std::string out;
  out.reserve(chars.size());
  for (char32_t c : chars) AppendUtf8(c, &out);
  return out;
}

bool IsSpace(char32_t c) {
  return (c >= 0x09 && c <= 0x0D) || (c >= 0x1C && c <= 0x20) || c == 0x85 || c == 0xA0 ||
         c == 0x1680 || InRange(c, 0x2000, 0x200A) || c == 0x2028 || c == 0x2029 || c == 0x202F ||
         c == 0x205F || c == 0x3000;
}

bool IsDigit(char32_t c) {
  return InRange(c, '0', '9') || c == 0xB2 || c == 0xB3 || c == 0xB9 || InRange(c, 0xBC, 0xBE) ||
         InRange(c, 0x0660, 0x0669) || InRange(c, 0x06F0, 0x06F9) || InRange(c, 0x0966, 0x096F) ||
         c == 0x2070 || InRange(c, 0x2074, 0x2079) || InRange(c, 0x2080, 0x2089) ||
         InRange(c, 0x2150, 0x2189) || InRange(c, 0x2460, 0x249B) || InRange(c, 0xFF10, 0xFF19);
}

bool IsLetter(char32_t c) {
  if (c < 0x80) return InRange(c, 'a', 'z') || InRange(c, 'A', 'Z');
  return !IsSpace(c) && !IsDigit(c) && !IsNonLetterRange(c);
}

char32_t ToLower(char32_t c) {
  if (c < 0x80) return InRange(c, 'A', 'Z') ? c + 32 : c;
  if (InRange(c, 0xC0, 0xDE) && c != 0xD7) return c + 0x20;  // Latin-1
  if (InRange(c, 0x0100, 0x017F)) {                          // Latin Extended-A
    if (c == 0x0130) return 'i';
    if (c == 0x0178) return 0xFF;
    if (InRange(c, 0x0100, 0x0137) || InRange(c, 0x014A, 0x0177)) return c | 1;
    if (InRange(c, 0x0139, 0x0148) || InRange(c, 0x0179, 0x017E)) return (c & 1) ? c + 1 : c;
    return c;
  }
  if (InRange(c, 0x0391, 0x03A9) && c != 0x03A2) return c + 0x20;  // Greek
  if (c == 0x0386) return 0x03AC;
  if (InRange(c, 0x0388, 0x038A)) return c + 0x25;
  if (c == 0x038C) return 0x03CC;
  if (InRange(c, 0x038E, 0x038F)) return c + 0x3F;
  if (InRange(c, 0x0410, 0x042F)) return c + 0x20;  // Cyrillic
  if (InRange(c, 0x0400, 0x040F)) return c + 0x50;
  if (InRange(c, 0xFF21, 0xFF3A)) return c + 0x20;  // full-width Latin
  return c;
}

}  // namespace motionedit::text
