// Small UTF-8 helpers shared by the two tokenizers (plain C++, no tables from
// the Unicode database): decoding, an approximate letter/digit/space
// classification and lower-casing that are exact for ASCII and cover the
// common European scripts (Latin-1, Latin Extended-A, Greek, Cyrillic). The
// approximation is documented in docs/text.md. Pure functions; thread-safe.
#ifndef MOTIONEDIT_MODEL_TEXT_UNICODE_TEXT_H_
#define MOTIONEDIT_MODEL_TEXT_UNICODE_TEXT_H_

#include <string>
#include <string_view>
#include <vector>

namespace motionedit::text {

// Decodes UTF-8 into code points; an invalid byte decodes to U+FFFD (one per byte).
std::vector<char32_t> DecodeUtf8(std::string_view text);
// Appends the UTF-8 encoding of `c` (U+FFFD for values beyond U+10FFFF or surrogates).
void AppendUtf8(char32_t c, std::string* out);
std::string EncodeUtf8(const std::vector<char32_t>& chars);

// Python's str.isspace() for the characters that matter here: ASCII
// whitespace, U+0085, U+00A0, U+1680, U+2000..U+200A, U+2028/9, U+202F,
// U+205F, U+3000.
bool IsSpace(char32_t c);
// \p{N}: ASCII digits, superscripts and vulgar fractions of Latin-1, other
// scripts' decimal digits in the common blocks (Arabic-Indic, Devanagari,
// full-width).
bool IsDigit(char32_t c);
// \p{L}: ASCII letters and, above U+007F, everything that is neither space,
// digit nor a known punctuation/symbol range (Latin-1 symbols, General
// Punctuation, currency, arrows/math/box symbols, CJK punctuation, emoji, ...).
bool IsLetter(char32_t c);
// Lower-case mapping for ASCII, Latin-1, Latin Extended-A, Greek and Cyrillic;
// other characters unchanged.
char32_t ToLower(char32_t c);

}  // namespace motionedit::text

#endif  // MOTIONEDIT_MODEL_TEXT_UNICODE_TEXT_H_
