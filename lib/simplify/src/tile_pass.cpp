#include "tile_pass.hpp"

#include "pruning.hpp"
#include "spatial_hash.hpp"
#include "witness_grid.hpp"

#include <glm/geometric.hpp>

#include <algorithm>
#include <cmath>
#include <memory>
#include <span>
#include <string>
#include <type_traits>

namespace dp::detail {
namespace {

static_assert(std::is_trivially_default_constructible_v<Witness>, "WitnessLists leaves witnesses uninitialised");

// Every witness in one flat array, each DP's owned witnesses a singly linked
// list through it (head, tail, next). Pruning hands witnesses to neighbours by
// relinking, so nothing is allocated per DP and nothing moves; appending at the
// tail keeps the order a DP meets its witnesses in (which the "same coverer as
// the last" shortcut of try_prune depends on) what it was with a vector per DP.
// Witness k of DP p's cell starts at index p * per_dp + k, so a DP's first
// witnesses lie together in memory; each link sits beside its witness (32 B,
// two a cache line), so walking a list touches one line a witness, not two.
class WitnessLists {
public:
  static constexpr std::uint32_t k_none = UINT32_MAX;
  // The witness and link arrays are left uninitialised (every slot is
  // written before it is read): zeroing them cost a tenth of simplification.
  WitnessLists(std::size_t dps, std::size_t per_dp)
      : per_dp_(per_dp), nodes_(new Node[dps * per_dp]), head_(dps, k_none), tail_(dps, k_none) {}
  // Slot k (< per_dp) of DP p's cell; fill it before link_initial().
  Witness& slot(std::uint32_t p, std::size_t k) { return nodes_[p * per_dp_ + k].witness; }
  // Gives every DP the per_dp witnesses of its cell, in slot order.
  void link_initial() {
    for (std::uint32_t p = 0; p < head_.size(); ++p) {
      const std::uint32_t first = std::uint32_t(p * per_dp_);
      for (std::uint32_t k = 0; k + 1 < per_dp_; ++k) nodes_[first + k].next = first + k + 1;
      nodes_[first + per_dp_ - 1].next = k_none;
      head_[p] = first;
      tail_[p] = first + std::uint32_t(per_dp_ - 1);
    }
  }
  const Witness& at(std::uint32_t w) const { return nodes_[w].witness; }
  std::uint32_t head(std::uint32_t p) const { return head_[p]; }
  std::uint32_t next(std::uint32_t w) const { return nodes_[w].next; }
  // Appends witness w (not in any list) to p's list.
  void append(std::uint32_t p, std::uint32_t w) {
    nodes_[w].next = k_none;
    if (tail_[p] == k_none) head_[p] = w;
    else nodes_[tail_[p]].next = w;
    tail_[p] = w;
  }
  void clear(std::uint32_t p) { head_[p] = tail_[p] = k_none; }

private:
  struct Node {
    Witness witness;
    std::uint32_t next;
  };
  static_assert(sizeof(Node) == 32);
  std::size_t per_dp_;
  std::unique_ptr<Node[]> nodes_;
  std::vector<std::uint32_t> head_, tail_;
};

// A neighbour and its squared distance, kept so trimming a list to the
// nearest never revisits the DPs themselves.
struct Neighbour {
  std::uint32_t id;
  float distance2;
};

// Neighbour lists in one flat table of fixed capacity per DP: neighbouring
// DPs' lists sit near each other in memory and nothing is allocated per list.
class NeighbourTable {
public:
  NeighbourTable(std::size_t n, std::size_t capacity) : capacity_(capacity), count_(n, 0), slots_(n * capacity) {}
  std::span<Neighbour> of(std::uint32_t p) { return {slots_.data() + p * capacity_, count_[p]}; }
  std::span<const Neighbour> of(std::uint32_t p) const { return {slots_.data() + p * capacity_, count_[p]}; }
  bool full(std::uint32_t p) const { return count_[p] == capacity_; }
  void push(std::uint32_t p, Neighbour n) { slots_[p * capacity_ + count_[p]++] = n; }
  void clear(std::uint32_t p) { count_[p] = 0; }
  // Keeps the entries for which keep() holds, then at most `limit` of them, the nearest.
  template <class Keep>
  void trim(std::uint32_t p, Keep&& keep, std::size_t limit) {
    Neighbour* first = slots_.data() + p * capacity_;
    Neighbour* last = std::remove_if(first, first + count_[p], [&](const Neighbour& n) { return !keep(n.id); });
    if (std::size_t(last - first) > limit) {
      std::nth_element(first, first + limit, last,
                       [](const Neighbour& a, const Neighbour& b) { return a.distance2 < b.distance2; });
      last = first + limit;
    }
    count_[p] = std::uint32_t(last - first);
  }

private:
  std::size_t capacity_;
  std::vector<std::uint32_t> count_;
  std::vector<Neighbour> slots_;
};

// The greedy pruning on one tile, in tile-local DP ids (blocks in order, each
// u-major): for a tile of whole patches that is the sampled order itself, so a
// model that fits one tile is simplified exactly as a single pass would.
class TileSimplifier {
public:
  TileSimplifier(const TileContext& ctx, const Tile& tile)
      : ctx_(ctx), tile_(tile), global_(tile_dp_ids(ctx.sampled, tile)), n_(std::uint32_t(global_.size())),
        nbrs_(n_, 2 * std::size_t(ctx.params.max_neighbours)),
        owned_(n_, std::size_t(ctx.params.witness_density) * std::size_t(ctx.params.witness_density)), alive_(n_, 1),
        mark_(n_, 0) {
    dps_.reserve(n_);
    cov_.reserve(n_);
    for (std::uint32_t id : global_) {
      dps_.push_back(ctx.sampled.dps[id]);
      cov_.push_back(make_coverer(dps_.back(), ctx.tol));
    }
    std::uint32_t first = 0;
    for (const TileBlock& b : tile.blocks) {
      block_first_.push_back(first);
      first += b.rows * b.cols;
    }
  }

  Status place_witnesses() {
    const std::size_t d = std::size_t(ctx_.params.witness_density), g = std::size_t(ctx_.sampled.grid);
    std::vector<SurfaceSample> scratch;
    for (std::size_t b = 0; b < tile_.blocks.size(); ++b) {
      const TileBlock& blk = tile_.blocks[b];
      const std::uint32_t first = block_first_[b];
      Status st = for_each_witness(ctx_.model.patches[blk.patch], g, d, ctx_.sampled.flipped, blk.i0, blk.j0,
                                   blk.rows, blk.cols, scratch,
                                   [&](std::size_t i, std::size_t j, std::size_t k, const Witness& w) {
                                     const std::uint32_t p = first + std::uint32_t(i * blk.cols + j);
                                     owned_.slot(p, k) = w;
                                     cell_radius_ = std::max(cell_radius_, glm::length(w.sample.position - dps_[p].position));
                                   });
      if (!st) return make_error(st.error().code, "patch " + std::to_string(blk.patch) + ": " + st.error().message);
    }
    owned_.link_initial();
    return {};
  }

  void build_neighbours() {
    for (std::size_t b = 0; b < tile_.blocks.size(); ++b) {
      const std::uint32_t rows = tile_.blocks[b].rows, cols = tile_.blocks[b].cols, base = block_first_[b];
      for (std::uint32_t i = 0; i < rows; ++i)
        for (std::uint32_t j = 0; j < cols; ++j)
          for (int di = -1; di <= 1; ++di)
            for (int dj = -1; dj <= 1; ++dj) {
              const std::int64_t ii = std::int64_t(i) + di, jj = std::int64_t(j) + dj;
              if ((di == 0 && dj == 0) || ii < 0 || jj < 0 || ii >= rows || jj >= cols) continue;
              link(base + i * cols + j, base + std::uint32_t(ii) * cols + std::uint32_t(jj));
            }
    }
    if (ctx_.params.across_patches && tile_.blocks.size() > 1) link_block_borders();
  }

  // A witness a DP does not cover from the start is a hole of the sampling;
  // hand it to a neighbour that covers it, or count it.
  void settle_initial_owners() {
    for (std::uint32_t p = 0; p < n_; ++p) {
      std::uint32_t w = owned_.head(p);
      owned_.clear(p);
      while (w != WitnessLists::k_none) {
        const std::uint32_t after = owned_.next(w);
        const Witness& x = owned_.at(w);
        if (!covers(cov_[p], x.sample, ctx_.tol, x.margin) && hand_over(p, w)) {
          w = after;
          continue;
        }
        owned_.append(p, w);
        w = after;
      }
    }
    // Appended after every DP is settled, as the per-DP vectors did.
    for (auto [q, w] : orphans_moved_) owned_.append(q, w);
    orphans_moved_.clear();
    orphans_moved_.shrink_to_fit();
  }

  void run(TileOutcome& out) {
    std::vector<double> keys(n_);
    for (std::uint32_t p = 0; p < n_; ++p) keys[p] = redundancy(p);
    IndexedMaxHeap heap(keys);
    std::vector<std::pair<std::uint32_t, std::uint32_t>> moves; // (new owner, witness)
    while (!heap.empty()) {
      const std::uint32_t p = heap.pop();
      if (!try_prune(p, moves)) continue; // kept for good: it never returns to the heap
      owned_.clear(p);
      for (auto [q, w] : moves) owned_.append(q, w);
      alive_[p] = 0;
      out.pruned.push_back(global_[p]);
      inherit_neighbours(p, heap);
      nbrs_.clear(p);
    }
    for (std::uint32_t p = 0; p < n_; ++p)
      if (alive_[p]) out.kept.push_back(global_[p]);
    out.uncovered = uncovered_;
    out.cell_radius = cell_radius_;
  }

private:
  const SimplifyParams& params() const { return ctx_.params; }

  double redundancy(std::uint32_t p) const {
    double worst = 0.0;
    for (const Neighbour& q : nbrs_.of(p))
      if (alive_[q.id]) worst = std::max(worst, dissimilarity(dps_[p], dps_[q.id], ctx_.k0));
    return -worst;
  }

  // A witness p does not cover goes to the first neighbour that does, after
  // every DP is settled; false (p keeps it, and it counts as uncovered) when
  // no neighbour covers it either.
  bool hand_over(std::uint32_t p, std::uint32_t w) {
    const Witness& x = owned_.at(w);
    for (const Neighbour& q : nbrs_.of(p))
      if (covers(cov_[q.id], x.sample, ctx_.tol, x.margin)) {
        orphans_moved_.emplace_back(q.id, w);
        return true;
      }
    ++uncovered_;
    return false;
  }

  bool try_prune(std::uint32_t p, std::vector<std::pair<std::uint32_t, std::uint32_t>>& moves) {
    moves.clear();
    std::uint32_t last = UINT32_MAX; // neighbouring witnesses tend to share a coverer
    for (std::uint32_t k = owned_.head(p); k != WitnessLists::k_none; k = owned_.next(k)) {
      const Witness& w = owned_.at(k);
      if (last != UINT32_MAX && covers(cov_[last], w.sample, ctx_.tol, w.margin)) {
        moves.emplace_back(last, k);
        continue;
      }
      last = UINT32_MAX;
      for (const Neighbour& q : nbrs_.of(p))
        if (alive_[q.id] && covers(cov_[q.id], w.sample, ctx_.tol, w.margin)) {
          last = q.id;
          break;
        }
      if (last == UINT32_MAX) return false;
      moves.emplace_back(last, k);
    }
    return true;
  }

  // p's neighbours take over its neighbour list. A neighbour's redundancy
  // can only fall by what it gains (its key becomes the smaller of the old key
  // and minus its largest dissimilarity to a new neighbour), which costs O(K)
  // instead of re-keying over the whole list.
  void inherit_neighbours(std::uint32_t p, IndexedMaxHeap& heap) {
    auto is_alive = [&](std::uint32_t r) { return alive_[r] != 0; };
    for (const Neighbour& nq : nbrs_.of(p)) {
      const std::uint32_t q = nq.id;
      if (!alive_[q]) continue;
      ++stamp_;
      mark_[q] = stamp_;
      for (const Neighbour& r : nbrs_.of(q)) mark_[r.id] = stamp_;
      double gained = 0.0;
      for (const Neighbour& r : nbrs_.of(p))
        if (alive_[r.id] && mark_[r.id] != stamp_) {
          link(q, r.id);
          mark_[r.id] = stamp_;
          gained = std::max(gained, dissimilarity(dps_[q], dps_[r.id], ctx_.k0));
        }
      if (nbrs_.of(q).size() > std::size_t(params().max_neighbours))
        nbrs_.trim(q, is_alive, std::size_t(params().max_neighbours));
      if (gained > 0.0 && heap.contains(q) && -gained < heap.key(q)) heap.update(q, -gained);
    }
  }

  // Adds `to` to the neighbours of `from`; a full list first drops its dead
  // and keeps its nearest max_neighbours.
  void link(std::uint32_t from, std::uint32_t to) {
    if (nbrs_.full(from))
      nbrs_.trim(from, [&](std::uint32_t r) { return alive_[r] != 0; }, std::size_t(params().max_neighbours));
    const glm::vec3 d = dps_[to].position - dps_[from].position;
    nbrs_.push(from, Neighbour{to, glm::dot(d, d)});
  }

  // Border DPs of different blocks (patches) within reach of each other become neighbours.
  void link_block_borders() {
    std::vector<std::uint32_t> border;
    std::vector<std::uint32_t> block_of;
    float reach = 0.0f;
    for (std::uint32_t b = 0; b < tile_.blocks.size(); ++b) {
      const std::uint32_t rows = tile_.blocks[b].rows, cols = tile_.blocks[b].cols;
      for (std::uint32_t i = 0; i < rows; ++i)
        for (std::uint32_t j = 0; j < cols; ++j) {
          if (i != 0 && j != 0 && i + 1 != rows && j + 1 != cols) continue;
          const std::uint32_t k = block_first_[b] + i * cols + j;
          border.push_back(k);
          block_of.push_back(b);
          // Reach: twice the distance to the farthest in-block neighbour.
          for (const Neighbour& q : nbrs_.of(k)) reach = std::max(reach, 2.0f * std::sqrt(q.distance2));
        }
    }
    if (!(reach > 0.0f)) return;
    SpatialHash cells(reach);
    for (std::uint32_t b = 0; b < border.size(); ++b) cells.insert(dps_[border[b]].position, b);
    cells.build();
    constexpr std::size_t k_links = 4;
    std::vector<std::pair<float, std::uint32_t>> found;
    for (std::uint32_t b = 0; b < border.size(); ++b) {
      const glm::vec3 x = dps_[border[b]].position;
      found.clear();
      cells.any_near(x, [&](std::uint32_t o) {
        if (block_of[o] != block_of[b]) {
          const float d = glm::length(dps_[border[o]].position - x);
          if (d <= reach) found.emplace_back(d, border[o]);
        }
        return false; // visit them all
      });
      std::sort(found.begin(), found.end());
      for (std::size_t k = 0; k < std::min(k_links, found.size()); ++k) {
        const std::uint32_t a = border[b], o = found[k].second;
        auto has = [&](std::uint32_t from, std::uint32_t id) {
          const auto list = nbrs_.of(from);
          return std::any_of(list.begin(), list.end(), [&](const Neighbour& n) { return n.id == id; });
        };
        if (!has(a, o)) link(a, o);
        if (!has(o, a)) link(o, a);
      }
    }
  }

  const TileContext& ctx_;
  const Tile& tile_;
  std::vector<std::uint32_t> global_; // tile-local id -> global DP id
  std::uint32_t n_;
  std::vector<DifferentialPoint> dps_; // the tile's DPs, by local id
  std::vector<Coverer> cov_;           // the same, as covers() tests them
  std::vector<std::uint32_t> block_first_;
  NeighbourTable nbrs_;
  WitnessLists owned_;
  std::vector<std::uint8_t> alive_;
  std::vector<std::uint32_t> mark_; // mark_[r] == stamp_: r is in the list being merged
  std::uint32_t stamp_ = 0;
  std::vector<std::pair<std::uint32_t, std::uint32_t>> orphans_moved_; // (new owner, witness)
  std::uint64_t uncovered_ = 0;
  float cell_radius_ = 0.0f;
};

} // namespace

std::vector<Tile> plan_tiles(const SampledModel& sampled, std::size_t tile_dps) {
  const std::uint32_t g = std::uint32_t(sampled.grid);
  const std::size_t per_patch = std::size_t(g) * g, patches = sampled.patch_first.size() - 1;
  tile_dps = std::max<std::size_t>(tile_dps, 1);
  std::vector<Tile> tiles;
  std::size_t open = 0; // DPs in tiles.back() while it takes whole patches
  for (std::uint32_t p = 0; p < patches; ++p) {
    if (per_patch <= tile_dps) {
      if (tiles.empty() || open == 0 || open + per_patch > tile_dps) tiles.emplace_back(), open = 0;
      tiles.back().blocks.push_back(TileBlock{p, 0, 0, g, g});
      open += per_patch;
      continue;
    }
    // k x k nearly square blocks of at most a quarter tile each: a split
    // patch gives every core work, and one block's memory is a quarter tile's.
    const std::size_t block_dps = std::max<std::size_t>(tile_dps / 4, 1);
    std::uint32_t k = std::uint32_t(std::ceil(double(g) / std::floor(std::sqrt(double(block_dps)))));
    while (std::size_t((g + k - 1) / k) * ((g + k - 1) / k) > block_dps) ++k;
    for (std::uint32_t a = 0; a < k; ++a)
      for (std::uint32_t b = 0; b < k; ++b) {
        const std::uint32_t i0 = g * a / k, i1 = g * (a + 1) / k, j0 = g * b / k, j1 = g * (b + 1) / k;
        tiles.push_back(Tile{{TileBlock{p, i0, j0, i1 - i0, j1 - j0}}});
      }
    open = 0;
  }
  return tiles;
}

std::vector<std::uint32_t> tile_dp_ids(const SampledModel& sampled, const Tile& tile) {
  const std::uint32_t g = std::uint32_t(sampled.grid);
  std::vector<std::uint32_t> ids;
  for (const TileBlock& b : tile.blocks)
    for (std::uint32_t i = 0; i < b.rows; ++i)
      for (std::uint32_t j = 0; j < b.cols; ++j) ids.push_back(sampled.patch_first[b.patch] + (b.i0 + i) * g + b.j0 + j);
  return ids;
}

Result<TileOutcome> simplify_tile(const TileContext& ctx, const Tile& tile) {
  TileSimplifier simplifier(ctx, tile);
  if (Status s = simplifier.place_witnesses(); !s) return s.error();
  simplifier.build_neighbours();
  simplifier.settle_initial_owners();
  TileOutcome out;
  simplifier.run(out);
  return out;
}

} // namespace dp::detail
