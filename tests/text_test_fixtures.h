// Shared fixtures of the text tests: a hand-made CLIP vocabulary and merge
// list (ids and merges chosen by hand; text_test.cc derives the expected ids).
#ifndef MOTIONEDIT_TESTS_TEXT_TEST_FIXTURES_H_
#define MOTIONEDIT_TESTS_TEXT_TEST_FIXTURES_H_

namespace motionedit::text {

// Ids by hand: a token per merge result, the byte symbols used, the specials.
inline constexpr char kVocab[] = R"({
  "!": 0, ",</w>": 1, "h": 2, "e": 3, "l": 4, "o</w>": 5, "ll": 6, "he": 7,
  "llo</w>": 8, "hello</w>": 9, "w": 10, "o": 11, "r": 12, "d</w>": 13, "or": 14,
  "wor": 15, "ld</w>": 16, "world</w>": 17, "!</w>": 18, "!!</w>": 19, "d": 20,
  "n</w>": 21, "do": 22, "don</w>": 23, "'": 24, "t</w>": 25, "'t</w>": 26,
  "4</w>": 27, "2</w>": 28, "a": 29, "b": 30, "c</w>": 31, "bc</w>": 32, "ab": 33,
  "\u00c3": 34, "\u00bc": 35, "\u00c3\u00bc": 36, "r</w>": 37,
  "<|startoftext|>": 38, "<|endoftext|>": 39, "e</w>": 40, "x</w>": 41
})";

// Rank order matters: "b c</w>" (12) beats "a b" (13).
inline constexpr char kMerges[] =
    "#version: 0.2\n"
    "l l\n"                 // 0
    "h e\n"                 // 1
    "ll o</w>\n"            // 2
    "he llo</w>\n"          // 3
    "o r\n"                 // 4
    "w or\n"                // 5
    "l d</w>\n"             // 6
    "wor ld</w>\n"          // 7
    "! !</w>\n"             // 8
    "d o\n"                 // 9
    "do n</w>\n"            // 10
    "' t</w>\n"             // 11
    "b c</w>\n"             // 12
    "a b\n"                 // 13
    "\xC3\x83 \xC2\xBC\n";  // 14: "Ã ¼" (the bytes of "ü" through bytes_to_unicode)

}  // namespace motionedit::text

#endif  // MOTIONEDIT_TESTS_TEXT_TEST_FIXTURES_H_
