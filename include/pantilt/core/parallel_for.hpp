/// @file parallel_for.hpp
/// Runs work(0) .. work(count - 1) on a few threads (std::thread only): the first exception
/// (of a work item or of progress) stops the rest and is rethrown in the caller; progress(done, count), when given, is called
/// after each item under a lock, so it may print.
#pragma once

#include <algorithm>
#include <atomic>
#include <cstddef>
#include <exception>
#include <functional>
#include <mutex>
#include <thread>
#include <vector>

namespace pantilt {

/// `threads` 0: one per core.
inline void parallel_for(std::size_t count, unsigned threads, const std::function<void(std::size_t)>& work,
                         const std::function<void(int, int)>& progress = {}) {
  std::atomic<std::size_t> next{0};
  std::atomic<int> done{0};
  std::mutex mutex;
  std::exception_ptr failure;
  const auto worker = [&]() {
    for (std::size_t k = next++; k < count; k = next++) {
      try {
        work(k);
        const int finished = ++done;
        if (progress) {
          const std::lock_guard<std::mutex> lock(mutex);
          progress(finished, int(count));  // may throw to stop the rest (a cancelled run)
        }
      } catch (...) {
        const std::lock_guard<std::mutex> lock(mutex);
        if (!failure) failure = std::current_exception();
        next = count;
      }
    }
  };
  const unsigned wanted = threads > 0 ? threads : std::max(1u, std::thread::hardware_concurrency());
  std::vector<std::thread> pool;
  for (unsigned t = 1; t < std::min<std::size_t>(wanted, count); ++t) pool.emplace_back(worker);
  worker();
  for (std::thread& t : pool) t.join();
  if (failure) std::rethrow_exception(failure);
}

}  // namespace pantilt
