#include "planner/parallel.h"

#include <algorithm>
#include <exception>
#include <map>
#include <memory>
#include <mutex>
#include <thread>

#include <unistd.h>

#include <unsupported/Eigen/CXX11/ThreadPool>

namespace hedge::internal {
namespace {

// A pool of `workers` threads kept for the process: the subtree search calls ParallelFor for
// every node it restarts, and a fresh pair of threads each time was 14,135 thread creations
// and a tenth of the CPU time at 6 robots x 4 checkpoints. No spinning: idle workers sleep
// instead of burning the CPU time the benchmarks count. A forked child (Python
// multiprocessing) has none of its parent's threads, so it makes its own pool.
Eigen::ThreadPool* PoolOf(int workers) {
  static std::mutex mutex;
  static std::map<int, std::unique_ptr<Eigen::ThreadPool>>* pools = nullptr;
  static pid_t owner = 0;
  std::lock_guard<std::mutex> lock(mutex);
  if (pools == nullptr || owner != getpid()) {
    // The parent's pools are left as they are (their threads are gone in the child).
    pools = new std::map<int, std::unique_ptr<Eigen::ThreadPool>>();
    owner = getpid();
  }
  std::unique_ptr<Eigen::ThreadPool>& pool = (*pools)[workers];
  if (!pool) pool = std::make_unique<Eigen::ThreadPool>(workers, /*allow_spinning=*/false);
  return pool.get();
}

}  // namespace

int ThreadCount(int num_threads) {
  if (num_threads > 0) return num_threads;
  return std::max(1u, std::thread::hardware_concurrency());
}

void ParallelFor(int count, int threads, const std::function<void(int)>& body) {
  threads = std::max(1, std::min(threads, count));
  // The first exception of any share, rethrown here once every share has ended: thrown on a
  // worker it would terminate the process, and thrown on the caller before the wait it would
  // leave the workers running on this frame.
  std::mutex failed_mutex;
  std::exception_ptr failed;
  auto share = [&](int t) {
    try {
      for (int i = t; i < count; i += threads) body(i);
    } catch (...) {
      std::lock_guard<std::mutex> lock(failed_mutex);
      if (!failed) failed = std::current_exception();
    }
  };
  Eigen::ThreadPool* pool = threads == 1 ? nullptr : PoolOf(threads - 1);
  // On one of the pool's own workers (a nested call) the shares run here: waiting for the
  // pool from inside it could wait for ever.
  if (pool == nullptr || pool->CurrentThreadId() != -1) {
    for (int t = 0; t < threads; ++t) share(t);
  } else {
    Eigen::Barrier done(static_cast<unsigned>(threads - 1));
    for (int t = 1; t < threads; ++t) {
      pool->Schedule([&share, &done, t] {
        share(t);
        done.Notify();
      });
    }
    share(0);  // the caller takes the first share
    done.Wait();
  }
  if (failed) std::rethrow_exception(failed);
}

}  // namespace hedge::internal
