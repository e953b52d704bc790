// ParallelFor splits by count with a fixed grain, whatever the thread count.
#include "ao/core/parallel.h"

#include <gtest/gtest.h>

#include <mutex>
#include <set>
#include <utility>

namespace ao {
namespace {

std::set<std::pair<std::int64_t, std::int64_t>> Chunks(int threads) {
  std::set<std::pair<std::int64_t, std::int64_t>> chunks;
  std::mutex m;
  RunWithThreads(threads, [&] {
    ParallelFor(3, 1000, 64, [&](std::int64_t b, std::int64_t e) {
      std::lock_guard lock(m);
      chunks.insert({b, e});
    });
  });
  return chunks;
}

TEST(Parallel, ChunksAreTheSameForAnyThreadCount) {
  const auto one = Chunks(1);
  EXPECT_EQ(one.size(), std::size_t(ChunkCount(3, 1000, 64)));
  EXPECT_EQ(one.begin()->first, 3);
  EXPECT_EQ(one.rbegin()->second, 1000);
  EXPECT_EQ(Chunks(3), one);
  EXPECT_EQ(Chunks(8), one);
}

TEST(Parallel, EmptyRangeCallsNothing) {
  int calls = 0;
  ParallelFor(5, 5, 8, [&](std::int64_t, std::int64_t) { ++calls; });
  EXPECT_EQ(calls, 0);
}

}  // namespace
}  // namespace ao
