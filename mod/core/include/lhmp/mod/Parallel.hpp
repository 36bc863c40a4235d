#pragma once
// A small std::thread-based parallel loop. Deliberately not OpenMP: Debian's libgomp is not
// instrumented for ThreadSanitizer, and the work split must be deterministic for a thread count.

#include <algorithm>
#include <cstddef>
#include <exception>
#include <thread>
#include <vector>

#if defined(__linux__)
#include <sched.h>
#endif

namespace lhmp {

/// The number of worker threads for a request: threads ≥ 1 as given, 0 = all the cores this
/// process may run on (its CPU affinity on Linux: `taskset -c 0` gives 1, where
/// hardware_concurrency counted every core of the machine), else all hardware threads.
inline int resolveThreads(int threads) {
  if (threads > 0) return threads;
#if defined(__linux__)
  cpu_set_t set;
  CPU_ZERO(&set);
  if (sched_getaffinity(0, sizeof(set), &set) == 0) {
    const int n = CPU_COUNT(&set);
    if (n > 0) return n;
  }
#endif
  const unsigned hw = std::thread::hardware_concurrency();
  return hw == 0 ? 1 : static_cast<int>(hw);
}

/// Calls body(begin, end, thread_index) on contiguous chunks covering [0, n), one chunk per thread.
/// The split depends only on n and the thread count. The first exception thrown by a chunk is
/// rethrown after all threads have finished.
template <class Body>
void parallelChunks(std::size_t n, int threads, Body&& body) {
  const int t = std::max(
      1, std::min<int>(resolveThreads(threads), static_cast<int>(std::max<std::size_t>(n, 1))));
  if (t == 1 || n < 2) {
    body(std::size_t{0}, n, 0);
    return;
  }
  std::vector<std::thread> pool;
  std::vector<std::exception_ptr> errors(t);
  const std::size_t chunk = (n + t - 1) / t;
  for (int i = 0; i < t; ++i) {
    const std::size_t b = std::min(n, i * chunk);
    const std::size_t e = std::min(n, b + chunk);
    pool.emplace_back([&, b, e, i] {
      try {
        if (b < e) body(b, e, i);
      } catch (...) {
        errors[i] = std::current_exception();
      }
    });
  }
  for (auto& th : pool) th.join();
  for (auto& e : errors)
    if (e) std::rethrow_exception(e);
}

}  // namespace lhmp
