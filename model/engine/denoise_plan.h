// How the CPU engine splits one step's denoiser rows into forwards
// (docs/engine.md "CPU chunks"). Torch-free and pure; thread-safe.
//
// Every row is padded to canonical lengths that depend on the row alone
// (PadLength), never on what else is batched; with the
// denoiser's per-sample linears run a sample at a time (Denoise's rowwise),
// a row's result is then bit-identical whatever the chunking and thread count. Rows of
// equal padded lengths form a group; a group is cut into chunks small enough
// that a chunk's attention scores stay in the core's cache (ChunkRows), which
// keeps the per-row cost flat as the batch grows; chunks then run on the
// engine's worker threads.
#ifndef MOTIONEDIT_MODEL_ENGINE_DENOISE_PLAN_H_
#define MOTIONEDIT_MODEL_ENGINE_DENOISE_PLAN_H_

#include <cstdint>
#include <vector>

namespace motionedit::engine {

// Rows whose lengths round to the same multiple of kPadQuantum share a chunk
// (a small quantum wastes little on padding; a large one groups more rows).
inline constexpr int64_t kPadQuantum = 8;
inline constexpr int64_t kChunkCacheBytes = 512 << 10;  // attention scores per chunk: a 512 KiB L2 per core

// A target of `len` frames or a condition of `len` tokens padded: a
// multiple of kPadQuantum (>= 1 quantum).
int64_t PadLength(int64_t len);

// Rows per forward so that one layer's attention scores (heads x seq^2
// floats per row) fit in `cache_bytes`; at least 1.
int ChunkRows(int heads, int64_t seq_len, int64_t cache_bytes = kChunkCacheBytes);

struct PlanRow {
  int64_t cond_len = 0;    // condition tokens (already padded or not: padded here)
  int64_t target_len = 0;  // target frames
};

struct Chunk {
  std::vector<int> rows;  // indices into the planned rows, in input order
  int64_t cond_pad = 0, target_pad = 0;
};

// Groups rows by padded (condition, target) length and cuts each group into
// chunks of at most `max_rows` rows (0 = ChunkRows for the group's sequence
// of cond_pad + 1 + target_pad tokens with `heads` heads). Chunks come in the
// order of their groups' first rows.
std::vector<Chunk> PlanChunks(const std::vector<PlanRow>& rows, int heads, int max_rows = 0);

}  // namespace motionedit::engine

#endif  // MOTIONEDIT_MODEL_ENGINE_DENOISE_PLAN_H_
