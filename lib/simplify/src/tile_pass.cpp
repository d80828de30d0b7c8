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

// Hash cells and reach a little larger than the distances they must hold, so
// float rounding never leaves out a DP at exactly that distance.
constexpr float k_cell_slack = 1.001f;
// How far (in cells of the sampling grid) try_prune looks for a coverer
// before it gathers every survivor in reach.
constexpr int k_grid_rings = 3;
// A coverer's normal must lie this much closer to a witness's than coverage
// itself asks (CoverageTolerance::min_normal_cos) before it takes the
// witness over: the margin keeps the surface around a witness inside the
// rectangle and height bound, but not inside the normal bound, and a
// survivor gathered from farther away than the old neighbour lists reached
// can sit near that bound.
constexpr float k_take_normal_slack = 0.1f;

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
        owned_(n_, std::size_t(ctx.params.witness_density) * std::size_t(ctx.params.witness_density)), alive_(n_, 1) {
    dps_.reserve(n_);
    cov_.reserve(n_);
    for (std::uint32_t id : global_) {
      dps_.push_back(ctx.sampled.dps[id]);
      cov_.push_back(make_coverer(dps_.back(), ctx.tol));
      pos_.push_back(dps_.back().position);
      radius_.push_back(coverage_radius(dps_.back(), ctx.tol));
      max_radius_ = std::max(max_radius_, radius_.back());
    }
    std::uint32_t first = 0;
    for (const TileBlock& b : tile.blocks) {
      block_first_.push_back(first);
      first += b.rows * b.cols;
      patch_.insert(patch_.end(), std::size_t(b.rows) * b.cols, b.patch);
      block_.insert(block_.end(), std::size_t(b.rows) * b.cols, std::uint32_t(block_first_.size() - 1));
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
    nbrs_ = NeighbourTable(0, 0); // the lists only seed the keys and the initial owners
    reach_.resize(n_);
    for (std::uint32_t p = 0; p < n_; ++p) max_reach_ = std::max(max_reach_, reach_[p] = std::max(radius_[p], cell_radius_));
    index_alive();
    std::vector<std::pair<std::uint32_t, std::uint32_t>> moves; // (new owner, witness)
    while (!heap.empty()) {
      const double key = heap.top_key();
      const std::uint32_t p = heap.pop();
      if (!try_prune(p, moves)) continue; // kept for good: it never returns to the heap
      owned_.clear(p);
      for (auto [q, w] : moves) owned_.append(q, w);
      alive_[p] = 0;
      out.pruned.push_back(global_[p]);
      pass_on_key(p, key, moves, heap);
      if (--alive_count_ < alive_indexed_ / 2) index_alive();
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

  // The surviving DPs indexed by position, in cells of the largest distance
  // at which one can cover a witness of another (so the 27 cells around a DP
  // hold every possible coverer of its witnesses). Rebuilt whenever half the
  // DPs it holds have gone, so a query scans at most twice the survivors
  // near it and the rebuilds cost O(n) in all.
  void index_alive() {
    alive_grid_ = SpatialHash(k_cell_slack * (max_reach_ + max_radius_));
    alive_count_ = 0;
    for (std::uint32_t q = 0; q < n_; ++q)
      if (alive_[q]) alive_grid_.insert(pos_[q], q), ++alive_count_;
    alive_grid_.build();
    alive_indexed_ = alive_count_;
  }

  // Every surviving DP other than p that may cover a witness p owns, nearest
  // first. p's witnesses lie within reach_[p] of it: a witness it covers
  // within its coverage radius, one nothing covered at the start within its
  // cell's radius.
  void gather_candidates(std::uint32_t p) {
    near_.clear();
    const glm::vec3 x = pos_[p];
    alive_grid_.any_near(x, [&](std::uint32_t q) {
      if (q == p || !alive_[q] || (!params().across_patches && patch_[q] != patch_[p])) return false;
      const glm::vec3 e = pos_[q] - x;
      const float d2 = glm::dot(e, e), r = k_cell_slack * (reach_[p] + radius_[q]);
      if (d2 <= r * r) near_.push_back(Neighbour{q, d2});
      return false;
    });
    auto nearer = [](const Neighbour& a, const Neighbour& b) {
      return a.distance2 < b.distance2 || (a.distance2 == b.distance2 && a.id < b.id);
    };
    const std::size_t keep = std::size_t(params().max_neighbours);
    if (near_.size() > keep) {
      std::nth_element(near_.begin(), near_.begin() + std::ptrdiff_t(keep), near_.end(), nearer);
      near_.resize(keep);
    }
    std::sort(near_.begin(), near_.end(), nearer);
  }

  // May q take witness w over: it covers w, with w's normal well inside its normal bound.
  bool takes(std::uint32_t q, const Witness& w) const {
    const glm::vec3& n = w.sample.normal;
    const float cos_normals = n.x * cov_[q].normal.x + n.y * cov_[q].normal.y + n.z * cov_[q].normal.z;
    return cos_normals >= ctx_.tol.min_normal_cos + k_take_normal_slack && covers(cov_[q], w.sample, ctx_.tol, w.margin);
  }

  // The first surviving DP of p's block within k_grid_rings cells of p in
  // the sampling grid, ring by ring outwards, that covers w: the nearest
  // survivors in the grid are the likeliest coverers, and looking there
  // first costs a few tests where gathering every survivor in reach costs
  // a thousand. UINT32_MAX if none does.
  std::uint32_t grid_coverer(std::uint32_t p, const Witness& w) const {
    const std::uint32_t b = block_[p], cols = tile_.blocks[b].cols, rows = tile_.blocks[b].rows;
    const std::uint32_t base = block_first_[b], i = (p - base) / cols, j = (p - base) % cols;
    for (int r = 1; r <= k_grid_rings; ++r)
      for (int di = -r; di <= r; ++di) {
        const std::int64_t ii = std::int64_t(i) + di;
        if (ii < 0 || ii >= rows) continue;
        const int step = (di == -r || di == r) ? 1 : 2 * r; // the ring only: its rows' ends in between
        for (int dj = -r; dj <= r; dj += step) {
          const std::int64_t jj = std::int64_t(j) + dj;
          if (jj < 0 || jj >= cols) continue;
          const std::uint32_t q = base + std::uint32_t(ii) * cols + std::uint32_t(jj);
          if (alive_[q] && takes(q, w)) return q;
        }
      }
    return UINT32_MAX;
  }

  // A survivor other than p covering w: one near p in the grid, else the
  // nearest of every survivor in reach (gathered once per call of try_prune,
  // when first needed: the grid's misses are mostly DPs that stay).
  std::uint32_t coverer(std::uint32_t p, const Witness& w, bool& gathered) {
    if (const std::uint32_t q = grid_coverer(p, w); q != UINT32_MAX) return q;
    if (!gathered) gather_candidates(p), gathered = true;
    for (const Neighbour& q : near_)
      if (takes(q.id, w)) return q.id;
    return UINT32_MAX;
  }

  bool try_prune(std::uint32_t p, std::vector<std::pair<std::uint32_t, std::uint32_t>>& moves) {
    moves.clear();
    bool gathered = false;
    std::uint32_t last = UINT32_MAX; // neighbouring witnesses tend to share a coverer
    for (std::uint32_t k = owned_.head(p); k != WitnessLists::k_none; k = owned_.next(k)) {
      const Witness& w = owned_.at(k);
      if (last == UINT32_MAX || !takes(last, w)) last = coverer(p, w, gathered);
      if (last == UINT32_MAX) return false;
      moves.emplace_back(last, k);
    }
    return true;
  }

  // The DPs that took over p's witnesses now answer for its surface too, so
  // they become less redundant: each one's key falls to p's key (minus its
  // worst dissimilarity to its neighbourhood) less its dissimilarity to p,
  // a bound on its dissimilarity to p's neighbourhood. This stands in for
  // merging neighbour lists (which cost over half the pass) and keeps the
  // effect that mattered: pruning spreads out instead of eating one region.
  void pass_on_key(std::uint32_t p, double key, const std::vector<std::pair<std::uint32_t, std::uint32_t>>& moves,
                   IndexedMaxHeap& heap) {
    std::uint32_t previous = UINT32_MAX;
    for (auto [q, w] : moves) {
      if (q == previous) continue;
      previous = q;
      if (!heap.contains(q)) continue;
      const double k = key - dissimilarity(dps_[q], dps_[p], ctx_.k0);
      if (k < heap.key(q)) heap.update(q, k);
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
  std::vector<glm::vec3> pos_;        // the DPs' positions, by local id
  std::vector<float> radius_;         // coverage_radius of each
  std::vector<float> reach_;          // how far from it a witness it owns may lie
  std::vector<std::uint32_t> patch_;  // the patch of each
  std::vector<std::uint32_t> block_;  // the tile block of each
  float max_radius_ = 0.0f, max_reach_ = 0.0f;
  SpatialHash alive_grid_{1.0f};      // the survivors (index_alive)
  std::uint32_t alive_count_ = 0, alive_indexed_ = 0;
  std::vector<Neighbour> near_;       // try_prune's candidates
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
