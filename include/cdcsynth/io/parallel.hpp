#pragma once
// The one thread pool of cdcsynth: independent items spread over worker threads.
#include <cstddef>
#include <functional>

namespace cdcsynth {

/// Calls fn(i) for every i in [0, n) on min(threads, n) threads (the calling thread is one of
/// them; threads < 1 counts as 1), taking the next item as each thread becomes free. Items
/// must be independent, so the results do not depend on `threads`. When calls throw, every
/// item still runs and the exception of the lowest such i is rethrown after all have ended.
void parallel_for(std::size_t n, int threads, const std::function<void(std::size_t)>& fn);

}  // namespace cdcsynth
