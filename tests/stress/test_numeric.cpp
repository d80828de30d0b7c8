// Numerical robustness: scale and offset invariance, the closed-form frame
// against an independent long-double evaluation on seeded random Bezier
// patches, and near-degenerate input through the whole pipeline
// (sample -> simplify -> dpq encode -> decode). Every case gives its
// measured outcome, finite DPs or a named error; none may give NaN/Inf or hang.
#include "../lib/random_model.hpp"
#include "../unit/analytic_surfaces.hpp"

#include <dp/codec.hpp>
#include <dp/coverage.hpp>
#include <dp/geometry.hpp>
#include <dp/model_check.hpp>
#include <dp/model_io.hpp>
#include <dp/sampling.hpp>
#include <dp/simplify.hpp>
#include <dp/store.hpp>
#include <dp/store_builder.hpp>

#include <glm/geometric.hpp>
#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <random>

namespace dp {
namespace {

struct Built {
  SampledModel dps;          // simplified, as stored
  std::size_t dpq_bytes = 0; // the serialised dpq store
  glm::dvec3 origin{0.0};    // as the store's header reads back
  std::vector<DifferentialPoint> decoded;
};

// The dpbuild pipeline in memory: sample, simplify, encode with dpq, serialise, decode every chunk.
Built build(const Model& model, int grid) {
  Built b;
  SamplingParams sp;
  sp.grid = grid;
  Result<SampledModel> sampled = sample_model(model, sp);
  EXPECT_TRUE(sampled.ok()) << (sampled.ok() ? "" : sampled.error().describe());
  if (!sampled) return b;
  Result<SimplifyResult> simp = simplify(model, sampled.value(), SimplifyParams{});
  EXPECT_TRUE(simp.ok()) << (simp.ok() ? "" : simp.error().describe());
  if (!simp) return b;
  b.dps = select_dps(sampled.value(), simp.value().kept);
  Result<StoreContents> contents = build_store_contents(b.dps, model.name, Codec::dpq);
  EXPECT_TRUE(contents.ok()) << (contents.ok() ? "" : contents.error().describe());
  if (!contents) return b;
  Result<std::vector<std::uint8_t>> bytes = serialize_store(contents.value());
  EXPECT_TRUE(bytes.ok()) << (bytes.ok() ? "" : bytes.error().describe());
  if (!bytes) return b;
  b.dpq_bytes = bytes.value().size();
  Result<StoreView> view = StoreView::parse(bytes.value(), "in-memory");
  EXPECT_TRUE(view.ok()) << (view.ok() ? "" : view.error().describe());
  if (!view) return b;
  b.origin = view.value().header().origin;
  for (std::size_t i = 0; i < view.value().chunks().size(); ++i) {
    std::vector<DifferentialPoint> chunk;
    const Status st = dp::decode_chunk(view.value(), i, chunk);
    EXPECT_TRUE(st.ok()) << (st.ok() ? "" : st.error().describe());
    b.decoded.insert(b.decoded.end(), chunk.begin(), chunk.end());
  }
  return b;
}

std::size_t count_nonfinite(std::span<const DifferentialPoint> dps) {
  std::size_t n = 0;
  for (const DifferentialPoint& d : dps) n += is_finite(d) ? 0 : 1;
  return n;
}

double angle_deg(const glm::vec3& a, const glm::vec3& b) {
  const double c = std::clamp(double(glm::dot(a, b)) / (glm::length(a) * glm::length(b)), -1.0, 1.0);
  return std::acos(c) * 180.0 / M_PI;
}

struct Invariance {
  std::size_t dps = 0, base_dps = 0, bytes = 0, base_bytes = 0;
  double worst_pos = 0, worst_angle = 0, worst_k = 0; // position / (s diag), degrees, relative
};

// The teapot mapped to s x + t against the unmoved one: the simplified
// stores, and the unsimplified samples compared one to one (same grid, same order).
Invariance compare_transformed(double s, const glm::dvec3& t) {
  const Model teapot = builtin_model("teapot").value();
  const int grid = 24;
  const Model moved = transformed_model(teapot, s, t);
  const Built base = build(teapot, grid), b = build(moved, grid);
  EXPECT_EQ(count_nonfinite(b.dps.dps), 0u);
  EXPECT_EQ(count_nonfinite(b.decoded), 0u);
  Invariance r{b.dps.dps.size(), base.dps.dps.size(), b.dpq_bytes, base.dpq_bytes};
  SamplingParams sp;
  sp.grid = grid;
  const SampledModel s0 = sample_model(teapot, sp).value(), s1 = sample_model(moved, sp).value();
  EXPECT_EQ(s0.dps.size(), s1.dps.size());
  const double diag = control_bounds(teapot).diagonal();
  EXPECT_EQ(b.origin, s1.origin) << "the store carries the sampling's origin";
  const double floor = 1e-3 / diag; // curvatures below it count as flat: compared absolutely
  for (std::size_t i = 0; i < std::min(s0.dps.size(), s1.dps.size()); ++i) {
    const DifferentialPoint &a = s0.dps[i], &q = s1.dps[i];
    // World positions, in double: origin + the float position relative to it.
    const glm::dvec3 expect = s * (s0.origin + glm::dvec3(a.position)) + t;
    r.worst_pos = std::max(r.worst_pos, glm::length(s1.origin + glm::dvec3(q.position) - expect) / (s * diag));
    r.worst_angle = std::max({r.worst_angle, angle_deg(a.normal, q.normal), angle_deg(a.dir_u, q.dir_u),
                              angle_deg(a.dir_v, q.dir_v)});
    r.worst_k = std::max({r.worst_k, std::fabs(s * q.k_u - a.k_u) / std::max(std::fabs(double(a.k_u)), floor),
                          std::fabs(s * q.k_v - a.k_v) / std::max(std::fabs(double(a.k_v)), floor)});
  }
  std::printf("scale %g offset (%.17g, %.17g, %.17g), origin (%.17g, %.17g, %.17g): %zu DPs kept (unmoved %zu), dpq %zu bytes (unmoved %zu, ratio %.4f); worst "
              "position error %.3g of the diagonal, frame %.3g deg, curvature %.3g relative\n",
              s, t.x, t.y, t.z, s1.origin.x, s1.origin.y, s1.origin.z, r.dps, r.base_dps, r.bytes, r.base_bytes, double(r.bytes) / double(r.base_bytes), r.worst_pos,
              r.worst_angle, r.worst_k);
  return r;
}

// The teapot scaled by 1e-6 and 1e6 gives the same DPs up to scale:
// sampling, the default delta, simplification and dpq's bounds are all
// relative to the model, so the same DPs are kept, positions and
// s * curvatures agree to float rounding (2^-24 ~ 6e-8; bounds 1e-6 and
// 1e-5), frames to 0.001 degree, and the dpq store is within 2% in size.
TEST(StressNumeric, TeapotScaleInvariance) {
  for (double s : {1e-6, 1e6}) {
    SCOPED_TRACE("scale " + std::to_string(s));
    const Invariance r = compare_transformed(s, glm::dvec3(0.0));
    EXPECT_NEAR(double(r.dps) / double(r.base_dps), 1.0, 0.01);
    EXPECT_NEAR(double(r.bytes) / double(r.base_bytes), 1.0, 0.02);
    EXPECT_LE(r.worst_pos, 1e-6);
    EXPECT_LE(r.worst_angle, 1e-3);
    EXPECT_LE(r.worst_k, 1e-5);
  }
}

// Two offsets 1e6 from the origin: along x (the origin lands on it exactly,
// so relative control points are the unmoved ones to 1e-10) and along a
// diagonal with no round coordinate (the relative frame is the unmoved one
// shifted by up to half the origin's rounding step).
const glm::dvec3 k_far_offsets[] = {{1e6, 0.0, 0.0}, {577350.2691896258, -577350.2691896258, 577350.2691896258}};

// Moved 1e6 from the origin the DPs are as precise as the unmoved ones:
// sampling evaluates the patches relative to the model's origin (1e6 away),
// in double, and stores float positions relative to it, so world positions
// (origin + position, in double) agree to float rounding of model-sized
// values, frames and curvatures as in TeapotScaleInvariance. Before the
// origin, positions rounded to 2^-24 x 1e6 (0.4% of the diagonal) and frames
// lost 0.05 degree to derivatives cancelling 1e6-sized control points.
TEST(StressNumeric, TeapotFarFromOriginKeepsItsPrecision) {
  for (const glm::dvec3& t : k_far_offsets) {
    SCOPED_TRACE("offset " + std::to_string(t.x));
    const Invariance r = compare_transformed(1.0, t);
    EXPECT_LE(r.worst_pos, 1e-6);
    EXPECT_LE(r.worst_angle, 1e-3);
    EXPECT_LE(r.worst_k, 1e-5);
  }
}

// The same DPs give the same store: without the origin, the rounded
// positions looked like a rough surface to simplification, which kept about
// 2x the DPs (4935 against 2389 at grid 24) in a dpq store 1.8x larger.
TEST(StressNumeric, TeapotFarFromOriginSameStore) {
  for (const glm::dvec3& t : k_far_offsets) {
    SCOPED_TRACE("offset " + std::to_string(t.x));
    const Invariance r = compare_transformed(1.0, t);
    EXPECT_NEAR(double(r.dps) / double(r.base_dps), 1.0, 0.01);
    EXPECT_NEAR(double(r.bytes) / double(r.base_bytes), 1.0, 0.05);
  }
}

// ---- Random Bezier patches against a long-double reference -----------------

using Vec3L = std::array<long double, 3>;

long double dotl(const Vec3L& a, const Vec3L& b) { return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]; }
Vec3L crossl(const Vec3L& a, const Vec3L& b) {
  return {a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]};
}

// Bernstein basis of degree n and its first two derivatives at t, in long double.
void bernstein(int n, long double t, long double* b, long double* d1, long double* d2) {
  auto basis = [&](int deg, int i) -> long double {
    if (i < 0 || i > deg) return 0.0L;
    long double binom = 1.0L;
    for (int k = 1; k <= i; ++k) binom = binom * (deg - i + k) / k;
    return binom * std::pow(t, (long double)i) * std::pow(1.0L - t, (long double)(deg - i));
  };
  for (int i = 0; i <= n; ++i) {
    b[i] = basis(n, i);
    d1[i] = n >= 1 ? n * (basis(n - 1, i - 1) - basis(n - 1, i)) : 0.0L;
    d2[i] = n >= 2 ? n * (n - 1) * (basis(n - 2, i - 2) - 2 * basis(n - 2, i - 1) + basis(n - 2, i)) : 0.0L;
  }
}

struct ReferenceFrame {
  long double k1 = 0, k2 = 0; // signed, k1 >= k2, with the normal along pu x pv
  Vec3L d1{};                 // direction of k1
  Vec3L normal{};
  long double cross_len_ratio = 0; // |pu x pv| / (|pu|^2 + |pv|^2): conditioning
};

// Textbook evaluation, independent of geometry.cpp: derivatives from the
// Bernstein form, shape operator W = I^-1 II, eigenvalues by the quadratic
// formula, all in long double.
ReferenceFrame reference_frame(int n, int m, const std::vector<glm::dvec3>& pts, long double u, long double v) {
  std::vector<long double> bu(n + 1), du(n + 1), ddu(n + 1), bv(m + 1), dv(m + 1), ddv(m + 1);
  bernstein(n, u, bu.data(), du.data(), ddu.data());
  bernstein(m, v, bv.data(), dv.data(), ddv.data());
  Vec3L pu{}, pv{}, puu{}, puv{}, pvv{};
  for (int i = 0; i <= n; ++i)
    for (int j = 0; j <= m; ++j)
      for (int k = 0; k < 3; ++k) {
        const long double x = pts[std::size_t(i * (m + 1) + j)][k];
        pu[k] += du[i] * bv[j] * x;
        pv[k] += bu[i] * dv[j] * x;
        puu[k] += ddu[i] * bv[j] * x;
        puv[k] += du[i] * dv[j] * x;
        pvv[k] += bu[i] * ddv[j] * x;
      }
  ReferenceFrame r;
  Vec3L c = crossl(pu, pv);
  const long double len = std::sqrt(dotl(c, c));
  r.cross_len_ratio = len / (dotl(pu, pu) + dotl(pv, pv));
  for (auto& x : c) x /= len;
  r.normal = c;
  const long double E = dotl(pu, pu), F = dotl(pu, pv), G = dotl(pv, pv);
  const long double L = dotl(puu, c), M = dotl(puv, c), N = dotl(pvv, c);
  const long double det = E * G - F * F;
  // Curvature positive toward the normal: W = I^-1 II, eigenvalues k.
  const long double w11 = (G * L - F * M) / det, w12 = (G * M - F * N) / det;
  const long double w21 = (E * M - F * L) / det, w22 = (E * N - F * M) / det;
  const long double tr = w11 + w22, dt = w11 * w22 - w12 * w21;
  const long double disc = std::sqrt(std::max(0.0L, tr * tr / 4 - dt));
  r.k1 = tr / 2 + disc;
  r.k2 = tr / 2 - disc;
  // Eigenvector (a, b) in parameter space of k1, from the better row of W - k1 I.
  long double a, b;
  if (std::fabs(w12) + std::fabs(w11 - r.k1) >= std::fabs(w21) + std::fabs(w22 - r.k1)) {
    a = w12;
    b = r.k1 - w11;
  } else {
    a = r.k1 - w22;
    b = w21;
  }
  Vec3L d{a * pu[0] + b * pv[0], a * pu[1] + b * pv[1], a * pu[2] + b * pv[2]};
  const long double dl = std::sqrt(dotl(d, d));
  for (auto& x : d) x /= dl;
  r.d1 = d;
  return r;
}

// Seeded random bicubic (and a few other degrees) Bezier patches, control
// points in the unit cube: curvatures agree with the long-double reference to
// 1e-7 relative to the larger curvature magnitude (plus 1e-9 absolute), and
// the k1 direction to 1e-4 radians wherever k1 - k2 is at least 1e-3 of the
// magnitude (the direction is ill-posed near umbilics). Points whose
// parametrisation is nearly singular (|pu x pv| below 1e-3 of |pu|^2+|pv|^2)
// are skipped: there the frame is a limit, tested in test_curvature.
TEST(StressNumeric, RandomBezierPatchesMatchLongDoubleReference) {
  std::mt19937_64 rng(20260214);
  std::uniform_real_distribution<double> coord(-1.0, 1.0), param(0.0, 1.0);
  const int patches = 2000, points_per_patch = 8;
  double worst_k = 0, worst_dir = 0, worst_ortho = 0;
  int checked = 0, skipped = 0;
  for (int p = 0; p < patches; ++p) {
    const int n = 1 + int(rng() % 5), m = 1 + int(rng() % 5); // degrees 1..5
    std::vector<glm::dvec3> pts;
    for (int i = 0; i < (n + 1) * (m + 1); ++i) pts.emplace_back(coord(rng), coord(rng), coord(rng));
    const Patch patch = make_bezier_patch(n, m, pts).value();
    for (int s = 0; s < points_per_patch; ++s) {
      const double u = param(rng), v = param(rng);
      const ReferenceFrame ref = reference_frame(n, m, pts, u, v);
      Result<SurfaceFrame> f = surface_frame(patch, u, v, 1);
      ASSERT_TRUE(f.ok()) << "patch " << p << ": " << f.error().describe();
      const SurfaceFrame& fr = f.value();
      ASSERT_TRUE(std::isfinite(fr.k_u) && std::isfinite(fr.k_v)) << "patch " << p;
      worst_ortho = std::max({worst_ortho, std::fabs(glm::length(fr.normal) - 1), std::fabs(glm::length(fr.dir_u) - 1),
                              std::fabs(glm::dot(fr.dir_u, fr.dir_v)), std::fabs(glm::dot(fr.dir_u, fr.normal)),
                              glm::length(glm::cross(fr.dir_u, fr.dir_v) - fr.normal)});
      if (ref.cross_len_ratio < 1e-3L) {
        ++skipped;
        continue;
      }
      ++checked;
      const double kmax = std::max(std::fabs(double(ref.k1)), std::fabs(double(ref.k2)));
      const double hi = std::max(fr.k_u, fr.k_v), lo = std::min(fr.k_u, fr.k_v);
      const double err = std::max(std::fabs(hi - double(ref.k1)), std::fabs(lo - double(ref.k2))) / (kmax + 1e-9);
      worst_k = std::max(worst_k, err);
      EXPECT_LE(err, 1e-7) << "patch " << p << " at (" << u << ", " << v << "): k " << fr.k_u << ", " << fr.k_v
                           << " reference " << double(ref.k1) << ", " << double(ref.k2);
      if (double(ref.k1 - ref.k2) > 1e-3 * kmax) {
        const glm::dvec3 d1 = fr.k_u >= fr.k_v ? fr.dir_u : fr.dir_v;
        const glm::dvec3 rd(double(ref.d1[0]), double(ref.d1[1]), double(ref.d1[2]));
        const double sin_angle = glm::length(glm::cross(d1, rd)); // directions are lines: sign free
        worst_dir = std::max(worst_dir, sin_angle);
        EXPECT_LE(sin_angle, 1e-4) << "patch " << p << " at (" << u << ", " << v << ")";
      }
    }
  }
  std::printf("%d random patches: %d points checked, %d near-singular skipped; worst curvature error %.3g "
              "(relative to max |k|), worst direction %.3g rad, worst orthonormality %.3g\n",
              patches, checked, skipped, worst_k, worst_dir, worst_ortho);
  EXPECT_LE(worst_ortho, 1e-12);
  EXPECT_GT(checked, patches * points_per_patch * 9 / 10);
}

// Random bicubic patches as one model, through sampling, simplification and the
// codec: no NaN/Inf anywhere (RandomPatchesRenderFinite in the render tests draws them).
TEST(StressNumeric, RandomModelPipelineStaysFinite) {
  const Built b = build(test::random_bicubic_model(300, 7), 8);
  EXPECT_FALSE(b.dps.dps.empty());
  EXPECT_EQ(count_nonfinite(b.dps.dps), 0u);
  EXPECT_EQ(b.decoded.size(), b.dps.dps.size());
  EXPECT_EQ(count_nonfinite(b.decoded), 0u);
}

// ---- Near-degenerate input ---------------------------------------------------

Model one_patch(const std::string& name, Patch p) {
  Model m;
  m.name = name;
  m.patches.push_back(std::move(p));
  return m;
}

// What the dpbuild pipeline made of a degenerate model: the first refusal
// (stage and error), or the DPs kept, the holes they leave and the store decoded.
struct Outcome {
  std::string refused_at;        // "sample", "simplify", "holes", "encode"; empty when handled
  Error error;                   // the refusal
  std::size_t sampled = 0, kept = 0;
  std::uint64_t holes = 0, hole_samples = 0;
  std::size_t decoded = 0;       // DPs decoded from the serialised dpq store
};

// Samples at grid 12, simplifies, counts holes at 4x the grid, encodes with
// dpq and decodes; every DP on the way must be finite.
Outcome run_pipeline(const Model& model, const char* what) {
  Outcome o;
  const auto refuse = [&](const char* stage, const Error& e) {
    o.refused_at = stage, o.error = e;
    std::printf("%s: %s refused: %s\n", what, stage, e.describe().c_str());
    return o;
  };
  SamplingParams sp;
  sp.grid = 12;
  Result<SampledModel> sampled = sample_model(model, sp);
  if (!sampled) return refuse("sample", sampled.error());
  EXPECT_EQ(count_nonfinite(sampled.value().dps), 0u) << what;
  o.sampled = sampled.value().dps.size();
  Result<SimplifyResult> simp = simplify(model, sampled.value(), SimplifyParams{});
  if (!simp) return refuse("simplify", simp.error());
  const SampledModel kept = select_dps(sampled.value(), simp.value().kept);
  EXPECT_EQ(count_nonfinite(kept.dps), 0u) << what;
  o.kept = kept.dps.size();
  const double diag = control_bounds(model).diagonal();
  Result<HolesReport> holes = count_holes(relative_to(model, kept.origin), 4 * sp.grid, kept.flipped, kept.dps,
                                          default_coverage_tolerance(diag, kept.epsilon));
  if (!holes) return refuse("holes", holes.error());
  o.holes = holes.value().uncovered, o.hole_samples = holes.value().samples;
  std::printf("%s: %zu of %zu DPs kept, holes %llu of %llu\n", what, o.kept, o.sampled, (unsigned long long)o.holes,
              (unsigned long long)o.hole_samples);
  Result<StoreContents> contents = build_store_contents(kept, model.name, Codec::dpq);
  if (!contents) return refuse("encode", contents.error());
  Result<std::vector<std::uint8_t>> bytes = serialize_store(contents.value());
  EXPECT_TRUE(bytes.ok()) << (bytes ? "" : bytes.error().describe());
  Result<StoreView> view = bytes ? StoreView::parse(bytes.value(), what) : Result<StoreView>(bytes.error());
  EXPECT_TRUE(view.ok()) << (view ? "" : view.error().describe());
  for (std::size_t i = 0; view && i < view.value().chunks().size(); ++i) {
    std::vector<DifferentialPoint> chunk;
    EXPECT_TRUE(dp::decode_chunk(view.value(), i, chunk).ok()) << what;
    EXPECT_EQ(count_nonfinite(chunk), 0u) << what;
    o.decoded += chunk.size();
  }
  return o;
}

// Handled: `kept` of `sampled` DPs kept (as measured), `holes` of the 2304
// coverage samples uncovered, and every kept DP decoded from the dpq store.
void expect_handled(const Model& model, const char* what, std::size_t kept, std::size_t sampled,
                    std::uint64_t holes = 0) {
  const Outcome o = run_pipeline(model, what);
  EXPECT_EQ(o.refused_at, "") << what << ": " << o.error.describe();
  EXPECT_EQ(o.sampled, sampled) << what;
  EXPECT_EQ(o.kept, kept) << what;
  EXPECT_EQ(o.hole_samples, 2304u) << what;
  EXPECT_EQ(o.holes, holes) << what;
  EXPECT_EQ(o.decoded, o.kept) << what;
}

// Refused at `stage` with `code` and a message containing `message`.
void expect_refused(const Model& model, const char* what, const char* stage, ErrorCode code, const char* message) {
  const Outcome o = run_pipeline(model, what);
  EXPECT_EQ(o.refused_at, stage) << what;
  EXPECT_EQ(o.error.code, code) << what << ": " << o.error.describe();
  EXPECT_NE(o.error.message.find(message), std::string::npos) << what << ": " << o.error.describe();
}

std::vector<glm::dvec3> bicubic_grid(double size, double height) {
  std::vector<glm::dvec3> pts;
  for (int i = 0; i < 4; ++i)
    for (int j = 0; j < 4; ++j)
      pts.emplace_back(size * i / 3.0, size * j / 3.0, height * ((i == 1 || i == 2) && (j == 1 || j == 2)));
  return pts;
}

// Each near-degenerate case has one measured outcome (grid 12, 144 DPs sampled):
// handled with the DPs kept and holes stated, or refused with a named error.
TEST(StressNumeric, NearDegenerateInputIsHandledOrRefused) {
  // Every control point within 1e-12 of (1, 2, 3). Relative to its origin
  // (the rounded centre, 2^-38 steps) this is an ordinary random bicubic patch
  // 1e-12 across, so it must be handled exactly as the same patch at unit size
  // around the world origin. (In float32 world positions, before the origin,
  // every sample rounded to one point and it was refused as zero extent.)
  // That random, self-intersecting patch leaves 6 of 2304 holes at 4x the grid
  // at every scale tried (1, 1e-6, 1e-12, at 0 and at (1, 2, 3)): a limit of
  // simplification on such a patch, not of scale, and not investigated here.
  {
    std::mt19937_64 rng(3);
    std::uniform_real_distribution<double> jitter(-1.0, 1.0);
    std::vector<glm::dvec3> unit, tiny;
    for (int i = 0; i < 16; ++i) unit.emplace_back(jitter(rng), jitter(rng), jitter(rng));
    for (const glm::dvec3& p : unit) tiny.push_back(glm::dvec3(1.0, 2.0, 3.0) + 1e-12 * p);
    // Measured: 52 of 144 kept, 6 holes, at both sizes.
    expect_handled(one_patch("unit", make_bezier_patch(3, 3, unit).value()), "random patch at unit size", 52, 144, 6);
    expect_handled(one_patch("coincident", make_bezier_patch(3, 3, tiny).value()), "coincident to 1e-12", 52, 144, 6);
  }
  // Zero area: all control points equal; and all on one line. Measured: refused by sampling.
  const char* no_frame = "no finite surface frame near";
  {
    std::vector<glm::dvec3> pts(16, glm::dvec3(1.0, 1.0, 1.0));
    expect_refused(one_patch("point", make_bezier_patch(3, 3, pts).value()), "zero-area (one point)", "sample",
                   ErrorCode::degenerate, no_frame);
    std::vector<glm::dvec3> line;
    for (int i = 0; i < 4; ++i)
      for (int j = 0; j < 4; ++j) line.emplace_back(i + j, 0.0, 0.0);
    expect_refused(one_patch("line", make_bezier_patch(3, 3, line).value()), "zero-area (a line)", "sample",
                   ErrorCode::degenerate, no_frame);
  }
  // Folded onto itself: the u control rows go out and come back, so the
  // surface doubles over along u = 0.5 (pu vanishes on the fold line).
  // Measured: handled, 22 of 144 kept, no holes.
  {
    std::vector<glm::dvec3> pts;
    const double xs[4] = {0.0, 1.0, 1.0, 0.0};
    for (int i = 0; i < 4; ++i)
      for (int j = 0; j < 4; ++j) pts.emplace_back(xs[i], j / 3.0, 0.1 * (i == 1 || i == 2));
    expect_handled(one_patch("folded", make_bezier_patch(3, 3, pts).value()), "folded", 22, 144);
  }
  // A patch collapsed to 1e-12 in one direction (a sliver). Measured: refused by sampling.
  {
    std::vector<glm::dvec3> pts;
    for (int i = 0; i < 4; ++i)
      for (int j = 0; j < 4; ++j) pts.emplace_back(i / 3.0, 1e-12 * j, 0.2 * (i == 1 || i == 2));
    expect_refused(one_patch("sliver", make_bezier_patch(3, 3, pts).value()), "sliver 1e-12 wide", "sample",
                   ErrorCode::degenerate, no_frame);
  }
}

// Spheres of radius 1e-9 to 1e9 (curvatures 1e9 to 1e-9) and bumps of
// height 1e-9 x their size: finite DPs, correct curvature, no holes, and the
// same DPs kept at every scale (measured: 40 of 144 for the spheres, 11 of
// 144 for both bumps).
TEST(StressNumeric, CurvaturesFrom1eMinus9To1e9) {
  for (double r : {1e-9, 1e-5, 1.0, 1e5, 1e9}) {
    const Model m = one_patch("sphere", test::sphere(r));
    SamplingParams sp;
    sp.grid = 12;
    Result<SampledModel> s = sample_model(m, sp);
    ASSERT_TRUE(s.ok()) << "radius " << r << ": " << s.error().describe();
    for (const DifferentialPoint& d : s.value().dps) {
      ASSERT_TRUE(is_finite(d)) << "radius " << r;
      ASSERT_NEAR(std::fabs(d.k_u) * r, 1.0, 1e-4) << "radius " << r;
    }
    char what[64];
    std::snprintf(what, sizeof what, "sphere radius %g", r);
    expect_handled(m, what, 40, 144);
  }
  for (double h : {1e-9, 1e-3}) {
    char what[64];
    std::snprintf(what, sizeof what, "bump of relative height %g", h);
    expect_handled(one_patch("bump", make_bezier_patch(3, 3, bicubic_grid(1.0, h)).value()), what, 11, 144);
  }
}

// check_model (dpbuild --check) finds what it claims to: a tilted frame, a
// NaN and a missing DP each show up; the intact sphere passes.
TEST(StressNumeric, ModelCheckFindsBrokenDps) {
  const Model m = one_patch("sphere", test::sphere(1.0));
  SamplingParams sp;
  sp.grid = 10;
  const SampledModel s = sample_model(m, sp).value();
  const ModelCheck good = check_model(m, s.dps, s.flipped, s.epsilon, 10, 40).value();
  EXPECT_LT(good.worst_curvature_error, 1e-5);
  EXPECT_LT(good.worst_orthonormality, 1e-6);
  EXPECT_EQ(good.holes.uncovered, 0u);
  EXPECT_EQ(good.nonfinite_dps, 0u);
  std::vector<DifferentialPoint> broken = s.dps;
  broken[3].dir_u = glm::normalize(broken[3].dir_u + broken[3].normal);
  broken[5].k_u = NAN;
  broken.erase(broken.begin() + 20, broken.begin() + 80); // six of ten rows: rectangles overlap by 3 spacings
  const ModelCheck bad = check_model(m, broken, s.flipped, s.epsilon, 10, 40).value();
  EXPECT_GT(bad.worst_orthonormality, 0.5);
  EXPECT_EQ(bad.nonfinite_dps, 1u);
  EXPECT_GT(bad.holes.uncovered, 0u);
}

} // namespace
} // namespace dp
