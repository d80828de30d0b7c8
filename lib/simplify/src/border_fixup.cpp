#include "border_fixup.hpp"

#include "pruning.hpp"
#include "spatial_hash.hpp"
#include "witness_grid.hpp"

#include <glm/common.hpp>
#include <glm/geometric.hpp>

#include <algorithm>
#include <cmath>
#include <string>

namespace dp::detail {
namespace {

constexpr std::uint32_t k_none = UINT32_MAX;
// Hash cells a little larger than the distances they must contain, so float
// rounding in the cell of a point never puts a pair at that distance two
// cells apart.
constexpr float k_cell_slack = 1.001f;

struct Box {
  glm::vec3 min{INFINITY}, max{-INFINITY};
  void add(const glm::vec3& p) { min = glm::min(min, p), max = glm::max(max, p); }
  bool near(const Box& o, float r) const {
    return !(min.x > o.max.x + r || o.min.x > max.x + r || min.y > o.max.y + r || o.min.y > max.y + r ||
             min.z > o.max.z + r || o.min.z > max.z + r);
  }
};

// The tile pass's survivors, indexed for "which surviving DPs are near this
// point", with their tiles, and per tile its DPs' bounds.
struct Survivors {
  std::vector<std::uint32_t> ids;  // global DP ids
  std::vector<std::uint32_t> tile; // the tile of each
  std::vector<float> radius;       // the coverage radius of each
  std::vector<Coverer> cov;        // each as covers() tests it
  std::vector<Box> tile_bounds;    // of all the tile's sampled DPs
  float max_radius = 0.0f;
};

Survivors index_survivors(const TileContext& ctx, const std::vector<Tile>& tiles,
                          const std::vector<std::uint8_t>& alive) {
  Survivors s;
  const std::vector<DifferentialPoint>& dps = ctx.sampled.dps;
  s.tile_bounds.resize(tiles.size());
  for (std::uint32_t t = 0; t < tiles.size(); ++t) {
    std::size_t k = 0;
    const std::vector<std::uint32_t> ids = tile_dp_ids(ctx.sampled, tiles[t]);
    for (const TileBlock& b : tiles[t].blocks)
      for (std::uint32_t i = 0; i < b.rows; ++i)
        for (std::uint32_t j = 0; j < b.cols; ++j, ++k) {
          const std::uint32_t id = ids[k];
          s.tile_bounds[t].add(dps[id].position);
          if (!alive[id]) continue;
          s.ids.push_back(id);
          s.tile.push_back(t);
          s.radius.push_back(coverage_radius(dps[id], ctx.tol));
          s.cov.push_back(make_coverer(dps[id], ctx.tol));
          s.max_radius = std::max(s.max_radius, s.radius.back());
        }
  }
  return s;
}

// One tile's fix-up: its candidates, the witnesses they may answer for, and
// the greedy over them.
class TileFixup {
public:
  TileFixup(const TileContext& ctx, const std::vector<Tile>& tiles, const std::vector<float>& cell_radius,
            const Survivors& s, const SpatialHash& near, std::vector<std::uint8_t>& alive,
            std::vector<std::uint32_t>& candidate_of)
      : ctx_(ctx), tiles_(tiles), cell_radius_(cell_radius), s_(s), near_(near), alive_(alive),
        candidate_of_(candidate_of),
        reach_(s.max_radius + *std::max_element(cell_radius.begin(), cell_radius.end())),
        cand_spread_(k_cell_slack * reach_) {}

  // survivors: indices into s.ids, the tile's candidates.
  Status run(const std::vector<std::uint32_t>& survivors, FixupOutcome& out) {
    cands_ = survivors;
    Box bounds;
    for (std::uint32_t c = 0; c < cands_.size(); ++c) {
      candidate_of_[cands_[c]] = c;
      // In every cell around its own as well, so "which candidates are
      // near x" is one probe in the cell of x.
      cand_spread_.insert_around(dp(c).position, c);
      bounds.add(dp(c).position);
    }
    cand_spread_.build();
    head_.assign(cands_.size(), k_none);
    tail_.assign(cands_.size(), k_none);
    pinned_.assign(cands_.size(), 0);
    Status st;
    for (std::uint32_t u = 0; u < tiles_.size() && st; ++u)
      if (s_.tile_bounds[u].near(bounds, reach_)) st = place_witnesses(tiles_[u], cell_radius_[u]);
    if (st) prune(out);

    for (std::uint32_t k : cands_) candidate_of_[k] = k_none;
    return st;
  }

private:
  const DifferentialPoint& dp(std::uint32_t c) const { return ctx_.sampled.dps[s_.ids[cands_[c]]]; }
  std::uint32_t patch_of(std::uint32_t id) const {
    return std::uint32_t(id / (std::size_t(ctx_.sampled.grid) * std::size_t(ctx_.sampled.grid)));
  }
  // May survivor k (index into s.ids) cover a witness of `patch`?
  bool may_cover(std::uint32_t k, std::uint32_t patch) const {
    return alive_[s_.ids[k]] && (ctx_.params.across_patches || patch_of(s_.ids[k]) == patch);
  }

  // The candidates c with |x - c| <= (c's coverage radius) + slack, for f(c)
  // until it returns true.
  template <class F>
  bool candidates_near(const glm::vec3& x, float slack, F&& f) const {
    return cand_spread_.any_near(
        x,
        [&](std::uint32_t c) {
          const float r = s_.radius[cands_[c]] + slack;
          const glm::vec3 e = dp(c).position - x;
          return glm::dot(e, e) <= r * r && f(c);
        },
        0);
  }

  // Witnesses of the cells of `tile` whose DP lies within a candidate's
  // coverage radius plus the tile's cell radius of it (so every witness a
  // candidate may cover), in runs along each row of cells.
  Status place_witnesses(const Tile& tile, float cell_radius) {
    const std::size_t g = std::size_t(ctx_.sampled.grid), d = std::size_t(ctx_.params.witness_density);
    for (const TileBlock& b : tile.blocks) {
      const std::uint32_t base = ctx_.sampled.patch_first[b.patch];
      for (std::uint32_t i = 0; i < b.rows; ++i)
        for (std::uint32_t j = 0; j < b.cols;) {
          auto wanted = [&](std::uint32_t jj) {
            const glm::vec3 x = ctx_.sampled.dps[base + (b.i0 + i) * g + b.j0 + jj].position;
            return candidates_near(x, cell_radius, [&](std::uint32_t c) {
              return ctx_.params.across_patches || patch_of(s_.ids[cands_[c]]) == b.patch;
            });
          };
          if (!wanted(j)) {
            ++j;
            continue;
          }
          std::uint32_t end = j + 1;
          while (end < b.cols && wanted(end)) ++end;
          Status st = for_each_witness(ctx_.model.patches[b.patch], g, d, ctx_.sampled.flipped, b.i0 + i, b.j0 + j, 1,
                                       end - j, scratch_,
                                       [&](std::size_t, std::size_t, std::size_t, const Witness& w) { adopt(w, b.patch); });
          if (!st) return make_error(st.error().code, "patch " + std::to_string(b.patch) + ": " + st.error().message);
          j = end;
        }
    }
    return {};
  }

  // Who answers for witness w: nobody needs to if a surviving non-candidate
  // covers it; else the first candidate that covers it; if nothing covers
  // it, the candidates within reach of it are pinned (they never go).
  void adopt(const Witness& w, std::uint32_t patch) {
    // One no candidate can reach is none of the fix-up's business.
    if (!candidates_near(w.sample.position, 0.0f, [](std::uint32_t) { return true; })) return;
    bool safe = false;
    std::uint32_t owner = k_none;
    near_.any_near(w.sample.position, [&](std::uint32_t k) {
      if (!may_cover(k, patch) || !covers(s_.cov[k], w.sample, ctx_.tol, w.margin)) return false;
      if (candidate_of_[k] == k_none) return safe = true;
      if (owner == k_none) owner = candidate_of_[k];
      return false;
    });
    if (safe) return;
    if (owner == k_none) {
      candidates_near(w.sample.position, 0.0f, [&](std::uint32_t c) { return (pinned_[c] = 1) == 0; });
      return;
    }
    witnesses_.push_back(w);
    patch_.push_back(patch);
    next_.push_back(k_none);
    append(owner, std::uint32_t(witnesses_.size() - 1));
  }

  void append(std::uint32_t c, std::uint32_t w) {
    next_[w] = k_none;
    if (tail_[c] == k_none) head_[c] = w;
    else next_[tail_[c]] = w;
    tail_[c] = w;
  }

  double redundancy(std::uint32_t c) const {
    double worst = 0.0;
    const DifferentialPoint& p = dp(c);
    const std::uint32_t patch = patch_of(s_.ids[cands_[c]]);
    near_.any_near(p.position, [&](std::uint32_t k) {
      if (k != cands_[c] && may_cover(k, patch) &&
          glm::length(ctx_.sampled.dps[s_.ids[k]].position - p.position) <= s_.radius[cands_[c]])
        worst = std::max(worst, dissimilarity(p, ctx_.sampled.dps[s_.ids[k]], ctx_.k0));
      return false;
    });
    return -worst;
  }

  // Another surviving DP covering witness w, for candidate c to hand it to:
  // a non-candidate (k_none: nobody needs to own it any more) before a
  // candidate; false when none covers it.
  bool coverer(std::uint32_t c, std::uint32_t w, std::uint32_t& to) const {
    const Witness& x = witnesses_[w];
    bool found = false, safe = false;
    near_.any_near(x.sample.position, [&](std::uint32_t k) {
      if (k == cands_[c] || !may_cover(k, patch_[w]) || !covers(s_.cov[k], x.sample, ctx_.tol, x.margin))
        return false;
      if (candidate_of_[k] == k_none) return safe = true;
      if (!found) to = candidate_of_[k], found = true;
      return false;
    });
    if (safe) to = k_none;
    return safe || found;
  }

  void prune(FixupOutcome& out) {
    std::vector<double> keys(cands_.size());
    for (std::uint32_t c = 0; c < cands_.size(); ++c) keys[c] = redundancy(c);
    IndexedMaxHeap heap(keys);
    std::vector<std::pair<std::uint32_t, std::uint32_t>> moves; // (new owner or k_none, witness)
    while (!heap.empty()) {
      const std::uint32_t c = heap.pop();
      if (pinned_[c]) continue;
      moves.clear();
      bool ok = true;
      std::uint32_t last = k_none; // neighbouring witnesses tend to share a coverer
      for (std::uint32_t w = head_[c]; w != k_none && ok; w = next_[w]) {
        const Witness& x = witnesses_[w];
        if (last != k_none && alive_[s_.ids[cands_[last]]] &&
            covers(s_.cov[cands_[last]], x.sample, ctx_.tol, x.margin)) {
          moves.emplace_back(last, w);
          continue;
        }
        std::uint32_t to = k_none;
        ok = coverer(c, w, to);
        last = to;
        moves.emplace_back(to, w);
      }
      if (!ok) continue;
      const std::uint32_t id = s_.ids[cands_[c]];
      alive_[id] = 0;
      head_[c] = tail_[c] = k_none;
      for (auto [to, w] : moves)
        if (to != k_none) append(to, w);
      out.pruned.push_back(id);
    }
    out.candidates += cands_.size();
  }

  const TileContext& ctx_;
  const std::vector<Tile>& tiles_;
  const std::vector<float>& cell_radius_;
  const Survivors& s_;
  const SpatialHash& near_;           // survivors (indices into s.ids), cells of the largest coverage radius
  std::vector<std::uint8_t>& alive_;  // by global id
  std::vector<std::uint32_t>& candidate_of_; // by survivor: index into cands_, k_none if not this tile's candidate
  float reach_;                        // the largest coverage radius plus the largest cell radius
  SpatialHash cand_spread_;            // each candidate in its cell and the 26 around it
  std::vector<std::uint32_t> cands_;  // indices into s.ids
  std::vector<std::uint8_t> pinned_;
  std::vector<Witness> witnesses_;
  std::vector<std::uint32_t> patch_; // of each witness
  std::vector<std::uint32_t> next_, head_, tail_;
  std::vector<SurfaceSample> scratch_;
};

} // namespace

Result<FixupOutcome> fix_tile_borders(const TileContext& ctx, const std::vector<Tile>& tiles,
                                      const std::vector<float>& cell_radius, std::vector<std::uint8_t>& alive) {
  FixupOutcome out;
  if (tiles.size() < 2) return out;
  const Survivors s = index_survivors(ctx, tiles, alive);
  if (!(s.max_radius > 0.0f)) return out;
  SpatialHash near(k_cell_slack * s.max_radius);
  for (std::uint32_t k = 0; k < s.ids.size(); ++k) near.insert(ctx.sampled.dps[s.ids[k]].position, k);
  near.build();
  // Candidates: survivors whose coverage ball meets that of a survivor of
  // another tile (one that could take over a witness of theirs), by tile.
  std::vector<std::vector<std::uint32_t>> by_tile(tiles.size());
  for (std::uint32_t k = 0; k < s.ids.size(); ++k) {
    const glm::vec3 x = ctx.sampled.dps[s.ids[k]].position;
    const bool border = near.any_near(
        x,
        [&](std::uint32_t o) {
          const glm::vec3 e = ctx.sampled.dps[s.ids[o]].position - x;
          const float r = s.radius[k] + s.radius[o];
          return s.tile[o] != s.tile[k] && glm::dot(e, e) <= r * r;
        },
        2);
    if (border) by_tile[s.tile[k]].push_back(k);
  }
  std::vector<std::uint32_t> candidate_of(s.ids.size(), k_none);
  for (std::uint32_t t = 0; t < tiles.size(); ++t) {
    if (by_tile[t].empty()) continue;
    TileFixup fixup(ctx, tiles, cell_radius, s, near, alive, candidate_of);
    if (Status st = fixup.run(by_tile[t], out); !st) return st.error();
  }
  return out;
}

} // namespace dp::detail
