#include <dp/simplify.hpp>

#include "border_fixup.hpp"
#include "tile_pass.hpp"

#include <dp/parallel.hpp>

#include <algorithm>
#include <cmath>
#include <string>

namespace dp {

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
  if (params.tile_dps < 1) return make_error(ErrorCode::invalid_argument, "tile_dps must be >= 1");
  const double diagonal = control_bounds(model).diagonal();
  const Model relative = relative_to(model, sampled.origin);
  detail::TileContext ctx{relative, sampled, params, default_coverage_tolerance(diagonal, sampled.epsilon), 0.0};
  ctx.k0 = std::sqrt(2.0 * sampled.epsilon - sampled.epsilon * sampled.epsilon) / sampled.delta;
  ctx.tol.reserve_relative = float(params.reserve_relative);
  ctx.tol.reserve_absolute = float(params.reserve_diagonal_fraction * diagonal);

  // Pass 1: every tile on its own, on all threads, each into its own slot.
  const std::vector<detail::Tile> tiles = detail::plan_tiles(sampled, params.tile_dps);
  std::vector<Result<detail::TileOutcome>> outcomes(tiles.size(), detail::TileOutcome{});
  const double tile_share = tiles.size() > 1 ? 0.9 : 1.0;
  parallel_for(
      tiles.size(), default_thread_count(), [&](std::size_t t) { outcomes[t] = detail::simplify_tile(ctx, tiles[t]); },
      [&](std::size_t handed_out) { report(progress, tile_share * double(handed_out) / double(tiles.size())); });
  SimplifyResult result;
  std::vector<std::uint8_t> alive(sampled.dps.size(), 0);
  std::vector<float> cell_radius;
  for (Result<detail::TileOutcome>& o : outcomes) {
    if (!o) return o.error();
    cell_radius.push_back(o.value().cell_radius);
    for (std::uint32_t id : o.value().kept) alive[id] = 1;
    result.prune_order.insert(result.prune_order.end(), o.value().pruned.begin(), o.value().pruned.end());
    result.uncovered_witnesses += o.value().uncovered;
    o = detail::TileOutcome{}; // free it
  }
  // Pass 2: the fix-up along the tile borders.
  Result<detail::FixupOutcome> fixup = detail::fix_tile_borders(ctx, tiles, cell_radius, alive);
  if (!fixup) return fixup.error();
  result.prune_order.insert(result.prune_order.end(), fixup.value().pruned.begin(), fixup.value().pruned.end());
  result.border_candidates = fixup.value().candidates;
  for (std::uint32_t p = 0; p < alive.size(); ++p)
    if (alive[p]) result.kept.push_back(p);
  result.witnesses = std::uint64_t(sampled.dps.size()) * std::uint64_t(per_dp);
  result.tiles = tiles.size();
  report(progress, 1.0);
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
