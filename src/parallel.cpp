// TBB wrapper: fixed-grain chunking with simple_partitioner, so chunking never depends on threads.
#include "ao/core/parallel.h"

#include <tbb/blocked_range.h>
#include <tbb/global_control.h>
#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>

#include <algorithm>
#include <thread>

#include "ao/core/error.h"

namespace ao {

std::int64_t ChunkCount(std::int64_t begin, std::int64_t end, std::int64_t grain) {
  AO_CHECK(grain >= 1);
  return end <= begin ? 0 : (end - begin + grain - 1) / grain;
}

void ParallelFor(std::int64_t begin, std::int64_t end, std::int64_t grain,
                 const std::function<void(std::int64_t, std::int64_t)>& body) {
  const std::int64_t chunks = ChunkCount(begin, end, grain);
  if (chunks == 0) return;
  if (chunks == 1) {
    body(begin, end);
    return;
  }
  // Iterate over chunk indices with grain 1 so each task is exactly one fixed chunk.
  tbb::parallel_for(
      tbb::blocked_range<std::int64_t>(0, chunks, 1),
      [&](const tbb::blocked_range<std::int64_t>& r) {
        for (std::int64_t c = r.begin(); c != r.end(); ++c) {
          const std::int64_t b = begin + c * grain;
          body(b, std::min(end, b + grain));
        }
      },
      tbb::simple_partitioner());
}

void RunWithThreads(int threads, const std::function<void()>& fn) {
  AO_CHECK(threads >= 1);
  tbb::global_control limit(tbb::global_control::max_allowed_parallelism, std::size_t(threads));
  tbb::task_arena arena(threads);
  arena.execute(fn);
}

int DefaultThreadCount() { return std::max(1, int(std::thread::hardware_concurrency())); }

}  // namespace ao
