#include <dp/geometry.hpp>
#include <dp/parallel.hpp>
#include <dp/sampling.hpp>

#include "cell_grid.hpp"
#include "frame_lanes.hpp"

#include <glm/geometric.hpp>

#include <sys/mman.h>

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <span>
#include <string>

namespace dp {

double Bounds::diagonal() const { return glm::length(max - min); }

Bounds control_bounds(const Model& model) {
  Bounds b;
  bool first = true;
  for (const Patch& patch : model.patches)
    for (const glm::dvec4& c : patch.control) {
      const glm::dvec3 p = glm::dvec3(c) / c.w;
      if (first) b.min = b.max = p, first = false;
      b.min = glm::min(b.min, p);
      b.max = glm::max(b.max, p);
    }
  return b;
}

glm::dvec3 model_origin(const Model& model) {
  const Bounds b = control_bounds(model);
  const glm::dvec3 centre = 0.5 * (b.min + b.max);
  const double diag = b.diagonal();
  if (!(diag > 0.0) || !std::isfinite(diag)) return centre;
  int e = 0;
  std::frexp(diag, &e);
  const double step = std::ldexp(1.0, e); // the power of two at or above diag
  glm::dvec3 rounded;
  for (int k = 0; k < 3; ++k) {
    rounded[k] = step * std::round(centre[k] / step);
    if (!std::isfinite(rounded[k])) return centre;
  }
  return rounded;
}

Model transformed_model(const Model& model, double scale, const glm::dvec3& offset) {
  Model out = model;
  if (scale == 1.0 && offset == glm::dvec3(0.0)) return out; // no division by w: rational patches stay exact
  for (Patch& p : out.patches)
    for (glm::dvec4& c : p.control) c = glm::dvec4((scale * (glm::dvec3(c) / c.w) + offset) * c.w, c.w);
  return out;
}

Model relative_to(const Model& model, const glm::dvec3& origin) { return transformed_model(model, 1.0, -origin); }

void flip_orientation(DifferentialPoint& dp) {
  dp.normal = -dp.normal;
  dp.dir_v = -dp.dir_v; // dir_u x (-dir_v) = -normal: still right-handed
  dp.k_u = -dp.k_u;
  dp.k_v = -dp.k_v;
}

namespace {

// Widths come later, once delta is known.
DifferentialPoint to_dp(const SurfaceFrame& f, const SamplingParams& params) {
  DifferentialPoint dp;
  dp.position = glm::vec3(f.position);
  dp.normal = glm::vec3(f.normal);
  dp.dir_u = glm::vec3(f.dir_u);
  dp.dir_v = glm::vec3(f.dir_v);
  dp.k_u = float(f.k_u);
  dp.k_v = detail::ordered_k_v(dp.k_u, float(f.k_v));
  dp.diffuse = params.diffuse;
  dp.specular = params.specular;
  return dp;
}

// Writes lane l of a frame_lanes result as a DP: to_dp of the same frame, bit
// for bit. proto: a DP with everything else (zero widths, colours, no clip) set.
void write_lane_dp(const detail::FrameLanes& f, std::size_t l, const DifferentialPoint& proto, DifferentialPoint& dp) {
  static_assert(offsetof(DifferentialPoint, k_v) + sizeof(float) == offsetof(DifferentialPoint, lambda_u));
  dp.position = glm::vec3(f.position[0][l], f.position[1][l], f.position[2][l]);
  dp.normal = glm::vec3(f.normal[0][l], f.normal[1][l], f.normal[2][l]);
  dp.dir_u = glm::vec3(f.dir_u[0][l], f.dir_u[1][l], f.dir_u[2][l]);
  dp.dir_v = glm::vec3(f.dir_v[0][l], f.dir_v[1][l], f.dir_v[2][l]);
  dp.k_u = f.k_u[l];
  dp.k_v = f.k_v[l];
  constexpr std::size_t rest = offsetof(DifferentialPoint, lambda_u); // widths, colours, clip
  std::memcpy(reinterpret_cast<char*>(&dp) + rest, reinterpret_cast<const char*>(&proto) + rest, sizeof dp - rest);
}

// The DP at (u,v) of patch pi through the scalar path, for the points the
// lanes refuse: singular points (poles, collapsed edges) get surface_frame's
// limit frame; a point with no finite frame, or one past float32, is an error.
Status sample_point(const Patch& patch, std::size_t pi, double u, double v, const SurfaceDerivatives& d,
                    const SamplingParams& params, DifferentialPoint& out) {
  SurfaceFrame frame;
  if (!frame_from_derivatives(d, 1, frame)) {
    Result<SurfaceFrame> r = surface_frame(patch, u, v, 1);
    if (!r) return make_error(r.error().code, "patch " + std::to_string(pi) + ": " + r.error().message);
    frame = r.value();
  }
  const DifferentialPoint dp = to_dp(frame, params);
  if (!is_finite(dp))
    return make_error(ErrorCode::non_finite, "patch " + std::to_string(pi) + ": sample at (u,v) = (" +
                                                 std::to_string(u) + ", " + std::to_string(v) +
                                                 ") does not fit in float32");
  out = dp;
  return {};
}

// What the default delta needs from each patch: nothing (delta given), the
// squared distances between grid-adjacent samples (their median), or the
// largest squared distance between diagonal neighbours (the dense default).
enum class Spacing { none, median, diagonal };

// A patch's results besides its DPs.
struct PatchSums {
  double volume6 = 0.0;     // its DPs' terms of 3 x the signed volume, summed in DP order
  float max_diagonal2 = 0.0f; // Spacing::diagonal: the largest squared diagonal-neighbour distance
};

// Spacing figures between row i (just sampled) and row i - 1 of a patch's
// DPs, from the float32 positions: for Spacing::median the squared distances
// along v within row i and along u to row i - 1 are appended at *d2.
void row_spacing(const DifferentialPoint* dps, std::size_t n, std::size_t i, Spacing spacing, float*& d2,
                 PatchSums& sums) {
  const DifferentialPoint* row = dps + i * n;
  const DifferentialPoint* prev = row - n;
  if (spacing == Spacing::median) {
    for (std::size_t j = 0; j + 1 < n; ++j) {
      const glm::vec3 e = row[j + 1].position - row[j].position;
      *d2++ = glm::dot(e, e);
    }
    if (i > 0)
      for (std::size_t j = 0; j < n; ++j) {
        const glm::vec3 e = row[j].position - prev[j].position;
        *d2++ = glm::dot(e, e);
      }
  } else if (spacing == Spacing::diagonal && i > 0) {
    for (std::size_t j = 0; j + 1 < n; ++j) {
      const glm::vec3 a = prev[j].position - row[j + 1].position;
      const glm::vec3 b = row[j].position - prev[j + 1].position;
      sums.max_diagonal2 = std::max({sums.max_diagonal2, glm::dot(a, a), glm::dot(b, b)});
    }
  }
}

// Samples a patch (of a model relative to its origin) into its n x n DPs,
// u-major (widths 0), with its sums and, for Spacing::median, its
// 2 n (n - 1) squared spacings at d2. Touches nothing else, so patches may
// run concurrently. Regular points go through the lanes (cell_grid.hpp,
// frame_lanes.hpp), the rest through sample_point; either way each DP is
// what frame_from_derivatives or surface_frame gives at the cell centre.
Status sample_patch(const Patch& patch, std::size_t pi, const SamplingParams& params, Spacing spacing,
                    DifferentialPoint* dps, float* d2, PatchSums& sums) {
  constexpr std::size_t L = detail::k_lanes;
  const std::size_t n = std::size_t(params.grid);
  const double du = (patch.u1 - patch.u0) / double(n), dv = (patch.v1 - patch.v0) / double(n);
  detail::CellGrid grid(patch, n);
  detail::DerivativeLanes d;
  detail::FrameLanes f;
  DifferentialPoint proto;
  proto.diffuse = params.diffuse;
  proto.specular = params.specular;
  for (std::size_t i = 0; i < n; ++i) {
    grid.set_row(i);
    DifferentialPoint* row = dps + i * n;
    for (std::size_t b = 0; b < grid.blocks(); ++b) {
      grid.evaluate(b, d);
      detail::frame_lanes(d, f);
      const std::size_t j0 = b * L, lanes = std::min(L, n - j0);
      for (std::size_t l = 0; l < lanes; ++l) {
        sums.volume6 += f.volume[l] * du * dv;
        if (f.check[l] == 0.0) write_lane_dp(f, l, proto, row[j0 + l]);
        else if (Status s = sample_point(patch, pi, grid.u(i), grid.v(j0 + l), detail::lane_derivatives(d, l),
                                         params, row[j0 + l]);
                 !s)
          return s;
      }
    }
    row_spacing(dps, n, i, spacing, d2, sums);
  }
  return {};
}

// Faults [p, p + bytes) in with one call (Linux's MADV_POPULATE_WRITE)
// instead of one page fault per 4 KiB page on first touch: a grid-700 model's
// DPs are over a gigabyte (4% less CPU time at grid 700, same-run A/B). Only a
// hint: nothing changes where it is refused or unsupported. (Huge pages,
// MADV_HUGEPAGE, were tried: their zeroing took longer on this host.)
void prefault(void* p, std::size_t bytes) {
#ifdef MADV_POPULATE_WRITE
  constexpr std::uintptr_t page = 4096;
  const std::uintptr_t begin = (reinterpret_cast<std::uintptr_t>(p) + page - 1) & ~(page - 1);
  const std::uintptr_t end = (reinterpret_cast<std::uintptr_t>(p) + bytes) & ~(page - 1);
  if (end > begin) madvise(reinterpret_cast<void*>(begin), end - begin, MADV_POPULATE_WRITE);
#else
  (void)p, (void)bytes;
#endif
}

// The median of the squared spacings (the element nth_element would put at
// size / 2), square-rooted (the median commutes with sqrt); 0 when there are
// none (a 1 x 1 grid). A radix select on the float bits, which order like
// the values for non-negative floats: the high 16 bits, then the low 16 of
// the values sharing them; two passes, where nth_element takes several over
// an array of hundreds of megabytes at grid 700.
double median_spacing(const std::vector<float>& d2) {
  if (d2.empty()) return 0.0;
  auto bits = [](float x) { return std::bit_cast<std::uint32_t>(x); };
  std::vector<std::size_t> count(std::size_t(1) << 16, 0);
  for (float x : d2) ++count[bits(x) >> 16];
  std::size_t rank = d2.size() / 2; // of the median, among the values left
  std::uint32_t high = 0;
  while (rank >= count[high]) rank -= count[high++];
  std::fill(count.begin(), count.end(), 0);
  for (float x : d2)
    if (bits(x) >> 16 == high) ++count[bits(x) & 0xffffu];
  std::uint32_t low = 0;
  while (rank >= count[low]) rank -= count[low++];
  return std::sqrt(double(std::bit_cast<float>(high << 16 | low)));
}

// A clip must never take away the DP's own patch: the centre-line test of
// clip_to_edges can mistake a curled sheet of the same patch for the edge.
// The patch is sampled at four times the grid around each clipped DP (out
// to its half-widths), and each side is widened back to reach every point
// the unclipped rectangle holds (inside it, normal within 60 degrees, height
// within the rectangle's reach), plus the tangent length of one such step
// for the surface between them. Points past the patch's own domain are
// clamped onto it by evaluate(), so they are real surface too.
void keep_own_patch(const Patch& patch, std::size_t n, int orientation, std::span<DifferentialPoint> dps) {
  const double du = (patch.u1 - patch.u0) / double(n), dv = (patch.v1 - patch.v0) / double(n);
  std::vector<SurfaceDerivatives> d;
  for (std::size_t idx = 0; idx < dps.size(); ++idx) {
    DifferentialPoint& q = dps[idx];
    if (!is_clipped(q)) continue;
    const std::size_t i = idx / n, j = idx % n;
    const double cu = patch.u0 + (double(i) + 0.5) * du, cv = patch.v0 + (double(j) + 0.5) * dv;
    // Cells out to the rectangle: its reach over the smallest neighbouring cell side.
    const SurfaceDerivatives c = evaluate(patch, cu, cv);
    const double cell = std::max(1e-30, std::min(glm::length(c.pu) * du, glm::length(c.pv) * dv));
    const float step = float(0.25 * std::max(glm::length(c.pu) * du, glm::length(c.pv) * dv));
    const int reach = std::min(8 * int(n), int(std::ceil(4.0 * std::hypot(q.lambda_u, q.lambda_v) / cell)) + 4);
    std::vector<double> us, vs;
    for (int k = -reach; k <= reach; ++k) us.push_back(cu + 0.25 * k * du), vs.push_back(cv + 0.25 * k * dv);
    for (double& u : us) u = std::clamp(u, patch.u0, patch.u1);
    for (double& v : vs) v = std::clamp(v, patch.v0, patch.v1);
    d.resize(us.size() * vs.size());
    evaluate_grid(patch, us, vs, d);
    float ext[4];
    for (int s = 0; s < 4; ++s) ext[s] = clip_extent(q, RectSide(s));
    const float reach_h = std::hypot(q.lambda_u, q.lambda_v);
    for (const SurfaceDerivatives& x : d) {
      const glm::dvec3 nx = glm::cross(x.pu, x.pv) * double(orientation);
      const double len = glm::length(nx);
      if (!(len > 0.0) || glm::dot(nx, glm::dvec3(q.normal)) < 0.5 * len) continue;
      const glm::vec3 e = glm::vec3(x.p) - q.position;
      const float a = glm::dot(e, q.dir_u), b = glm::dot(e, q.dir_v), h = glm::dot(e, q.normal);
      if (std::fabs(a) > q.lambda_u || std::fabs(b) > q.lambda_v || std::fabs(h) > reach_h) continue;
      ext[a >= 0 ? 0 : 1] = std::max(ext[a >= 0 ? 0 : 1], std::fabs(a) + step);
      ext[b >= 0 ? 2 : 3] = std::max(ext[b >= 0 ? 2 : 3], std::fabs(b) + step);
    }
    for (int s = 0; s < 4; ++s) {
      const float lambda = s < 2 ? q.lambda_u : q.lambda_v;
      const int code = clip_code_for(ext[s] + 0.03f * lambda, lambda);
      if (code < clip_code(q, RectSide(s))) set_clip_code(q, RectSide(s), code);
    }
  }
}

// Clips every patch's DPs at the model's edges (or the given ones), on every core.
void clip_sampled(const Model& world, const Model& model, const SamplingParams& params, SampledModel& out) {
  EdgeSet found;
  if (!params.edges) found = find_clip_edges(world, params.crease_degrees);
  const EdgeSet& edges = params.edges ? *params.edges : found;
  const std::size_t patches = out.patch_first.size() - 1;
  std::vector<std::size_t> clipped(patches, 0);
  parallel_for(patches, default_thread_count(), [&](std::size_t p) {
    const std::size_t id = p < params.edge_patches.size() ? params.edge_patches[p] : p;
    std::span<DifferentialPoint> dps(out.dps.data() + out.patch_first[p], out.patch_first[p + 1] - out.patch_first[p]);
    if (clip_to_edges(edges, id, out.origin, dps) == 0) return;
    keep_own_patch(model.patches[p], std::size_t(out.grid), out.flipped ? -1 : 1, dps);
    for (const DifferentialPoint& q : dps) clipped[p] += is_clipped(q) ? 1 : 0;
  });
  for (std::size_t c : clipped) out.clipped += c;
}

} // namespace

Result<SampledModel> sample_model(const Model& world, const SamplingParams& params, const ProgressFn& progress) {
  if (params.grid < 1 || params.grid > 20000)
    return make_error(ErrorCode::invalid_argument, "grid must be 1..20000, got " + std::to_string(params.grid));
  if (!(params.epsilon > 0.0 && params.epsilon <= 1.0))
    return make_error(ErrorCode::invalid_argument, "epsilon must be in (0, 1], got " + std::to_string(params.epsilon));
  if (!std::isfinite(params.delta))
    return make_error(ErrorCode::invalid_argument, "delta must be finite");
  if (world.patches.empty()) return make_error(ErrorCode::invalid_argument, "model has no patches");
  for (std::size_t p = 0; p < world.patches.size(); ++p)
    if (Status s = validate_patch(world.patches[p]); !s)
      return make_error(s.error().code, "patch " + std::to_string(p) + ": " + s.error().message);

  SampledModel out;
  out.origin = model_origin(world);
  const Model model = relative_to(world, out.origin);
  out.grid = params.grid;
  out.epsilon = params.epsilon;

  const std::size_t n = std::size_t(params.grid), patches = model.patches.size();
  out.dps.reserve(patches * n * n);
  prefault(out.dps.data(), patches * n * n * sizeof(DifferentialPoint));
  out.dps.resize(patches * n * n);
  for (std::size_t pi = 0; pi < patches; ++pi) out.patch_first.push_back(std::uint32_t(pi * n * n));
  out.patch_first.push_back(std::uint32_t(out.dps.size()));
  const Spacing spacing = params.delta > 0.0 ? Spacing::none : params.dense ? Spacing::diagonal : Spacing::median;
  const std::size_t spacings = spacing == Spacing::median ? 2 * n * (n - 1) : 0; // per patch
  std::vector<float> d2;
  d2.reserve(patches * spacings);
  prefault(d2.data(), patches * spacings * sizeof(float));
  d2.resize(patches * spacings);
  // Each patch sums its own volume terms in DP order, and the patches' sums
  // are added in patch order, so the sum (and the orientation it decides) is
  // the same whatever the threads.
  std::vector<PatchSums> sums(patches);
  std::vector<Status> status(patches);
  parallel_for(
      patches, default_thread_count(),
      [&](std::size_t pi) {
        status[pi] = sample_patch(model.patches[pi], pi, params, spacing, out.dps.data() + out.patch_first[pi],
                                  d2.data() + pi * spacings, sums[pi]);
      },
      [&](std::size_t handed_out) { report(progress, double(handed_out) / double(patches)); });
  for (Status& st : status)
    if (!st) return st.error();
  double volume6 = 0.0; // 3 x signed volume, by the divergence theorem: sum of p . (pu x pv) du dv
  float max_diagonal2 = 0.0f;
  for (const PatchSums& ps : sums) volume6 += ps.volume6, max_diagonal2 = std::max(max_diagonal2, ps.max_diagonal2);

  // Half the largest diagonal (a cell's half-diagonal) for the dense default.
  out.delta = spacing == Spacing::none       ? params.delta
              : spacing == Spacing::diagonal ? k_dense_delta_margin * (0.5 * std::sqrt(double(max_diagonal2)))
                                             : k_default_delta_spacings * median_spacing(d2);
  if (!(out.delta > 0.0) || !std::isfinite(out.delta))
    return make_error(ErrorCode::degenerate, "model has zero extent; give delta explicitly");
  out.signed_volume = volume6 / 3.0;
  out.flipped = params.orientation == Orientation::flip ||
                (params.orientation == Orientation::outward && out.signed_volume < 0.0);
  const HalfWidths width(out.epsilon, out.delta);
  parallel_for(patches, default_thread_count(), [&](std::size_t pi) {
    for (std::size_t k = out.patch_first[pi]; k < out.patch_first[pi + 1]; ++k) {
      DifferentialPoint& dp = out.dps[k];
      dp.lambda_u = width(dp.k_u);
      dp.lambda_v = width(dp.k_v);
      if (out.flipped) flip_orientation(dp);
    }
  });
  if (params.clip_edges) clip_sampled(world, model, params, out);
  return out;
}

} // namespace dp
