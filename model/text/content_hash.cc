#include "model/text/content_hash.h"

#include <cstdio>

namespace motionedit::text {

void ContentHash::Update(const void* data, size_t size) {
  const unsigned char* p = static_cast<const unsigned char*>(data);
  uint64_t h = state_;
  for (size_t i = 0; i < size; ++i) {
    h ^= p[i];
    h *= 1099511628211ull;
  }
  state_ = h;
}

void ContentHash::Update(std::string_view bytes) { Update(bytes.data(), bytes.size()); }

void ContentHash::UpdateField(std::string_view field) {
  Update(field);
  const char nul = 0;
  Update(&nul, 1);
}

std::string ContentHash::Hex() const {
  char buf[32];
  std::snprintf(buf, sizeof(buf), "fnv1a64:%016llx", static_cast<unsigned long long>(state_));
  return buf;
}

}  // namespace motionedit::text
