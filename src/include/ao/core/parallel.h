// The one wrapper over TBB. Work is split by count with a fixed grain (simple_partitioner), never
// by thread count, so results never depend on the schedule. No raw tbb:: in other modules.
#pragma once

#include <cstdint>
#include <functional>

namespace ao {

// Calls body(begin, end) on disjoint chunks of [begin, end) of at most `grain` items each,
// possibly in parallel. Chunk boundaries are multiples of `grain` from `begin`, whatever the
// thread count. `body` must not throw.
void ParallelFor(std::int64_t begin, std::int64_t end, std::int64_t grain,
                 const std::function<void(std::int64_t, std::int64_t)>& body);

// Number of chunks ParallelFor makes for this range and grain; chunk i covers
// [begin + i*grain, min(end, begin + (i+1)*grain)). For per-chunk partial sums.
std::int64_t ChunkCount(std::int64_t begin, std::int64_t end, std::int64_t grain);

// Runs `fn` with at most `threads` worker threads (>= 1): sets both tbb::global_control and a
// task_arena, as a 2-core machine otherwise caps an 8-thread arena at 2. Only main() and tests
// call this.
void RunWithThreads(int threads, const std::function<void()>& fn);

// Hardware threads available to this process.
int DefaultThreadCount();

}  // namespace ao
