// Runs fn(i) for i in [0, n) on a number of threads, in blocks taken in turn.
#pragma once

#include <algorithm>
#include <atomic>
#include <cstddef>
#include <thread>
#include <vector>

namespace dp::mesh_detail {

// threads >= 1; fn must be safe to call from several threads for distinct i.
template <class Fn>
void parallel_for(std::size_t n, int threads, const Fn& fn) {
  constexpr std::size_t block = 256;
  std::atomic<std::size_t> next{0};
  auto work = [&] {
    for (std::size_t b; (b = next.fetch_add(block)) < n;)
      for (std::size_t i = b; i < std::min(n, b + block); ++i) fn(i);
  };
  std::vector<std::jthread> pool;
  for (int t = 1; t < threads; ++t) pool.emplace_back(work);
  work();
}

} // namespace dp::mesh_detail
