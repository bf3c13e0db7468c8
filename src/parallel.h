// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
// Runs independent tasks on a few threads. Private to src/: callers give each task its own
// output slot and merge the slots in index order afterwards, so results never depend on the
// number of threads or on scheduling.

#include <algorithm>
#include <atomic>
#include <cstddef>
#include <exception>
#include <mutex>
#include <system_error>
#include <thread>
#include <vector>

namespace kerf::detail {

/// The thread count a `threads` option asks for: 0 means one per hardware thread; at most
/// kMaxThreads (an absurd request must not exhaust the system).
inline constexpr unsigned kMaxThreads = 256;
inline unsigned resolve_threads(unsigned threads) {
  if (threads == 0) threads = std::thread::hardware_concurrency();
  return std::clamp(threads, 1u, kMaxThreads);
}

/// Calls f(i) for every i in [0, n), on up to `threads` threads (the calling thread is one of
/// them; 0: one per hardware thread; fewer when the system will not start more), taking
/// indices in increasing order as threads free up.
/// f must only write state of its own index. An exception thrown by a task (std::bad_alloc) is
/// rethrown here once every thread has stopped (the lowest index among those that threw).
template <class F>
void parallel_for(std::size_t n, unsigned threads, F&& f) {
  const std::size_t workers = std::min<std::size_t>(resolve_threads(threads), n);
  if (workers <= 1) {
    for (std::size_t i = 0; i < n; ++i) f(i);
    return;
  }
  std::atomic<std::size_t> next{0};
  std::atomic<bool> stop{false};
  std::mutex m;
  std::exception_ptr error;
  std::size_t error_at = n;
  auto work = [&] {
    for (std::size_t i; !stop.load(std::memory_order_relaxed) && (i = next.fetch_add(1)) < n;) {
      try {
        f(i);
      } catch (...) {
        const std::lock_guard<std::mutex> lock(m);
        if (i < error_at) error = std::current_exception(), error_at = i;
        stop = true;
      }
    }
  };
  std::vector<std::thread> pool;
  pool.reserve(workers - 1);
  for (std::size_t k = 1; k < workers; ++k) {
    try {
      pool.emplace_back(work);
    } catch (const std::system_error&) {  // no more threads to be had: go on with those started
      break;
    }
  }
  work();
  for (auto& t : pool) t.join();
  if (error) std::rethrow_exception(error);
}

}  // namespace kerf::detail
