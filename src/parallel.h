// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
// Runs independent tasks on a few threads. Private to src/: callers give each task its own
// output slot and merge the slots in index order afterwards, so results never depend on the
// number of threads or on scheduling.

#include <kerf/error.h>

#include "large_alloc.h"

#include <algorithm>
#include <atomic>
#include <cstddef>
#include <exception>
#include <mutex>
#include <optional>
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

/// Calls f(i, state) for every i in [0, n), on up to `threads` threads (the calling thread is
/// one of them; 0: one per hardware thread; fewer when the system will not start more), taking
/// indices in increasing order as threads free up. `state` is scratch made by init() once per
/// thread that runs a task (buffers a task would otherwise allocate afresh), never shared.
/// f must only write state of its own index. An exception thrown by a task (std::bad_alloc) is
/// rethrown here once every thread has stopped (the lowest index among those that threw).
template <class Init, class F>
void parallel_for(std::size_t n, unsigned threads, Init&& init, F&& f) {
  const std::size_t workers = std::min<std::size_t>(resolve_threads(threads), n);
  if (workers <= 1) {
    if (n == 0) return;
    auto state = init();
    for (std::size_t i = 0; i < n; ++i) f(i, state);
    return;
  }
  std::atomic<std::size_t> next{0};
  std::atomic<bool> stop{false};
  std::mutex m;
  std::exception_ptr error;
  std::size_t error_at = n;
  auto fail = [&](std::size_t i) {
    const std::lock_guard<std::mutex> lock(m);
    if (i < error_at) error = std::current_exception(), error_at = i;
    stop = true;
  };
  auto work = [&] {
    const CallScope arena;  // a started thread's tasks share an arena (src/large_alloc.h)
    std::size_t i = next.fetch_add(1);
    if (i >= n) return;
    try {
      auto state = init();
      for (; !stop.load(std::memory_order_relaxed) && i < n; i = next.fetch_add(1)) {
        try {
          f(i, state);
        } catch (...) {
          fail(i);
        }
      }
    } catch (...) {  // init() failed
      fail(i);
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

/// The same without per-thread state: f(i).
template <class F>
void parallel_for(std::size_t n, unsigned threads, F&& f) {
  struct None {};
  parallel_for(n, threads, [] { return None{}; }, [&](std::size_t i, None&) { f(i); });
}

/// parallel_for over tasks that may fail: f(i) returns std::optional<Error>. Returns the error
/// of the lowest index, if any, once every task has run: what a serial loop stopping at its
/// first error returns.
template <class F>
std::optional<Error> parallel_try(std::size_t n, unsigned threads, F&& f) {
  std::vector<std::optional<Error>> failed(n);
  parallel_for(n, threads, [&](std::size_t i) { failed[i] = f(i); });
  for (auto& e : failed)
    if (e) return std::move(e);
  return std::nullopt;
}

}  // namespace kerf::detail
