// Deterministic parallel loops: work is split by index, so results written
// to per-index slots are identical whatever the thread count.
#pragma once

#include <cstddef>
#include <functional>

namespace hindsight {

/// Number of worker threads to use: `requested` if > 0, else the number of
/// hardware threads (at least 1).
int ResolveThreadCount(int requested);

/// Calls `body(index, worker)` for every index in [0, count) on `threads`
/// workers (worker in [0, threads)). Indices are handed out in increasing
/// order; each index runs at most once. An exception thrown by a body stops
/// the hand-out of new indices; once every worker has finished, the
/// exception of the lowest failing index is rethrown on the calling thread
/// (the same one whatever the thread count).
void ParallelFor(std::size_t count, int threads,
                 const std::function<void(std::size_t index, int worker)>& body);

}  // namespace hindsight
