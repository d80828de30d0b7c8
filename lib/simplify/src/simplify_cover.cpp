// Greedy set cover of witnesses by DP rectangles (simplify_cover.hpp).
#include <dp/simplify_cover.hpp>

#include "spatial_hash.hpp"

#include <dp/parallel.hpp>

#include <glm/geometric.hpp>

#include <algorithm>
#include <cmath>
#include <queue>
#include <string>

namespace dp {
namespace {

constexpr std::uint32_t k_unowned = UINT32_MAX;
constexpr std::size_t k_block = 256; // DPs per parallel work item

float largest_reach(std::span<const DifferentialPoint> dps, const CoverageTolerance& tol) {
  float reach = 0.0f;
  for (const DifferentialPoint& q : dps) reach = std::max(reach, coverage_radius(q, tol));
  return reach;
}

// For every DP, the witnesses it covers, ascending: with their margins, or
// for a witness no DP covers so (where DPs are sparse, or at a mesh's
// border), without its margin, so that it is still owned by one.
std::vector<std::vector<std::uint32_t>> coverage_lists(std::span<const DifferentialPoint> dps,
                                                       std::span<const CoverWitness> witnesses,
                                                       const CoverageTolerance& tol, const ProgressFn& progress) {
  detail::SpatialHash cells(largest_reach(dps, tol));
  for (std::uint32_t w = 0; w < witnesses.size(); ++w) cells.insert(witnesses[w].sample.position, w);
  cells.build();
  std::vector<std::vector<std::uint32_t>> lists(dps.size());
  const std::size_t blocks = (dps.size() + k_block - 1) / k_block;
  // Pass 0 tests with margins; pass 1 adds the witnesses pass 0 left to no DP, without.
  std::vector<std::uint8_t> has_coverer(witnesses.size(), 0);
  for (int pass = 0; pass < 2; ++pass) {
    parallel_for(
        blocks, default_thread_count(),
        [&](std::size_t b) {
          for (std::size_t d = b * k_block; d < std::min(dps.size(), (b + 1) * k_block); ++d) {
            const DifferentialPoint& q = dps[d];
            const float r = coverage_radius(q, tol);
            cells.any_near(q.position, [&](std::uint32_t w) {
              const CoverWitness& x = witnesses[w];
              if (pass == 1 && has_coverer[w]) return false;
              const float margin = pass == 0 ? x.margin : 0.0f;
              if (glm::length(x.sample.position - q.position) <= r + margin && covers(q, x.sample, tol, margin))
                lists[d].push_back(w);
              return false;
            });
            std::sort(lists[d].begin(), lists[d].end());
          }
        },
        [&](std::size_t handed_out) { report(progress, 0.25 * (pass + double(handed_out) / double(blocks))); });
    if (pass == 0)
      for (const auto& list : lists)
        for (std::uint32_t w : list) has_coverer[w] = 1;
  }
  return lists;
}

std::uint32_t unowned_in(const std::vector<std::uint32_t>& list, const std::vector<std::uint32_t>& owner) {
  std::uint32_t n = 0;
  for (std::uint32_t w : list) n += owner[w] == k_unowned ? 1u : 0u;
  return n;
}

// Greedy cover leaves DPs whose every witness later picks cover too: drop
// them, those covering the fewest first, while each witness keeps a coverer.
void drop_redundant(const std::vector<std::vector<std::uint32_t>>& lists, std::vector<std::uint32_t>& kept) {
  std::size_t witnesses = 0;
  for (const auto& list : lists)
    for (std::uint32_t w : list) witnesses = std::max<std::size_t>(witnesses, w + 1);
  std::vector<std::uint32_t> coverers(witnesses, 0);
  for (std::uint32_t d : kept)
    for (std::uint32_t w : lists[d]) ++coverers[w];
  std::stable_sort(kept.begin(), kept.end(), [&](std::uint32_t a, std::uint32_t b) { return lists[a].size() < lists[b].size(); });
  std::vector<std::uint32_t> still;
  still.reserve(kept.size());
  for (std::uint32_t d : kept) {
    const bool redundant = std::all_of(lists[d].begin(), lists[d].end(), [&](std::uint32_t w) { return coverers[w] >= 2; });
    if (!redundant) {
      still.push_back(d);
      continue;
    }
    for (std::uint32_t w : lists[d]) --coverers[w];
  }
  kept = std::move(still);
}

} // namespace

Result<CoverResult> simplify_by_cover(std::span<const DifferentialPoint> dps, double epsilon,
                                      std::span<const CoverWitness> witnesses, double diagonal,
                                      const CoverParams& params, const ProgressFn& progress) {
  if (dps.empty()) return make_error(ErrorCode::invalid_argument, "simplify_by_cover: no DPs");
  if (!(epsilon > 0 && epsilon <= 1)) return make_error(ErrorCode::invalid_argument, "simplify_by_cover: epsilon must be in (0, 1]");
  if (!(diagonal > 0) || !std::isfinite(diagonal))
    return make_error(ErrorCode::invalid_argument, "simplify_by_cover: the diagonal must be positive and finite");
  if (dps.size() >= (1u << 31) || witnesses.size() >= (1u << 31))
    return make_error(ErrorCode::out_of_range, "simplify_by_cover: more than 2^31 DPs or witnesses");
  for (std::size_t w = 0; w < witnesses.size(); ++w)
    if (!(witnesses[w].margin >= 0.0f) || !std::isfinite(witnesses[w].margin))
      return make_error(ErrorCode::invalid_argument, "simplify_by_cover: witness " + std::to_string(w) + " has a bad margin");
  CoverageTolerance tol = default_coverage_tolerance(diagonal, epsilon);
  tol.reserve_relative = float(params.reserve_relative);
  tol.reserve_absolute = float(params.reserve_diagonal_fraction * diagonal);
  const std::vector<std::vector<std::uint32_t>> lists = coverage_lists(dps, witnesses, tol, progress);

  CoverResult result;
  result.witnesses = witnesses.size();
  std::vector<std::uint32_t> owner(witnesses.size(), k_unowned);
  std::vector<char> coverable(witnesses.size(), 0);
  for (const auto& list : lists)
    for (std::uint32_t w : list) coverable[w] = 1;
  std::uint64_t left = 0;
  for (char c : coverable) left += c ? 1 : 0;
  result.uncovered_witnesses = witnesses.size() - left;
  const std::uint64_t to_own = left;

  // Max-heap on (gain, lower index first); gains only fall, so a popped
  // entry whose recomputed gain is unchanged is the best there is.
  std::priority_queue<std::pair<std::uint32_t, std::uint32_t>> heap;
  for (std::uint32_t d = 0; d < lists.size(); ++d)
    if (!lists[d].empty()) heap.emplace(std::uint32_t(lists[d].size()), UINT32_MAX - d);
  while (left > 0 && !heap.empty()) {
    const auto [gain, key] = heap.top();
    heap.pop();
    const std::uint32_t d = UINT32_MAX - key;
    const std::uint32_t now = unowned_in(lists[d], owner);
    if (now != gain) {
      if (now > 0) heap.emplace(now, key);
      continue;
    }
    for (std::uint32_t w : lists[d])
      if (owner[w] == k_unowned) owner[w] = d;
    left -= now;
    result.kept.push_back(d);
    report(progress, 0.5 + 0.5 * double(to_own - left) / double(std::max<std::uint64_t>(to_own, 1)));
  }
  drop_redundant(lists, result.kept);
  std::sort(result.kept.begin(), result.kept.end());
  return result;
}

std::vector<SurfaceSample> witness_samples(std::span<const CoverWitness> witnesses) {
  std::vector<SurfaceSample> samples;
  samples.reserve(witnesses.size());
  for (const CoverWitness& w : witnesses) samples.push_back(w.sample);
  return samples;
}

std::vector<std::uint8_t> covered_samples(std::span<const SurfaceSample> samples, std::span<const DifferentialPoint> dps,
                                          const CoverageTolerance& tol) {
  std::vector<std::uint8_t> covered(samples.size(), 0);
  if (dps.empty()) return covered;
  detail::SpatialHash cells(largest_reach(dps, tol));
  for (std::uint32_t d = 0; d < dps.size(); ++d) cells.insert(dps[d].position, d);
  cells.build();
  const std::size_t blocks = (samples.size() + k_block - 1) / k_block;
  parallel_for(blocks, default_thread_count(), [&](std::size_t b) {
    for (std::size_t i = b * k_block; i < std::min(samples.size(), (b + 1) * k_block); ++i)
      covered[i] = cells.any_near(samples[i].position, [&](std::uint32_t d) { return covers(dps[d], samples[i], tol); });
  });
  return covered;
}

HolesReport count_holes_at(std::span<const SurfaceSample> samples, std::span<const DifferentialPoint> dps,
                           const CoverageTolerance& tol) {
  HolesReport report;
  report.samples = samples.size();
  for (std::uint8_t c : covered_samples(samples, dps, tol)) report.uncovered += c ? 0 : 1;
  return report;
}

} // namespace dp
