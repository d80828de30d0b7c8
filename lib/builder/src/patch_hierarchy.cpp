// build_patch_hierarchy (hierarchy.hpp): levels built top-down. Level 0 is
// the whole model at the coarsest settings; each node of level l is split
// into the regions of its children at level l + 1 until each is expected to
// hold at most target_node_dps DPs there (its parent's DPs in the region,
// times the measured DP ratio between levels): a group of patches splits
// into two halves of a spatial patch order, a patch into the four quadrants
// of its (u,v) domain, recursively. Each region is then sampled and
// simplified on its own (its patches, or the patch restricted to the
// sub-rectangle), with the simplifier's own guarantee that the region's
// witnesses stay covered: so every node covers its region, and any cut of
// the tree, levels mixed, covers the surface.
#include "point_grid.hpp"

#include <dp/coverage.hpp>
#include <dp/hierarchy.hpp>
#include <dp/parallel.hpp>

#include <glm/common.hpp>
#include <glm/geometric.hpp>

#include <algorithm>
#include <cmath>
#include <functional>
#include <numeric>

namespace dp {
namespace {

// Whole patches order[first, end), or, when end == first + 1, the rectangle
// [u0,u1) x [v0,v1) of that patch's domain normalised to [0,1]^2.
struct Region {
  std::uint32_t first = 0, end = 0;
  double u0 = 0, u1 = 1, v0 = 0, v1 = 1;
  bool single() const { return end == first + 1; }
};


// The shading error is measured at every this many-th check point.
constexpr std::size_t k_normal_stride = 29;

// The mean squared shading error at y of the DPs covering it, radians^2;
// -1 when none covers y. Where rectangles overlap, which one the renderer
// draws at a pixel is decided by depths that differ by little more than
// their standing off the surface (shaders.cpp), so any of them may be drawn:
// measured, the DP whose centre is nearest y has almost no error (0.006
// degrees RMS over most nodes of the teapot's grid-700 level 4, drawn 5.5 dB
// below the finest level).
double covering_normal_error_squared(const PointGrid& grid, std::span<const DifferentialPoint> kept,
                                     const SurfaceSample& y, const CoverageTolerance& tol) {
  double sum = 0;
  int count = 0;
  grid.near(y.position, [&](std::uint32_t i) {
    if (!covers(kept[i], y, tol)) return;
    const double e = shading_normal_error(kept[i], y);
    sum += e * e;
    ++count;
  });
  return count > 0 ? sum / count : -1.0;
}

// Quadtree cells smaller than this (a 2^-12 of the domain) are not split further.
constexpr double k_min_cell = 1.0 / 4096.0;

struct BuiltNode {
  Region region;
  std::vector<DifferentialPoint> dps;
  std::vector<std::uint32_t> slot; // per DP: its patch's place in the patch order
  std::vector<float> u, v;         // per DP: its sample's normalised (u,v)
  std::uint32_t parent = k_no_parent;
  std::uint64_t sampled = 0; // DPs sampled before simplification
  double normal_error_squares = 0; // shading_normal_error^2 summed over the check points measured
  std::uint64_t normal_error_points = 0;
};

struct LevelSettings {
  double epsilon, delta;
  int grid;
};

glm::dvec3 control_centre(const Patch& p) {
  glm::dvec3 lo(1e300), hi(-1e300);
  for (const glm::dvec4& c : p.control) {
    const glm::dvec3 x = glm::dvec3(c) / c.w;
    lo = glm::min(lo, x);
    hi = glm::max(hi, x);
  }
  return 0.5 * (lo + hi);
}

// Patch indices ordered so that halving any contiguous range splits it in
// space (a k-d order of the control-bound centres, longest extent first).
void kd_order(std::vector<glm::dvec3>& centre, std::vector<std::uint32_t>& idx, std::size_t lo, std::size_t hi) {
  if (hi - lo < 2) return;
  glm::dvec3 mn(1e300), mx(-1e300);
  for (std::size_t i = lo; i < hi; ++i) {
    mn = glm::min(mn, centre[idx[i]]);
    mx = glm::max(mx, centre[idx[i]]);
  }
  const glm::dvec3 ext = mx - mn;
  const int axis = ext.x >= ext.y && ext.x >= ext.z ? 0 : ext.y >= ext.z ? 1 : 2;
  const std::size_t mid = (lo + hi) / 2;
  std::nth_element(idx.begin() + std::ptrdiff_t(lo), idx.begin() + std::ptrdiff_t(mid), idx.begin() + std::ptrdiff_t(hi),
                   [&](std::uint32_t a, std::uint32_t b) { return centre[a][axis] < centre[b][axis]; });
  kd_order(centre, idx, lo, mid);
  kd_order(centre, idx, mid, hi);
}

bool contains(const Region& r, std::uint32_t slot, float u, float v) {
  if (slot < r.first || slot >= r.end) return false;
  return !r.single() || (u >= r.u0 && u < r.u1 && v >= r.v0 && v < r.v1);
}

class PatchHierarchyBuilder {
public:
  PatchHierarchyBuilder(const Model& model, const SamplingParams& sampling, const SimplifyParams& simplify,
                        const HierarchyParams& params)
      : model_(model), sampling_(sampling), simplify_(simplify), params_(params) {}

  Result<Hierarchy> run(const ProgressFn& progress);

private:
  Status prepare();
  Result<BuiltNode> build_region(const Region& r, const LevelSettings& s) const;
  Status fill_holes(const Model& sub, const Region& r, const LevelSettings& s, const SampledModel& sm,
                    const std::function<void(std::uint32_t)>& take, BuiltNode& b) const;
  std::vector<Region> split(const Region& r, const BuiltNode& by) const;
  void split_to_fit(const Region& r, const BuiltNode& by, double ratio, std::vector<Region>& out) const;
  Result<std::vector<BuiltNode>> build_level(std::vector<Region> regions, std::vector<std::uint32_t> parents,
                                             const LevelSettings& s) const;

  const Model& model_;
  SamplingParams sampling_;
  SimplifyParams simplify_;
  HierarchyParams params_;
  std::vector<std::uint32_t> order_; // the spatial patch order
  std::vector<LevelSettings> settings_; // coarse to fine
  glm::dvec3 origin_{0.0};
  bool flipped_ = false;
  EdgeSet edges_; // of the whole model: a region's own sides are not edges
};

// The orientation, origin and (when defaulted) finest delta, from one
// sampling of the whole model at the coarsest grid; the levels' settings.
Status PatchHierarchyBuilder::prepare() {
  const double f = params_.delta_factor;
  const int levels = patch_hierarchy_levels(sampling_.grid, params_);
  if (sampling_.clip_edges) edges_ = find_clip_edges(model_, sampling_.crease_degrees);
  SamplingParams probe = sampling_;
  probe.clip_edges = false; // the probe's DPs are never stored
  probe.grid = std::max(params_.min_grid, int(std::lround(sampling_.grid / std::pow(f, levels - 1))));
  Result<SampledModel> s = sample_model(model_, probe);
  if (!s) return s.error();
  flipped_ = s.value().flipped;
  origin_ = s.value().origin;
  // The default delta is a multiple of the grid spacing: at the finest grid
  // it is the probe's scaled by the grid ratio.
  const double delta = sampling_.delta > 0 ? sampling_.delta : s.value().delta * probe.grid / sampling_.grid;
  for (int l = 0; l < levels; ++l) {
    const int up = levels - 1 - l;
    LevelSettings ls;
    ls.epsilon = std::min(1.0, sampling_.epsilon * std::pow(params_.epsilon_factor, up));
    ls.delta = delta * std::pow(f, up);
    ls.grid = std::max(std::min(params_.min_sampling_grid, sampling_.grid),
                       int(std::lround(sampling_.grid / std::pow(f, up))));
    settings_.push_back(ls);
  }
  std::vector<glm::dvec3> centre;
  for (const Patch& p : model_.patches) centre.push_back(control_centre(p));
  order_.resize(model_.patches.size());
  std::iota(order_.begin(), order_.end(), 0u);
  kd_order(centre, order_, 0, order_.size());
  return {};
}

Result<BuiltNode> PatchHierarchyBuilder::build_region(const Region& r, const LevelSettings& s) const {
  Model sub;
  sub.name = model_.name;
  for (std::uint32_t k = r.first; k < r.end; ++k) {
    Patch p = model_.patches[order_[k]];
    if (r.single()) {
      const double du = p.u1 - p.u0, dv = p.v1 - p.v0, pu0 = p.u0, pv0 = p.v0;
      p.u0 = pu0 + r.u0 * du;
      p.u1 = pu0 + r.u1 * du;
      p.v0 = pv0 + r.v0 * dv;
      p.v1 = pv0 + r.v1 * dv;
    }
    sub.patches.push_back(std::move(p));
  }
  SamplingParams sp = sampling_;
  const int n = r.single() ? std::max(2, int(std::lround(s.grid * (r.u1 - r.u0)))) : s.grid;
  sp.grid = n;
  sp.epsilon = s.epsilon;
  sp.delta = s.delta;
  sp.orientation = flipped_ ? Orientation::flip : Orientation::keep;
  sp.edges = &edges_;
  for (std::uint32_t k = r.first; k < r.end; ++k) sp.edge_patches.push_back(order_[k]);
  Result<SampledModel> sampled = sample_model(sub, sp);
  if (!sampled) return sampled.error();
  Result<SimplifyResult> kept = simplify(sub, sampled.value(), simplify_);
  if (!kept) return kept.error();
  const SampledModel& sm = sampled.value();
  const glm::dvec3 shift = sm.origin - origin_;
  BuiltNode b;
  b.region = r;
  b.sampled = sm.dps.size();
  // Sampled DP idx into the node: its position in the hierarchy's frame, its patch and (u,v).
  const auto take = [&](std::uint32_t idx) {
    const std::size_t p = std::size_t(std::upper_bound(sm.patch_first.begin(), sm.patch_first.end(), idx) -
                                      sm.patch_first.begin()) - 1;
    const std::uint32_t local = idx - sm.patch_first[p];
    const double cu = (double(local / std::uint32_t(n)) + 0.5) / n, cv = (double(local % std::uint32_t(n)) + 0.5) / n;
    DifferentialPoint dp = sm.dps[idx];
    dp.position = glm::vec3(glm::dvec3(dp.position) + shift);
    b.dps.push_back(dp);
    b.slot.push_back(r.first + std::uint32_t(p));
    b.u.push_back(float(r.single() ? r.u0 + cu * (r.u1 - r.u0) : cu));
    b.v.push_back(float(r.single() ? r.v0 + cv * (r.v1 - r.v0) : cv));
  };
  for (std::uint32_t idx : kept.value().kept) take(idx);
  if (params_.check_grid_multiple > 0)
    if (Status st = fill_holes(sub, r, s, sm, take, b); !st) return st.error();
  return b;
}

// The simplifier keeps every witness covered with a margin that holds for
// small rectangles; near singular points the large rectangles of coarse
// levels can miss an isolated point between witnesses (measured: 2 of the
// teapot's 2.5 M check points at level 1). The node is checked at the holes
// check's density, and each uncovered point takes back the nearest sampled
// DP that covers it (the nearest one when none does).
Status PatchHierarchyBuilder::fill_holes(const Model& sub, const Region& r, const LevelSettings& s,
                                         const SampledModel& sm, const std::function<void(std::uint32_t)>& take,
                                         BuiltNode& b) const {
  const double diagonal = control_bounds(model_).diagonal();
  CoverageTolerance tol = default_coverage_tolerance(diagonal, s.epsilon);
  tol.reserve_relative = float(simplify_.reserve_relative); // as simplification leaves for the codec
  tol.reserve_absolute = float(simplify_.reserve_diagonal_fraction * diagonal);
  const glm::dvec3 shift = sm.origin - origin_;
  std::vector<DifferentialPoint> sampled(sm.dps);
  for (DifferentialPoint& q : sampled) q.position = glm::vec3(glm::dvec3(q.position) + shift);
  float reach = 0;
  for (const DifferentialPoint& q : sampled) reach = std::max(reach, coverage_radius(q, tol));
  const std::size_t kept_count = b.dps.size();
  const std::vector<DifferentialPoint> kept(b.dps);
  const PointGrid grid(kept, reach);
  const int check = std::max(1, int(std::lround(params_.check_grid_multiple * sampling_.grid * (r.u1 - r.u0))));
  // Patches are checked on every core, each into its own slot; the
  // uncovered points are then filled in patch order, so the result does not
  // depend on the threads.
  const Model relative = relative_to(sub, origin_);
  std::vector<std::vector<SurfaceSample>> uncovered(relative.patches.size());
  std::vector<Status> status(relative.patches.size());
  std::vector<double> squares(relative.patches.size(), 0.0);
  std::vector<std::uint64_t> measured(relative.patches.size(), 0);
  parallel_for(relative.patches.size(), default_thread_count(), [&](std::size_t p) {
    std::vector<SurfaceSample> points;
    if (status[p] = sample_surface(relative.patches[p], check, flipped_, points); !status[p]) return;
    std::int64_t last = -1; // neighbouring points are mostly covered by the same DP
    for (std::size_t k = 0; k < points.size(); ++k) {
      const SurfaceSample& y = points[k];
      // Every k_normal_stride-th point also measures the shading error
      // (a prime, so the points measured do not line up in columns).
      if (k % k_normal_stride == 0)
        if (const double e2 = covering_normal_error_squared(grid, kept, y, tol); e2 >= 0.0) {
          squares[p] += e2;
          ++measured[p];
        }
      if (last >= 0 && covers(kept[std::size_t(last)], y, tol)) continue;
      last = grid.find(y.position, [&](std::uint32_t i) { return covers(kept[i], y, tol); });
      if (last < 0) uncovered[p].push_back(y);
    }
  }, [](std::size_t) {});
  for (std::size_t p = 0; p < relative.patches.size(); ++p) {
    if (!status[p]) return status[p];
    b.normal_error_squares += squares[p];
    b.normal_error_points += measured[p];
    for (const SurfaceSample& y : uncovered[p]) {
      bool hit = false;
      for (std::size_t i = kept_count; !hit && i < b.dps.size(); ++i) hit = covers(b.dps[i], y, tol);
      if (hit) continue;
      std::uint32_t best = 0;
      float best_d = 3e38f;
      bool best_covers = false;
      for (std::uint32_t i = 0; i < sampled.size(); ++i) {
        const bool c = covers(sampled[i], y, tol);
        const glm::vec3 d = sampled[i].position - y.position;
        const float d2 = d.x * d.x + d.y * d.y + d.z * d.z;
        if ((c && !best_covers) || (c == best_covers && d2 < best_d)) {
          best = i;
          best_d = d2;
          best_covers = c;
        }
      }
      take(best);
    }
  }
  return {};
}

// Two halves of a patch group (balanced by `by`'s DPs in each patch) or the
// four quadrants of a patch's rectangle.
std::vector<Region> PatchHierarchyBuilder::split(const Region& r, const BuiltNode& by) const {
  if (!r.single()) {
    std::vector<double> w(r.end - r.first, 0.0);
    for (std::size_t i = 0; i < by.dps.size(); ++i)
      if (contains(r, by.slot[i], by.u[i], by.v[i])) w[by.slot[i] - r.first] += 1.0;
    const double total = std::accumulate(w.begin(), w.end(), 0.0);
    std::uint32_t k = 1;
    double left = w[0];
    while (k + 1 < w.size() && left + w[k] <= 0.5 * total) left += w[k++];
    return {Region{r.first, r.first + k}, Region{r.first + k, r.end}};
  }
  const double um = 0.5 * (r.u0 + r.u1), vm = 0.5 * (r.v0 + r.v1);
  return {Region{r.first, r.end, r.u0, um, r.v0, vm}, Region{r.first, r.end, r.u0, um, vm, r.v1},
          Region{r.first, r.end, um, r.u1, r.v0, vm}, Region{r.first, r.end, um, r.u1, vm, r.v1}};
}

void PatchHierarchyBuilder::split_to_fit(const Region& r, const BuiltNode& by, double ratio,
                                         std::vector<Region>& out) const {
  double expected = 0;
  for (std::size_t i = 0; i < by.dps.size(); ++i) expected += contains(r, by.slot[i], by.u[i], by.v[i]);
  expected *= ratio;
  if (expected <= params_.target_node_dps || (r.single() && r.u1 - r.u0 <= k_min_cell)) {
    out.push_back(r);
    return;
  }
  for (const Region& piece : split(r, by)) split_to_fit(piece, by, ratio, out);
}

// Builds the regions (on every core, each into its own slot), then splits
// and rebuilds, in place, any node over max_node_dps.
Result<std::vector<BuiltNode>> PatchHierarchyBuilder::build_level(std::vector<Region> regions,
                                                                  std::vector<std::uint32_t> parents,
                                                                  const LevelSettings& s) const {
  std::vector<BuiltNode> done;
  for (int round = 0; !regions.empty(); ++round) {
    std::vector<Result<BuiltNode>> built(regions.size(), Result<BuiltNode>(BuiltNode{}));
    parallel_for(regions.size(), default_thread_count(), [&](std::size_t i) { built[i] = build_region(regions[i], s); },
                 [](std::size_t) {});
    std::vector<Region> again;
    std::vector<std::uint32_t> again_parents;
    std::vector<BuiltNode> next;
    for (std::size_t i = 0; i < regions.size(); ++i) {
      if (!built[i]) return built[i].error();
      BuiltNode& b = built[i].value();
      b.parent = parents[i];
      const bool minimal = b.region.single() && b.region.u1 - b.region.u0 <= k_min_cell;
      if (b.dps.size() > params_.max_node_dps && !minimal && round < 8) {
        std::vector<Region> pieces;
        split_to_fit(b.region, b, double(params_.target_node_dps) / double(params_.max_node_dps), pieces);
        if (pieces.size() == 1) pieces = split(b.region, b);
        for (const Region& p : pieces) {
          again.push_back(p);
          again_parents.push_back(parents[i]);
        }
      } else {
        next.push_back(std::move(b));
      }
    }
    done.insert(done.end(), std::make_move_iterator(next.begin()), std::make_move_iterator(next.end()));
    regions = std::move(again);
    parents = std::move(again_parents);
  }
  // Keep the level grouped by parent, parents in order (rebuilt pieces came last).
  std::stable_sort(done.begin(), done.end(), [](const BuiltNode& a, const BuiltNode& b) {
    return a.parent + 1u < b.parent + 1u; // k_no_parent (level 0) wraps to 0
  });
  return done;
}

// Drops the coarsest level while it holds more than 1 / factor of the DPs of
// the level below it (two levels kept at least). delta x factor would give
// about factor^2 fewer DPs; a level far short of that is saturated (epsilon
// capped at 1, the sampling grid at min_sampling_grid), so it costs its bytes
// for a first frame barely coarser than the next level's. Measured on the
// teapot at grid 70: levels of 259 and 519 DPs, the 259 dropped (2,796 bytes
// of 90,847); at grid 700 the coarsest holds 1 / 3.03 of the next and stays.
void drop_saturated_roots(Hierarchy& h, double factor) {
  while (h.levels.size() > 2 && double(level_dp_count(h.levels[0])) * factor > double(level_dp_count(h.levels[1]))) {
    h.levels.erase(h.levels.begin());
    for (HierarchyNode& n : h.levels[0].nodes) n.parent = k_no_parent;
  }
}

Result<Hierarchy> PatchHierarchyBuilder::run(const ProgressFn& progress) {
  if (model_.patches.empty()) return make_error(ErrorCode::invalid_argument, "a hierarchy needs at least one patch");
  if (Status st = prepare(); !st) return st.error();
  Hierarchy h;
  h.origin = origin_;
  h.flipped = flipped_;
  h.patch_count = std::uint32_t(model_.patches.size());
  std::vector<BuiltNode> previous;
  // DPs of a level over the level above: the area ratio of their rectangles
  // at first, measured from level 2 on.
  double ratio = params_.delta_factor * params_.delta_factor;
  for (std::size_t l = 0; l < settings_.size(); ++l) {
    std::vector<Region> regions;
    std::vector<std::uint32_t> parents;
    if (l == 0) {
      regions.push_back(Region{0, std::uint32_t(order_.size())});
      parents.push_back(k_no_parent);
    }
    for (std::uint32_t p = 0; p < previous.size(); ++p) {
      split_to_fit(previous[p].region, previous[p], ratio, regions);
      parents.resize(regions.size(), p);
    }
    Result<std::vector<BuiltNode>> level = build_level(std::move(regions), std::move(parents), settings_[l]);
    if (!level) return level.error();
    std::size_t count = 0, previous_count = 0;
    for (const BuiltNode& b : level.value()) count += b.dps.size();
    for (const BuiltNode& b : previous) previous_count += b.dps.size();
    if (previous_count > 0) ratio = std::max(1.0, double(count) / double(previous_count));
    HierarchyLevel out;
    out.epsilon = settings_[l].epsilon;
    out.delta = settings_[l].delta;
    out.grid = settings_[l].grid;
    for (const BuiltNode& b : level.value()) {
      out.sampled_dps += b.sampled;
      HierarchyNode n;
      n.dps = b.dps;
      n.patch_id = order_[b.region.first];
      n.parent = b.parent;
      for (const DifferentialPoint& dp : b.dps) n.geometric_error = std::max(n.geometric_error, dp_geometric_error(dp, out.epsilon));
      n.normal_error = b.normal_error_points ? float(std::sqrt(b.normal_error_squares / double(b.normal_error_points))) : 0.0f;
      n.deviation = n.geometric_error;
      n.geometric_error = std::max(n.geometric_error, shading_error_length(n.dps, n.normal_error, params_));
      out.nodes.push_back(std::move(n));
    }
    h.levels.push_back(std::move(out));
    previous = std::move(level).value();
    report(progress, double(l + 1) / double(settings_.size()));
  }
  if (params_.levels <= 0) drop_saturated_roots(h, params_.delta_factor);
  // A parent's error is never below its children's (selection refines monotonically).
  for (std::size_t l = h.levels.size(); l-- > 1;)
    for (const HierarchyNode& n : h.levels[l].nodes) {
      float& e = h.levels[l - 1].nodes[n.parent].geometric_error;
      e = std::max(e, n.geometric_error);
    }
  return h;
}

} // namespace

int patch_hierarchy_levels(int grid, const HierarchyParams& params) {
  int levels = params.levels;
  if (levels <= 0)
    levels = 1 + int(std::floor(std::log(double(grid) / double(params.min_grid)) / std::log(params.delta_factor) + 1e-9));
  return std::clamp(levels, 1, int(k_store_max_levels));
}

float dp_geometric_error(const DifferentialPoint& dp, double) {
  // The osculating paraboloid's largest height over the rectangle, x 1.25
  // (height_bound's first term): how far the flat rectangle stands from the
  // surface it is drawn for. height_bound's epsilon term is a tolerance for
  // nearly flat DPs, not a deviation, so it is left out.
  return 0.625f * (std::fabs(dp.k_u) * dp.lambda_u * dp.lambda_u + std::fabs(dp.k_v) * dp.lambda_v * dp.lambda_v);
}

Result<Hierarchy> build_patch_hierarchy(const Model& model, const SamplingParams& sampling,
                                        const SimplifyParams& simplify, const HierarchyParams& params,
                                        const ProgressFn& progress) {
  return PatchHierarchyBuilder(model, sampling, simplify, params).run(progress);
}

} // namespace dp
