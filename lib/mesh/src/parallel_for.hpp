// Per-point work on dp::parallel_for (dp/parallel.hpp), in blocks of 256
// points: one item per point would cost an atomic increment each.
#pragma once

#include <dp/parallel.hpp>

#include <algorithm>
#include <cstddef>

namespace dp::mesh_detail {

// threads >= 1; fn must be safe to call from several threads for distinct i.
template <class Fn>
void parallel_for(std::size_t n, int threads, const Fn& fn) {
  constexpr std::size_t block = 256;
  dp::parallel_for((n + block - 1) / block, unsigned(std::max(threads, 1)), [&](std::size_t b) {
    for (std::size_t i = b * block; i < std::min(n, (b + 1) * block); ++i) fn(i);
  });
}

} // namespace dp::mesh_detail
