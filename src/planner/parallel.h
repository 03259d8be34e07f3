// Runs independent pieces of the planner's search (starts, subtree restarts) on threads.
#pragma once

#include <functional>

namespace hedge::internal {

// The thread count `num_threads` stands for: itself, or every hardware thread when 0.
int ThreadCount(int num_threads);

// Calls body(0..count-1) on up to `threads` threads, index i on thread i % threads. If a call
// throws, the rest of its thread's share is skipped, the other shares run to their end, and the
// first exception is rethrown here.
void ParallelFor(int count, int threads, const std::function<void(int)>& body);

}  // namespace hedge::internal
