#pragma once
// A parallel loop over an index range on std::threads: contiguous chunks handed out dynamically,
// or in a fixed order for reductions that must not depend on the scheduling.
#include <algorithm>
#include <atomic>
#include <exception>
#include <mutex>
#include <thread>
#include <vector>

namespace md::util {

// `requested` threads, or all cores for 0.
inline int threadCount(int requested) {
  if (requested > 0) return requested;
  return static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
}

// parallelFor's chunk when none is given: about eight per thread.
inline int defaultChunk(int n, int threads) { return std::max(1, n / (std::max(1, threads) * 8)); }

// Runs fn(begin, end, thread) over [0, n) in contiguous chunks handed out dynamically, or with
// fixedOrder chunk j to thread j % threads, in order. Sums that thread t accumulates then do not
// depend on the scheduling (the fit is reproducible for a given thread count); the reductions
// that feed the fit (the basis Gram, the CV errors) use it.
template <typename Fn>
void parallelFor(int n, int threads, Fn fn, int chunk = 0, bool fixedOrder = false) {
  if (n <= 0) return;
  threads = std::max(1, std::min(threads, n));
  if (chunk <= 0) chunk = defaultChunk(n, threads);
  if (threads == 1) {
    fn(0, n, 0);
    return;
  }
  std::atomic<int> next{0};
  std::atomic<bool> failed{false};
  std::exception_ptr err;
  std::mutex errMutex;
  std::vector<std::thread> pool;
  for (int t = 0; t < threads; ++t) {
    pool.emplace_back([&, t] {
      try {
        for (long long j = t; !failed.load(); j += threads) {
          const long long b = fixedOrder ? j * chunk : next.fetch_add(chunk);
          if (b >= n) break;
          fn(static_cast<int>(b), static_cast<int>(std::min<long long>(n, b + chunk)), t);
        }
      } catch (...) {
        std::lock_guard lock(errMutex);
        if (!err) err = std::current_exception();
        failed.store(true);
      }
    });
  }
  for (auto& th : pool) th.join();
  if (err) std::rethrow_exception(err);
}

}  // namespace md::util
