#include <dp/simplify.hpp>

#include "spatial_hash.hpp"

#include <dp/parallel.hpp>

#include <glm/common.hpp>
#include <glm/geometric.hpp>

#include <algorithm>
#include <cmath>
#include <memory>
#include <span>
#include <string>
#include <type_traits>

namespace dp {
namespace {

// Dissimilarity of two DPs (docs/dp-method.md section 8): curvature values
// relative to their size, principal directions (as lines, switched off near
// umbilics where they are noise), and normals.
double dissimilarity(const DifferentialPoint& p, const DifferentialPoint& q, double k0) {
  const double curv = (std::fabs(p.k_u - q.k_u) + std::fabs(p.k_v - q.k_v)) /
                      (std::fabs(p.k_u) + std::fabs(q.k_u) + k0);
  const double cos_dir = double(glm::dot(p.dir_u, q.dir_u));
  const double anisotropy = std::min(std::fabs(p.k_u - p.k_v), std::fabs(q.k_u - q.k_v)) / (std::fabs(p.k_u) + k0);
  const double dir = anisotropy * (1.0 - cos_dir * cos_dir);
  const double normal = 1.0 - double(glm::dot(p.normal, q.normal));
  return curv + dir + normal;
}

// A binary max-heap over DP ids with their keys updatable in place, so
// re-keying a neighbour costs O(log n) and the heap never outgrows the DPs.
// Ties go to the lower id, which keeps the result deterministic.
class IndexedMaxHeap {
public:
  explicit IndexedMaxHeap(const std::vector<double>& keys) : key_(keys), pos_(keys.size()) {
    heap_.resize(keys.size());
    for (std::uint32_t i = 0; i < keys.size(); ++i) heap_[i] = i, pos_[i] = i;
    for (std::size_t i = heap_.size() / 2; i-- > 0;) sift_down(i);
  }
  bool empty() const { return heap_.empty(); }
  std::uint32_t pop() {
    const std::uint32_t top = heap_[0];
    move(heap_.size() - 1, 0);
    heap_.pop_back();
    pos_[top] = k_absent;
    if (!heap_.empty()) sift_down(0);
    return top;
  }
  bool contains(std::uint32_t id) const { return pos_[id] != k_absent; }
  double key(std::uint32_t id) const { return key_[id]; }
  void update(std::uint32_t id, double key) {
    const double old = key_[id];
    key_[id] = key;
    if (key > old) sift_up(pos_[id]);
    else sift_down(pos_[id]);
  }

private:
  static constexpr std::uint32_t k_absent = UINT32_MAX;
  bool above(std::uint32_t a, std::uint32_t b) const { return key_[a] > key_[b] || (key_[a] == key_[b] && a < b); }
  void move(std::size_t from, std::size_t to) {
    heap_[to] = heap_[from];
    pos_[heap_[to]] = std::uint32_t(to);
  }
  void sift_up(std::size_t i) {
    const std::uint32_t id = heap_[i];
    while (i > 0) {
      const std::size_t parent = (i - 1) / 2;
      if (!above(id, heap_[parent])) break;
      move(parent, i);
      i = parent;
    }
    heap_[i] = id;
    pos_[id] = std::uint32_t(i);
  }
  void sift_down(std::size_t i) {
    const std::uint32_t id = heap_[i];
    const std::size_t n = heap_.size();
    for (;;) {
      std::size_t child = 2 * i + 1;
      if (child >= n) break;
      if (child + 1 < n && above(heap_[child + 1], heap_[child])) ++child;
      if (!above(heap_[child], id)) break;
      move(child, i);
      i = child;
    }
    heap_[i] = id;
    pos_[id] = std::uint32_t(i);
  }
  std::vector<double> key_;
  std::vector<std::uint32_t> heap_, pos_;
};

// A true-surface point a DP answers for, with the margin within which the
// surface around it must be covered too.
struct Witness {
  SurfaceSample sample;
  float margin;
};
static_assert(std::is_trivially_default_constructible_v<Witness>, "WitnessLists leaves witnesses uninitialised");

// Every witness in one flat array, each DP's owned witnesses a singly linked
// list through it (head, tail, next). Pruning hands witnesses to neighbours by
// relinking, so nothing is allocated per DP and nothing moves; appending at the
// tail keeps the order a DP meets its witnesses in (which the "same coverer as
// the last" shortcut of try_prune depends on) what it was with a vector per DP.
// Witness k of DP p's cell starts at index p * per_dp + k, so a DP's first
// witnesses lie together in memory.
class WitnessLists {
public:
  static constexpr std::uint32_t k_none = UINT32_MAX;
  // The witness and link arrays are left uninitialised (every slot is
  // written before it is read): zeroing them cost a tenth of simplification.
  WitnessLists(std::size_t dps, std::size_t per_dp)
      : per_dp_(per_dp), witnesses_(new Witness[dps * per_dp]), next_(new std::uint32_t[dps * per_dp]),
        head_(dps, k_none), tail_(dps, k_none) {}
  // Slot k (< per_dp) of DP p's cell; fill it before link_initial().
  Witness& slot(std::uint32_t p, std::size_t k) { return witnesses_[p * per_dp_ + k]; }
  // Gives every DP the per_dp witnesses of its cell, in slot order.
  void link_initial() {
    for (std::uint32_t p = 0; p < head_.size(); ++p) {
      const std::uint32_t first = std::uint32_t(p * per_dp_);
      for (std::uint32_t k = 0; k + 1 < per_dp_; ++k) next_[first + k] = first + k + 1;
      next_[first + per_dp_ - 1] = k_none;
      head_[p] = first;
      tail_[p] = first + std::uint32_t(per_dp_ - 1);
    }
  }
  const Witness& at(std::uint32_t w) const { return witnesses_[w]; }
  std::uint32_t head(std::uint32_t p) const { return head_[p]; }
  std::uint32_t next(std::uint32_t w) const { return next_[w]; }
  // Appends witness w (not in any list) to p's list.
  void append(std::uint32_t p, std::uint32_t w) {
    next_[w] = k_none;
    if (tail_[p] == k_none) head_[p] = w;
    else next_[tail_[p]] = w;
    tail_[p] = w;
  }
  void clear(std::uint32_t p) { head_[p] = tail_[p] = k_none; }

private:
  std::size_t per_dp_;
  std::unique_ptr<Witness[]> witnesses_;
  std::unique_ptr<std::uint32_t[]> next_;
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

class Simplifier {
public:
  Simplifier(const SampledModel& s, const SimplifyParams& params, double diagonal)
      : s_(s), params_(params), n_(s.dps.size()), nbrs_(n_, 2 * std::size_t(params.max_neighbours)),
        owned_(n_, std::size_t(params.witness_density) * std::size_t(params.witness_density)), alive_(n_, 1),
        mark_(n_, 0) {
    // Curvature below this is flat at the scale of the rectangles.
    k0_ = std::sqrt(2.0 * s.epsilon - s.epsilon * s.epsilon) / s.delta;
    tol_ = default_coverage_tolerance(diagonal, s.epsilon);
    tol_.reserve_relative = float(params.reserve_relative);
    tol_.reserve_absolute = float(params.reserve_diagonal_fraction * diagonal);
  }

  // Patches are independent and each writes only its own DPs' witness slots,
  // so they run on all threads with the same result as one. Progress is
  // reported from the calling thread only.
  Status place_witnesses(const Model& model, const ProgressFn& progress) {
    const std::size_t patches = model.patches.size();
    std::vector<Status> status(patches);
    parallel_for(
        patches, default_thread_count(), [&](std::size_t p) { status[p] = place_patch_witnesses(model, p); },
        [&](std::size_t handed_out) { report(progress, 0.5 * double(handed_out) / double(patches)); });
    for (Status& st : status)
      if (!st) return st;
    witness_count_ = std::uint64_t(n_) * std::uint64_t(params_.witness_density * params_.witness_density);
    owned_.link_initial();
    return {};
  }

  Status place_patch_witnesses(const Model& model, std::size_t p) {
    const int g = s_.grid, d = params_.witness_density;
    const int wg = g * d;
    std::vector<SurfaceSample> samples;
    if (Status st = sample_surface(model.patches[p], wg, s_.flipped, samples); !st)
      return make_error(st.error().code, "patch " + std::to_string(p) + ": " + st.error().message);
    auto at = [&](int i, int j) { return samples[std::size_t(i) * std::size_t(wg) + std::size_t(j)].position; };
    for (int i = 0; i < wg; ++i)
      for (int j = 0; j < wg; ++j) {
        const std::uint32_t owner = s_.patch_first[p] + std::uint32_t((i / d) * g + (j / d));
        // Margin: half the diagonal of the witness's cell, from the distances
        // to its grid neighbours, so the balls around the witnesses cover the
        // patch up to its border.
        const glm::vec3 c = at(i, j);
        float du = 0.0f, dv = 0.0f;
        if (i > 0) du = std::max(du, glm::length(at(i - 1, j) - c));
        if (i + 1 < wg) du = std::max(du, glm::length(at(i + 1, j) - c));
        if (j > 0) dv = std::max(dv, glm::length(at(i, j - 1) - c));
        if (j + 1 < wg) dv = std::max(dv, glm::length(at(i, j + 1) - c));
        owned_.slot(owner, std::size_t((i % d) * d + (j % d))) =
            Witness{samples[std::size_t(i) * std::size_t(wg) + std::size_t(j)], 0.5f * std::sqrt(du * du + dv * dv)};
      }
    return {};
  }

  void build_neighbours() {
    const std::uint32_t g = std::uint32_t(s_.grid);
    const std::size_t patches = s_.patch_first.size() - 1;
    for (std::size_t p = 0; p < patches; ++p) {
      const std::uint32_t base = s_.patch_first[p];
      for (std::uint32_t i = 0; i < g; ++i)
        for (std::uint32_t j = 0; j < g; ++j) {
          for (int di = -1; di <= 1; ++di)
            for (int dj = -1; dj <= 1; ++dj) {
              const std::int64_t ii = std::int64_t(i) + di, jj = std::int64_t(j) + dj;
              if ((di == 0 && dj == 0) || ii < 0 || jj < 0 || ii >= g || jj >= g) continue;
              link(base + i * g + j, base + std::uint32_t(ii) * g + std::uint32_t(jj));
            }
        }
    }
    if (params_.across_patches && patches > 1) link_patch_borders();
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
        if (!covers(s_.dps[p], x.sample, tol_, x.margin) && hand_over(p, w)) {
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

  void run(SimplifyResult& result, const ProgressFn& progress) {
    std::vector<double> keys(n_);
    for (std::uint32_t p = 0; p < n_; ++p) keys[p] = redundancy(p);
    IndexedMaxHeap heap(keys);
    std::vector<std::pair<std::uint32_t, std::uint32_t>> moves; // (new owner, witness)
    const std::uint32_t step = std::max<std::uint32_t>(n_ / 1000, 1);
    for (std::uint32_t popped = 0; !heap.empty(); ++popped) {
      if (popped % step == 0) report(progress, 0.5 + 0.5 * double(popped) / double(n_));
      const std::uint32_t p = heap.pop();
      if (!try_prune(p, moves)) continue; // kept for good: it never returns to the heap
      owned_.clear(p);
      for (auto [q, w] : moves) owned_.append(q, w);
      alive_[p] = 0;
      result.prune_order.push_back(p);
      inherit_neighbours(p, heap);
      nbrs_.clear(p);
    }
    for (std::uint32_t p = 0; p < n_; ++p)
      if (alive_[p]) result.kept.push_back(p);
    result.witnesses = witness_count_;
    result.uncovered_witnesses = uncovered_;
  }

private:
  double redundancy(std::uint32_t p) const {
    double worst = 0.0;
    for (const Neighbour& q : nbrs_.of(p))
      if (alive_[q.id]) worst = std::max(worst, dissimilarity(s_.dps[p], s_.dps[q.id], k0_));
    return -worst;
  }

  // A witness p does not cover goes to the first neighbour that does, after
  // every DP is settled; false (p keeps it, and it counts as uncovered) when
  // no neighbour covers it either.
  bool hand_over(std::uint32_t p, std::uint32_t w) {
    const Witness& x = owned_.at(w);
    for (const Neighbour& q : nbrs_.of(p))
      if (covers(s_.dps[q.id], x.sample, tol_, x.margin)) {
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
      if (last != UINT32_MAX && covers(s_.dps[last], w.sample, tol_, w.margin)) {
        moves.emplace_back(last, k);
        continue;
      }
      last = UINT32_MAX;
      for (const Neighbour& q : nbrs_.of(p))
        if (alive_[q.id] && covers(s_.dps[q.id], w.sample, tol_, w.margin)) {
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
          gained = std::max(gained, dissimilarity(s_.dps[q], s_.dps[r.id], k0_));
        }
      if (nbrs_.of(q).size() > std::size_t(params_.max_neighbours))
        nbrs_.trim(q, is_alive, std::size_t(params_.max_neighbours));
      if (gained > 0.0 && heap.contains(q) && -gained < heap.key(q)) heap.update(q, -gained);
    }
  }

  // Adds `to` to the neighbours of `from`; a full list first drops its dead
  // and keeps its nearest max_neighbours.
  void link(std::uint32_t from, std::uint32_t to) {
    if (nbrs_.full(from))
      nbrs_.trim(from, [&](std::uint32_t r) { return alive_[r] != 0; }, std::size_t(params_.max_neighbours));
    const glm::vec3 d = s_.dps[to].position - s_.dps[from].position;
    nbrs_.push(from, Neighbour{to, glm::dot(d, d)});
  }

  // Border DPs of different patches within reach of each other become neighbours.
  void link_patch_borders() {
    const std::uint32_t g = std::uint32_t(s_.grid);
    std::vector<std::uint32_t> border;
    std::vector<std::uint32_t> patch_of;
    float reach = 0.0f;
    for (std::size_t p = 0; p + 1 < s_.patch_first.size(); ++p)
      for (std::uint32_t i = 0; i < g; ++i)
        for (std::uint32_t j = 0; j < g; ++j) {
          if (i != 0 && j != 0 && i + 1 != g && j + 1 != g) continue;
          const std::uint32_t k = s_.patch_first[p] + i * g + j;
          border.push_back(k);
          patch_of.push_back(std::uint32_t(p));
          // Reach: twice the distance to the farthest in-patch neighbour.
          for (const Neighbour& q : nbrs_.of(k)) reach = std::max(reach, 2.0f * std::sqrt(q.distance2));
        }
    if (!(reach > 0.0f)) return;
    detail::SpatialHash cells(reach);
    for (std::uint32_t b = 0; b < border.size(); ++b) cells.insert(s_.dps[border[b]].position, b);
    constexpr std::size_t k_links = 4;
    std::vector<std::pair<float, std::uint32_t>> found;
    for (std::uint32_t b = 0; b < border.size(); ++b) {
      const glm::vec3 x = s_.dps[border[b]].position;
      found.clear();
      cells.any_near(x, [&](std::uint32_t o) {
        if (patch_of[o] != patch_of[b]) {
          const float d = glm::length(s_.dps[border[o]].position - x);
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

  const SampledModel& s_;
  SimplifyParams params_;
  std::uint32_t n_;
  NeighbourTable nbrs_;
  WitnessLists owned_;
  std::uint64_t witness_count_ = 0;
  std::vector<std::uint8_t> alive_;
  std::vector<std::uint32_t> mark_; // mark_[r] == stamp_: r is in the list being merged
  std::uint32_t stamp_ = 0;
  std::vector<std::pair<std::uint32_t, std::uint32_t>> orphans_moved_; // (new owner, witness)
  std::uint64_t uncovered_ = 0;
  double k0_ = 0.0;
  CoverageTolerance tol_;
};

} // namespace

Result<SimplifyResult> simplify(const Model& model, const SampledModel& sampled, const SimplifyParams& params,
                                const ProgressFn& progress) {
  if (params.witness_density < 1 || params.witness_density > 16)
    return make_error(ErrorCode::invalid_argument, "witness density must be 1..16");
  if (params.max_neighbours < 8) return make_error(ErrorCode::invalid_argument, "max_neighbours must be >= 8");
  const std::size_t g = std::size_t(sampled.grid);
  if (sampled.patch_first.size() != model.patches.size() + 1 || sampled.dps.size() != model.patches.size() * g * g)
    return make_error(ErrorCode::invalid_argument, "sampled DPs do not match the model's patches and grid");
  if (sampled.dps.size() >= UINT32_MAX / 2) return make_error(ErrorCode::out_of_range, "too many DPs to simplify");
  // Witnesses are indexed by 32 bits (WitnessLists).
  const std::size_t per_dp = std::size_t(params.witness_density) * std::size_t(params.witness_density);
  if (sampled.dps.size() * per_dp >= UINT32_MAX)
    return make_error(ErrorCode::out_of_range, "too many witnesses to simplify: lower the witness density");
  Simplifier simplifier(sampled, params, control_bounds(model).diagonal());
  if (Status s = simplifier.place_witnesses(relative_to(model, sampled.origin), progress); !s) return s.error();
  simplifier.build_neighbours();
  simplifier.settle_initial_owners();
  SimplifyResult result;
  simplifier.run(result, progress);
  return result;
}

SampledModel select_dps(const SampledModel& sampled, const std::vector<std::uint32_t>& kept) {
  SampledModel out;
  out.epsilon = sampled.epsilon;
  out.delta = sampled.delta;
  out.grid = sampled.grid;
  out.flipped = sampled.flipped;
  out.signed_volume = sampled.signed_volume;
  out.origin = sampled.origin;
  out.dps.reserve(kept.size());
  std::size_t k = 0;
  for (std::size_t p = 0; p + 1 < sampled.patch_first.size(); ++p) {
    out.patch_first.push_back(std::uint32_t(out.dps.size()));
    while (k < kept.size() && kept[k] < sampled.patch_first[p + 1]) out.dps.push_back(sampled.dps[kept[k++]]);
  }
  out.patch_first.push_back(std::uint32_t(out.dps.size()));
  return out;
}

} // namespace dp
