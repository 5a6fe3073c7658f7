#include "model/motion/bvh_tokens.h"

#include <cctype>
#include <cmath>

#include "absl/strings/numbers.h"
#include "absl/strings/str_format.h"

namespace motionedit::motion {

BvhTokens::BvhTokens(std::string_view text, std::string_view source) : source_(source) {
  int line = 1;
  size_t i = 0;
  while (i < text.size()) {
    const char ch = text[i];
    if (ch == '\n') ++line;
    if (std::isspace(static_cast<unsigned char>(ch))) {
      ++i;
      continue;
    }
    size_t j = i;
    while (j < text.size() && !std::isspace(static_cast<unsigned char>(text[j]))) ++j;
    tokens_.push_back({text.substr(i, j - i), line});
    i = j;
  }
}

absl::Status BvhTokens::Error(std::string_view what) const {
  const int line = pos_ < tokens_.size() ? tokens_[pos_].line : (tokens_.empty() ? 1 : tokens_.back().line);
  return absl::InvalidArgumentError(absl::StrFormat("%s:%d: %s", source_, line, what));
}

absl::Status BvhTokens::Expect(std::string_view word) {
  if (Peek() != word)
    return Error(AtEnd() ? absl::StrFormat("unexpected end of file, expected '%s'", word)
                         : absl::StrFormat("expected '%s', found '%s'", word, Peek()));
  ++pos_;
  return absl::OkStatus();
}

absl::Status BvhTokens::NextNumber(double* out) {
  if (AtEnd()) return Error("unexpected end of file, expected a number");
  if (!absl::SimpleAtod(absl::string_view(Peek().data(), Peek().size()), out) || !std::isfinite(*out))
    return Error(absl::StrFormat("'%s' is not a finite number", Peek()));
  ++pos_;
  return absl::OkStatus();
}

absl::Status BvhTokens::NextInt(int* out) {
  if (AtEnd() || !absl::SimpleAtoi(absl::string_view(Peek().data(), Peek().size()), out))
    return Error(absl::StrFormat("expected an integer, found '%s'", Peek()));
  ++pos_;
  return absl::OkStatus();
}

absl::Status BvhTokens::NextVec3(Vec3* v) {
  if (absl::Status s = NextNumber(&v->x); !s.ok()) return s;
  if (absl::Status s = NextNumber(&v->y); !s.ok()) return s;
  return NextNumber(&v->z);
}

bool BvhTokens::ParseChannel(std::string_view c, BvhChannel* out) {
  if (c == "Xposition") *out = BvhChannel::kXpos;
  else if (c == "Yposition") *out = BvhChannel::kYpos;
  else if (c == "Zposition") *out = BvhChannel::kZpos;
  else if (c == "Xrotation") *out = BvhChannel::kXrot;
  else if (c == "Yrotation") *out = BvhChannel::kYrot;
  else if (c == "Zrotation") *out = BvhChannel::kZrot;
  else return false;
  return true;
}

}  // namespace motionedit::motion
