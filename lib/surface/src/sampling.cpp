#include <dp/geometry.hpp>
#include <dp/parallel.hpp>
#include <dp/sampling.hpp>

#include <glm/geometric.hpp>

#include <algorithm>
#include <cmath>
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
  dp.k_v = float(f.k_v);
  // Float rounding can reorder nearly equal magnitudes; keep |k_u| >= |k_v| exactly.
  if (std::fabs(dp.k_v) > std::fabs(dp.k_u)) dp.k_v = std::copysign(std::fabs(dp.k_u), dp.k_v);
  dp.diffuse = params.diffuse;
  dp.specular = params.specular;
  return dp;
}

// Median distance between grid-adjacent samples (along u and along v) over
// all patches; 0 for a 1 x 1 grid.
double median_spacing(const SampledModel& s, std::size_t n) {
  std::vector<float> d; // squared distances
  d.reserve(s.dps.size() * 2);
  for (std::size_t p = 0; p + 1 < s.patch_first.size(); ++p) {
    const DifferentialPoint* dps = s.dps.data() + s.patch_first[p];
    for (std::size_t i = 0; i < n; ++i)
      for (std::size_t j = 0; j < n; ++j) {
        const glm::vec3 x = dps[i * n + j].position;
        if (i + 1 < n) d.push_back(glm::dot(dps[(i + 1) * n + j].position - x, dps[(i + 1) * n + j].position - x));
        if (j + 1 < n) d.push_back(glm::dot(dps[i * n + j + 1].position - x, dps[i * n + j + 1].position - x));
      }
  }
  if (d.empty()) return 0.0;
  std::nth_element(d.begin(), d.begin() + std::ptrdiff_t(d.size() / 2), d.end());
  return std::sqrt(double(d[d.size() / 2])); // squared distances above: the median commutes with sqrt
}

// Samples patch pi (of a model relative to its origin) into its n x n slots
// of dps, u-major, and each DP's term of the volume integral into the same
// slots of volume_terms. Touches nothing else, so patches may run concurrently.
Status sample_patch(const Patch& patch, std::size_t pi, const SamplingParams& params,
                    std::vector<DifferentialPoint>& dps, std::vector<double>& volume_terms) {
  const std::size_t n = std::size_t(params.grid), first = pi * n * n;
  const double du = (patch.u1 - patch.u0) / double(n), dv = (patch.v1 - patch.v0) / double(n);
  return for_each_cell_centre(patch, n, [&](std::size_t i, std::size_t j, double u, double v,
                                            const SurfaceDerivatives& d) -> Status {
    SurfaceFrame frame;
    if (!frame_from_derivatives(d, 1, frame)) {
      Result<SurfaceFrame> r = surface_frame(patch, u, v, 1);
      if (!r) return make_error(r.error().code, "patch " + std::to_string(pi) + ": " + r.error().message);
      frame = r.value();
    }
    volume_terms[first + i * n + j] = glm::dot(d.p, glm::cross(d.pu, d.pv)) * du * dv;
    const DifferentialPoint dp = to_dp(frame, params);
    if (!is_finite(dp))
      return make_error(ErrorCode::non_finite, "patch " + std::to_string(pi) + ": sample at (u,v) = (" +
                                                   std::to_string(u) + ", " + std::to_string(v) +
                                                   ") does not fit in float32");
    dps[first + i * n + j] = dp;
    return {};
  });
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
  out.dps.resize(patches * n * n);
  for (std::size_t pi = 0; pi < patches; ++pi) out.patch_first.push_back(std::uint32_t(pi * n * n));
  // Each DP's term of the volume integral is kept and summed afterwards in
  // DP order, so the sum (and the orientation it decides) is bit for bit the
  // serial one whatever the threads.
  std::vector<double> volume_terms(out.dps.size());
  std::vector<Status> status(patches);
  parallel_for(
      patches, default_thread_count(),
      [&](std::size_t pi) { status[pi] = sample_patch(model.patches[pi], pi, params, out.dps, volume_terms); },
      [&](std::size_t handed_out) { report(progress, double(handed_out) / double(patches)); });
  for (Status& st : status)
    if (!st) return st.error();
  double volume6 = 0.0; // 3 x signed volume, by the divergence theorem: sum of p . (pu x pv) du dv
  for (double t : volume_terms) volume6 += t;
  out.patch_first.push_back(std::uint32_t(out.dps.size()));

  out.delta = params.delta > 0.0 ? params.delta : k_default_delta_spacings * median_spacing(out, n);
  if (!(out.delta > 0.0) || !std::isfinite(out.delta))
    return make_error(ErrorCode::degenerate, "model has zero extent; give delta explicitly");
  for (DifferentialPoint& dp : out.dps) {
    dp.lambda_u = half_width(dp.k_u, out.epsilon, out.delta);
    dp.lambda_v = half_width(dp.k_v, out.epsilon, out.delta);
  }
  out.signed_volume = volume6 / 3.0;
  out.flipped = params.orientation == Orientation::flip ||
                (params.orientation == Orientation::outward && out.signed_volume < 0.0);
  if (out.flipped)
    for (DifferentialPoint& dp : out.dps) flip_orientation(dp);
  return out;
}

} // namespace dp
