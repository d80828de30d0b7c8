// build_dp_set_hierarchy (hierarchy.hpp): a DP set with no patches and no
// true surface to check against (meshes, clouds). A balanced k-d tree over
// the set's positions, split at the median of the longest extent; a level
// is every second depth of it, so a node has up to four children and the
// finest level's cells hold at most target_node_dps DPs. Levels are built
// bottom-up, node by node: the candidates are the node's children's DPs
// widened to the coarser epsilon and delta, the witnesses the finest DPs of
// the node's cell; a greedy pass keeps a candidate whose own centre is not
// yet covered, then any witness still uncovered keeps itself (a DP always
// covers its own centre). So each node covers every finest DP centre of its
// cell, at every level, and any cut covers them all. Given the input's
// surface samples (a mesh's vertices and edge midpoints, a cloud's points),
// each is owned by a finest DP that covers it, belongs to that DP's cells, and
// is covered at every level too: where no kept DP covers it, its owner,
// widened, is kept (a wider rectangle with a looser height bound still covers
// what the narrower one did).
#include "point_grid.hpp"

#include <dp/coverage.hpp>
#include <dp/hierarchy.hpp>
#include <dp/parallel.hpp>

#include <glm/common.hpp>
#include <glm/geometric.hpp>

#include <algorithm>
#include <cmath>
#include <numeric>

namespace dp {
namespace {

struct Cell {
  std::uint32_t lo = 0, hi = 0; // range of the k-d ordered finest DPs
};

// Reorders idx[lo, hi) in place; cells[d] gets the cells of depth d, left to right.
void kd_split(std::span<const DifferentialPoint> dps, std::vector<std::uint32_t>& idx, std::uint32_t lo, std::uint32_t hi,
              int depth, int max_depth, std::vector<std::vector<Cell>>& cells) {
  cells[std::size_t(depth)].push_back({lo, hi});
  if (depth == max_depth) return;
  glm::vec3 mn(3e38f), mx(-3e38f);
  for (std::uint32_t i = lo; i < hi; ++i) {
    mn = glm::min(mn, dps[idx[i]].position);
    mx = glm::max(mx, dps[idx[i]].position);
  }
  const glm::vec3 ext = mx - mn;
  const int axis = ext.x >= ext.y && ext.x >= ext.z ? 0 : ext.y >= ext.z ? 1 : 2;
  const std::uint32_t mid = lo + (hi - lo) / 2;
  std::nth_element(idx.begin() + lo, idx.begin() + mid, idx.begin() + hi,
                   [&](std::uint32_t a, std::uint32_t b) { return dps[a].position[axis] < dps[b].position[axis]; });
  kd_split(dps, idx, lo, mid, depth + 1, max_depth, cells);
  kd_split(dps, idx, mid, hi, depth + 1, max_depth, cells);
}

DifferentialPoint widened(DifferentialPoint q, double epsilon, double delta) {
  q.lambda_u = half_width(q.k_u, epsilon, delta);
  q.lambda_v = half_width(q.k_v, epsilon, delta);
  return q;
}

// Input surface samples held as DPs (position and normal only) so that
// PointGrid serves them too; owner[i]: the k-d ordered finest DP that covers
// sample i (or the nearest), samples sorted by owner.
struct OwnedSamples {
  std::vector<DifferentialPoint> at;
  std::vector<std::uint32_t> owner;
  // The samples owned by finest DPs [lo, hi) (a cell).
  std::span<const DifferentialPoint> of(std::uint32_t lo, std::uint32_t hi, std::span<const std::uint32_t>& owners) const {
    const auto a = std::lower_bound(owner.begin(), owner.end(), lo), b = std::lower_bound(owner.begin(), owner.end(), hi);
    const auto first = std::size_t(a - owner.begin()), count = std::size_t(b - a);
    owners = std::span<const std::uint32_t>(owner.data() + first, count);
    return std::span<const DifferentialPoint>(at.data() + first, count);
  }
};

OwnedSamples own_samples(std::span<const SurfaceSample> surface, std::span<const DifferentialPoint> finest,
                         const CoverageTolerance& tol) {
  OwnedSamples o;
  if (surface.empty()) return o;
  float reach = 0;
  for (const DifferentialPoint& q : finest) reach = std::max(reach, coverage_radius(q, tol));
  const PointGrid grid(finest, reach);
  std::vector<std::pair<std::uint32_t, std::uint32_t>> by_owner(surface.size()); // (owner, sample)
  parallel_for(surface.size(), default_thread_count(), [&](std::size_t s) {
    const SurfaceSample& y = surface[s];
    std::int64_t who = grid.find(y.position, [&](std::uint32_t i) { return covers(finest[i], y, tol); });
    if (who < 0) { // uncovered at the finest level already: the nearest centre owns it
      float best = 3e38f;
      const auto nearer = [&](std::uint32_t i) {
        const float d = glm::length(finest[i].position - y.position);
        if (d < best || (d == best && std::int64_t(i) < who)) best = d, who = i; // the first of equals, as one scan
      };
      // One within a cell (reach) of y is among the 27 cells around it, and so is any nearer
      // one; only past that is every centre looked at.
      grid.near(y.position, nearer);
      if (who < 0 || best > reach)
        for (std::uint32_t i = 0; i < finest.size(); ++i) nearer(i);
    }
    by_owner[s] = {std::uint32_t(who), std::uint32_t(s)};
  }, [](std::size_t) {});
  std::sort(by_owner.begin(), by_owner.end());
  for (const auto& [who, s] : by_owner) {
    DifferentialPoint q;
    q.position = surface[s].position;
    q.normal = surface[s].normal;
    o.at.push_back(q);
    o.owner.push_back(who);
  }
  return o;
}

// What a node must cover: its cell's finest DP centres and the input samples
// they own (owners: k-d ordered indices into finest).
struct NodeWitnesses {
  std::span<const DifferentialPoint> centres, samples;
  std::span<const std::uint32_t> owners;
  std::span<const DifferentialPoint> finest;
};

// The kept subset of `candidates` (widened) that covers every witness.
std::vector<DifferentialPoint> cover(std::span<const DifferentialPoint> candidates, const NodeWitnesses& w, double epsilon,
                                     double delta, const CoverageTolerance& tol) {
  std::vector<DifferentialPoint> wide;
  float reach = 0;
  for (const DifferentialPoint& c : candidates) {
    wide.push_back(widened(c, epsilon, delta));
    reach = std::max(reach, coverage_radius(wide.back(), tol));
  }
  for (const DifferentialPoint& c : w.centres) reach = std::max(reach, coverage_radius(widened(c, epsilon, delta), tol));
  for (std::uint32_t o : w.owners) reach = std::max(reach, coverage_radius(widened(w.finest[o], epsilon, delta), tol));
  const PointGrid grid(w.centres, reach), sample_grid(w.samples, reach);
  std::vector<bool> covered(w.centres.size(), false), sample_covered(w.samples.size(), false);
  std::vector<DifferentialPoint> kept;
  auto keep = [&](const DifferentialPoint& q) {
    kept.push_back(q);
    grid.near(q.position, [&](std::uint32_t i) {
      if (!covered[i] && covers(q, SurfaceSample{w.centres[i].position, w.centres[i].normal}, tol)) covered[i] = true;
    });
    sample_grid.near(q.position, [&](std::uint32_t i) {
      if (!sample_covered[i] && covers(q, SurfaceSample{w.samples[i].position, w.samples[i].normal}, tol))
        sample_covered[i] = true;
    });
  };
  for (const DifferentialPoint& q : wide) {
    bool own_covered = false; // the candidate's own centre, among the witnesses
    grid.near(q.position, [&](std::uint32_t i) {
      own_covered |= covered[i] && w.centres[i].position == q.position;
    });
    if (!own_covered) keep(q);
  }
  for (std::size_t i = 0; i < w.centres.size(); ++i)
    if (!covered[i]) keep(widened(w.centres[i], epsilon, delta));
  for (std::size_t i = 0; i < w.samples.size(); ++i)
    if (!sample_covered[i]) keep(widened(w.finest[w.owners[i]], epsilon, delta));
  return kept;
}

} // namespace

Result<Hierarchy> build_dp_set_hierarchy(std::span<const DifferentialPoint> dps, double epsilon, double delta,
                                         const glm::dvec3& origin, const HierarchyParams& params,
                                         std::span<const SurfaceSample> surface) {
  if (dps.empty()) return make_error(ErrorCode::invalid_argument, "a hierarchy needs at least one DP");
  if (!(epsilon > 0.0 && epsilon <= 1.0) || !(delta > 0.0) || !std::isfinite(delta))
    return make_error(ErrorCode::invalid_argument, "epsilon or delta out of range");
  int levels = params.levels;
  if (levels <= 0) {
    levels = 1;
    for (double cells = 1; double(dps.size()) / cells > params.target_node_dps && levels < int(k_store_max_levels);
         cells *= 4)
      ++levels;
  }
  levels = std::clamp(levels, 1, int(k_store_max_levels));
  const int depth = 2 * (levels - 1);
  std::vector<std::uint32_t> idx(dps.size());
  std::iota(idx.begin(), idx.end(), 0u);
  std::vector<std::vector<Cell>> cells(std::size_t(depth) + 1);
  kd_split(dps, idx, 0, std::uint32_t(dps.size()), 0, depth, cells);
  std::vector<DifferentialPoint> ordered(dps.size());
  for (std::size_t i = 0; i < dps.size(); ++i) ordered[i] = dps[idx[i]];
  glm::vec3 lo = ordered[0].position, hi = lo;
  for (const DifferentialPoint& q : ordered) {
    lo = glm::min(lo, q.position);
    hi = glm::max(hi, q.position);
  }
  const double diagonal = std::max(double(glm::length(hi - lo)), 1e-30);
  const OwnedSamples owned = own_samples(surface, ordered, default_coverage_tolerance(diagonal, epsilon));

  Hierarchy h;
  h.origin = origin;
  h.patch_count = 1;
  h.levels.resize(std::size_t(levels));
  for (int l = levels - 1; l >= 0; --l) {
    HierarchyLevel& level = h.levels[std::size_t(l)];
    const int up = levels - 1 - l;
    level.epsilon = std::min(1.0, epsilon * std::pow(params.epsilon_factor, up));
    level.delta = delta * std::pow(params.delta_factor, up);
    const std::vector<Cell>& mine = cells[std::size_t(2 * l)];
    level.nodes.resize(mine.size());
    CoverageTolerance tol = default_coverage_tolerance(diagonal, level.epsilon);
    tol.reserve_relative = 0.02f; // room for the codec to move the DPs, as simplification leaves
    tol.reserve_absolute = float(2e-5 * diagonal);
    const HierarchyLevel* finer = l + 1 < levels ? &h.levels[std::size_t(l + 1)] : nullptr;
    parallel_for(mine.size(), default_thread_count(), [&](std::size_t k) {
      const Cell c = mine[k];
      NodeWitnesses w;
      w.centres = std::span<const DifferentialPoint>(ordered.data() + c.lo, c.hi - c.lo);
      w.samples = owned.of(c.lo, c.hi, w.owners);
      w.finest = ordered;
      HierarchyNode& n = level.nodes[k];
      if (!finer) {
        n.dps.assign(w.centres.begin(), w.centres.end());
      } else {
        std::vector<DifferentialPoint> candidates;
        for (std::size_t g = 4 * k; g < 4 * k + 4; ++g) // the grandchildren cells are the children nodes
          candidates.insert(candidates.end(), finer->nodes[g].dps.begin(), finer->nodes[g].dps.end());
        n.dps = cover(candidates, w, level.epsilon, level.delta, tol);
      }
      for (const DifferentialPoint& q : n.dps) n.geometric_error = std::max(n.geometric_error, dp_geometric_error(q, level.epsilon));
    }, [](std::size_t) {});
    if (finer)
      for (std::size_t g = 0; g < finer->nodes.size(); ++g) {
        HierarchyNode& child = h.levels[std::size_t(l + 1)].nodes[g];
        child.parent = std::uint32_t(g / 4);
        level.nodes[g / 4].geometric_error = std::max(level.nodes[g / 4].geometric_error, child.geometric_error);
      }
  }
  return h;
}

} // namespace dp
