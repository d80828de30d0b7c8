// Fork-join over independent work items on std::jthread: the items' results
// go to slots the caller owns, one per item, so the outcome does not depend on
// the number of threads or on which thread ran which item.
#pragma once

#include <algorithm>
#include <atomic>
#include <cstddef>
#include <cstdlib>
#include <thread>
#include <utility>
#include <vector>

namespace dp {

// Threads for parallel work: DP_THREADS from the environment when it is a
// number >= 1 (DP_THREADS=1 gives the serial, one-thread figures the
// benchmarks quote), else the hardware's concurrency, at least 1.
inline unsigned default_thread_count() {
  if (const char* env = std::getenv("DP_THREADS")) {
    const long n = std::strtol(env, nullptr, 10);
    if (n >= 1) return unsigned(n);
  }
  const unsigned h = std::thread::hardware_concurrency();
  return h ? h : 1;
}

// Calls fn(i) once for every i in [0, count), on up to `threads` threads (the
// caller's among them; items are handed out one at a time, so uneven items
// balance). fn must be safe to run concurrently for different i. Returns when
// every call has returned. on_item(done) runs on the calling thread only,
// after each item it ran itself, with the number of items handed out so far:
// for progress reports, which need not be thread-safe.
template <class Fn, class OnItem>
void parallel_for(std::size_t count, unsigned threads, Fn&& fn, OnItem&& on_item) {
  std::atomic<std::size_t> next{0};
  auto work = [&] {
    for (std::size_t i; (i = next.fetch_add(1, std::memory_order_relaxed)) < count;) fn(i);
  };
  {
    std::vector<std::jthread> helpers;
    const std::size_t extra = std::min<std::size_t>(threads ? threads - 1 : 0, count ? count - 1 : 0);
    for (std::size_t t = 0; t < extra; ++t) helpers.emplace_back(work);
    for (std::size_t i; (i = next.fetch_add(1, std::memory_order_relaxed)) < count;) {
      fn(i);
      on_item(std::min(next.load(std::memory_order_relaxed), count));
    }
  } // the helpers join here
}

template <class Fn>
void parallel_for(std::size_t count, unsigned threads, Fn&& fn) {
  parallel_for(count, threads, std::forward<Fn>(fn), [](std::size_t) {});
}

} // namespace dp
