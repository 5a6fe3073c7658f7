#include "model/engine/denoise_plan.h"

#include <algorithm>
#include <map>
#include <utility>

namespace motionedit::engine {

int64_t PadLength(int64_t len) { return std::max<int64_t>(1, (len + kPadQuantum - 1) / kPadQuantum) * kPadQuantum; }

int ChunkRows(int heads, int64_t seq_len, int64_t cache_bytes) {
  const double per_row = static_cast<double>(std::max(1, heads)) * static_cast<double>(seq_len) *
                         static_cast<double>(seq_len) * sizeof(float);
  return std::max(1, static_cast<int>(static_cast<double>(cache_bytes) / per_row));
}

std::vector<Chunk> PlanChunks(const std::vector<PlanRow>& rows, int heads, int max_rows) {
  std::vector<std::pair<int64_t, int64_t>> order;  // group keys by first appearance
  std::map<std::pair<int64_t, int64_t>, std::vector<int>> groups;
  for (size_t i = 0; i < rows.size(); ++i) {
    const std::pair<int64_t, int64_t> key{PadLength(rows[i].cond_len), PadLength(rows[i].target_len)};
    auto [it, fresh] = groups.try_emplace(key);
    if (fresh) order.push_back(key);
    it->second.push_back(static_cast<int>(i));
  }
  std::vector<Chunk> chunks;
  for (const auto& key : order) {
    const std::vector<int>& members = groups[key];
    const int per = max_rows > 0 ? max_rows : ChunkRows(heads, key.first + 1 + key.second);
    for (size_t start = 0; start < members.size(); start += per) {
      Chunk c;
      c.cond_pad = key.first;
      c.target_pad = key.second;
      c.rows.assign(members.begin() + start, members.begin() + std::min(members.size(), start + per));
      chunks.push_back(std::move(c));
    }
  }
  return chunks;
}

}  // namespace motionedit::engine
