// The CPU chunk planner and the engine's worker pool (denoise_plan.h,
// worker_pool.h). The engine's determinism across chunkings is in
// engine_test.cc (ChunkingTest).
#include <atomic>
#include <stdexcept>

#include "gtest/gtest.h"
#include "model/engine/denoise_plan.h"
#include "model/engine/worker_pool.h"

namespace motionedit::engine {
namespace {

TEST(DenoisePlanTest, PadsToTheQuantumAndSizesChunksToTheCache) {
  EXPECT_EQ(PadLength(0), 8);
  EXPECT_EQ(PadLength(1), 8);
  EXPECT_EQ(PadLength(8), 8);
  EXPECT_EQ(PadLength(120), 120);  // a 4-second edit pads nothing
  EXPECT_EQ(PadLength(121), 128);
  // The bundled model: 2 heads, 120 + 1 + 120 tokens: 465 KB of scores a row, one row a chunk.
  EXPECT_EQ(ChunkRows(2, 241), 1);
  // Short sequences share a chunk: 2 x 49^2 x 4 B = 19 KB a row.
  EXPECT_EQ(ChunkRows(2, 49), 27);
  EXPECT_EQ(ChunkRows(8, 4000), 1);  // never zero
}

TEST(DenoisePlanTest, GroupsRowsByPaddedLengthsInFirstSeenOrder) {
  // cond, target: rows 0, 2, 4 pad to (128, 64); 1 and 3 to (8, 64); 5 to (128, 120).
  const std::vector<PlanRow> rows = {{121, 60}, {1, 60}, {125, 57}, {1, 64}, {128, 64}, {121, 120}};
  std::vector<Chunk> chunks = PlanChunks(rows, 2, 2);
  ASSERT_EQ(chunks.size(), 4u);
  EXPECT_EQ(chunks[0].rows, (std::vector<int>{0, 2}));
  EXPECT_EQ(chunks[1].rows, (std::vector<int>{4}));
  EXPECT_EQ(chunks[2].rows, (std::vector<int>{1, 3}));
  EXPECT_EQ(chunks[3].rows, (std::vector<int>{5}));
  EXPECT_EQ(chunks[0].cond_pad, 128);
  EXPECT_EQ(chunks[0].target_pad, 64);
  EXPECT_EQ(chunks[2].cond_pad, 8);
  EXPECT_EQ(chunks[3].target_pad, 120);
  // Automatic sizing: the short (8 + 1 + 64) rows fit many to a chunk, the long ones one each.
  chunks = PlanChunks(rows, 2);
  ASSERT_EQ(chunks.size(), 5u);
  EXPECT_EQ(chunks[3].rows, (std::vector<int>{1, 3}));
}

TEST(WorkerPoolTest, RunsEveryTaskAndRethrowsTheFirstError) {
  for (int threads : {1, 2, 4}) {
    WorkerPool pool(threads);
    EXPECT_EQ(pool.threads(), threads);
    for (int round = 0; round < 20; ++round) {
      std::atomic<int> sum{0};
      std::vector<std::function<void()>> tasks;
      for (int i = 1; i <= 10; ++i) tasks.push_back([&sum, i] { sum += i; });
      pool.Run(tasks);
      EXPECT_EQ(sum.load(), 55);
    }
    std::atomic<int> ran{0};
    std::vector<std::function<void()>> failing = {[&] { ++ran; }, [&] { ++ran; throw std::runtime_error("chunk 2"); },
                                                  [&] { ++ran; }};
    try {
      pool.Run(failing);
      ADD_FAILURE() << "no exception";
    } catch (const std::runtime_error& e) {
      EXPECT_STREQ(e.what(), "chunk 2");
    }
    EXPECT_EQ(ran.load(), 3);  // the others still ran
    std::vector<std::function<void()>> none;
    pool.Run(none);
  }
}

}  // namespace
}  // namespace motionedit::engine
