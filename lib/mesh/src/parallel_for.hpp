// Per-point work on dp::parallel_for (dp/parallel.hpp), in blocks of 256
// points: one item per point would cost an atomic increment each.
#pragma once

#include <dp/parallel.hpp>

#include <algorithm>
#include <cstddef>

namespace dp::mesh_detail {

inline constexpr std::size_t k_block = 256;

// fn(begin, end) for the blocks [b * k_block, min(n, (b + 1) * k_block)), on
// threads >= 1 threads; fn must be safe to call from several threads at once.
template <class Fn>
void parallel_blocks(std::size_t n, int threads, const Fn& fn) {
  dp::parallel_for((n + k_block - 1) / k_block, unsigned(std::max(threads, 1)),
                   [&](std::size_t b) { fn(b * k_block, std::min(n, (b + 1) * k_block)); });
}

// threads >= 1; fn must be safe to call from several threads for distinct i.
template <class Fn>
void parallel_for(std::size_t n, int threads, const Fn& fn) {
  parallel_blocks(n, threads, [&](std::size_t begin, std::size_t end) {
    for (std::size_t i = begin; i < end; ++i) fn(i);
  });
}

} // namespace dp::mesh_detail
