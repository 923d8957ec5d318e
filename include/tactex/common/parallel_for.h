#pragma once

#include <algorithm>
#include <atomic>
#include <exception>
#include <mutex>
#include <thread>
#include <vector>

namespace tactex {

/// Calls fn(begin, end, worker) over chunks of [0, n) on `num_threads` threads (the caller's
/// thread is worker 0). Chunks are handed out dynamically, so each item must be computed
/// independently of the others for the result not to depend on the thread count. The first
/// exception thrown by any worker is rethrown after all have stopped.
template <typename Fn>
void ParallelFor(int n, int num_threads, int chunk, Fn&& fn) {
  if (n <= 0) return;
  chunk = std::max(1, chunk);
  num_threads = std::clamp(num_threads, 1, (n + chunk - 1) / chunk);
  if (num_threads == 1) {
    fn(0, n, 0);
    return;
  }
  std::atomic<int> next{0};
  std::atomic<bool> failed{false};
  std::exception_ptr error;
  std::mutex error_mutex;
  const auto work = [&](int worker) {
    try {
      while (!failed.load(std::memory_order_relaxed)) {
        const int begin = next.fetch_add(chunk);
        if (begin >= n) break;
        fn(begin, std::min(n, begin + chunk), worker);
      }
    } catch (...) {
      const std::lock_guard<std::mutex> lock(error_mutex);
      if (!error) error = std::current_exception();
      failed = true;
    }
  };
  std::vector<std::thread> threads;
  threads.reserve(num_threads - 1);
  for (int worker = 1; worker < num_threads; ++worker) threads.emplace_back(work, worker);
  work(0);
  for (std::thread& thread : threads) thread.join();
  if (error) std::rethrow_exception(error);
}

}  // namespace tactex
