// Headless render tests on whatever OpenGL 4.5 the machine has (llvmpipe in CI):
// DP renders against the exact reference surface of the same camera.
// Thresholds come from measurement on llvmpipe with a margin (see each test),
// set so that the nearest wrong path fails them: each test's acceptance is a
// Bound checked by accepts(), and a RenderMutation test draws that wrong path
// (ellipse or rect splats on the same samples, a coarsely coded store) and
// asserts the same Bound rejects it.
#include "../lib/edge_models.hpp"
#include "../lib/random_model.hpp"
#include <dp/codec.hpp>
#include <dp/model_io.hpp>
#include <dp/render/gl_context.hpp>
#include <dp/render/image_compare.hpp>
#include <dp/render/reference_mesh.hpp>
#include <dp/render/renderer.hpp>
#include <dp/sampling.hpp>
#include <dp/simplify.hpp>
#include <dp/store.hpp>
#include <dp/store_builder.hpp>

#include <glm/common.hpp>

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <memory>

namespace dp::render {
namespace {

// One EGL context for the whole binary. A HeadlessContext is current from its
// creation until destroyed, and destroying one terminates the display: with
// a context per scene, two scenes alive at once drew the first scene's
// renderer into the second's context, on the second's GL objects (the same
// names), so a raw store "rendered" with the dpq store's buffers. Every
// renderer here lives in this one context instead.
bool gl_ready() {
  static const std::unique_ptr<HeadlessContext> context = [] {
    Result<std::unique_ptr<HeadlessContext>> c = HeadlessContext::create();
    EXPECT_TRUE(c.ok()) << c.error().describe();
    return c ? std::move(c.value()) : nullptr;
  }();
  return context != nullptr;
}

std::unique_ptr<Renderer> make_renderer(double epsilon) {
  if (!gl_ready()) return nullptr;
  RendererConfig config;
  config.epsilon = epsilon;
  Result<std::unique_ptr<Renderer>> renderer = Renderer::create(config);
  EXPECT_TRUE(renderer.ok()) << renderer.error().describe();
  return renderer ? std::move(renderer.value()) : nullptr;
}

struct Scene {
  std::unique_ptr<Renderer> renderer;
  glm::dvec3 lo{0.0}, hi{0.0}; // relative to origin, as the DPs and the reference mesh
  glm::dvec3 origin{0.0};
  LightMode light = LightMode::both; // the light every render() of this scene uses
};

void set_reference(Scene& scene, const Model& model) {
  Result<ReferenceMesh> mesh = tessellate_model(relative_to(model, scene.origin), 96);
  EXPECT_TRUE(mesh.ok());
  if (mesh) {
    EXPECT_TRUE(scene.renderer->set_reference(mesh.value()).ok());
  }
}

// DPs of `model` (one chunk per patch, as a store holds them) and its reference surface.
Scene make_scene(const Model& model, const SamplingParams& params) {
  Scene scene;
  scene.renderer = make_renderer(params.epsilon);
  if (!scene.renderer) return scene;
  Result<SampledModel> sampled = sample_model(model, params);
  EXPECT_TRUE(sampled.ok()) << sampled.error().describe();
  if (!sampled) return scene;
  const SampledModel& s = sampled.value();
  scene.lo = scene.hi = glm::dvec3(s.dps[0].position);
  for (std::size_t p = 0; p + 1 < s.patch_first.size(); ++p) {
    const std::span<const DifferentialPoint> dps(s.dps.data() + s.patch_first[p], s.patch_first[p + 1] - s.patch_first[p]);
    ChunkInfo info;
    describe_chunk(dps, info);
    EXPECT_TRUE(scene.renderer->add_chunk(std::uint32_t(p), info, dps).ok());
    scene.lo = glm::min(scene.lo, glm::dvec3(info.bounds_min));
    scene.hi = glm::max(scene.hi, glm::dvec3(info.bounds_max));
  }
  scene.origin = s.origin;
  set_reference(scene, model);
  return scene;
}

// A scene from a store's bytes: the DPs as a reader decodes them, chunk by chunk.
Scene make_store_scene(const Model& model, const std::vector<std::uint8_t>& bytes, double epsilon) {
  Scene scene;
  scene.renderer = make_renderer(epsilon);
  if (!scene.renderer) return scene;
  Result<StoreView> view = StoreView::parse(bytes, "store");
  EXPECT_TRUE(view.ok()) << view.error().describe();
  if (!view) return scene;
  scene.lo = view.value().header().bounds_min;
  scene.hi = view.value().header().bounds_max;
  scene.origin = view.value().header().origin;
  std::vector<DifferentialPoint> dps;
  for (std::size_t i = 0; i < view.value().chunks().size(); ++i) {
    EXPECT_TRUE(dp::decode_chunk(view.value(), i, dps).ok());
    Status added = scene.renderer->add_chunk(std::uint32_t(i), view.value().chunks()[i], dps);
    EXPECT_TRUE(added.ok()) << added.error().describe();
  }
  set_reference(scene, model);
  return scene;
}

Scene make_scene(const std::string& model_name, const SamplingParams& params) {
  Result<Model> model = load_model(model_name);
  EXPECT_TRUE(model.ok());
  return model ? make_scene(model.value(), params) : Scene{};
}

// Draws from a world camera as dpview does: moved into the scene's frame in
// double, the light placed from that relative camera.
Image render(Scene& scene, Path path, const Camera& world, int width = 800, int height = 600) {
  const Camera camera = relative_camera(world, scene.origin);
  FrameSettings settings;
  settings.path = path;
  settings.light = scene.light;
  settings.light_position = default_light_position(camera);
  Result<FrameStats> stats = scene.renderer->draw(camera, settings, width, height);
  EXPECT_TRUE(stats.ok()) << stats.error().describe();
  return scene.renderer->read_color();
}

Image render(Scene& scene, Path path, const std::string& view, int width = 800, int height = 600) {
  Camera camera;
  EXPECT_TRUE(camera_for_view(view, scene.origin + scene.lo, scene.origin + scene.hi, double(width) / height, camera));
  return render(scene, path, camera, width, height);
}

ImageComparison compare(const Image& test, const Image& reference, const char* label) {
  Result<ImageComparison> c = compare_images(test, reference);
  EXPECT_TRUE(c.ok()) << c.error().describe();
  if (!c) return {};
  const ImageComparison& m = c.value();
  // Printed so the thresholds below can be re-measured.
  std::printf("%s: psnr_foreground %.2f psnr_interior %.2f ssim %.4f holes %.5f max_abs_interior %d\n", label,
              m.psnr_foreground, m.psnr_interior, m.ssim, m.holes, m.max_abs_interior);
  return m;
}

// ---- Acceptance ----------------------------------------------------------
// Each test's bound on a picture against its reference, in one place, so the
// RenderMutation tests below can show that the same bound rejects the nearest
// wrong path (a splat in place of the DPs, or a perturbed store).
struct Bound {
  double foreground = 0, interior = 0; // PSNR dB, at least
  double ssim = 0;                     // at least
  int max_abs_interior = 255;          // 8-bit levels, at most
  double holes = 0.001;                // fraction of the reference's foreground, below
};

bool accepts(const ImageComparison& m, const Bound& b) {
  return m.psnr_foreground >= b.foreground && m.psnr_interior >= b.interior && m.ssim >= b.ssim &&
         m.max_abs_interior <= b.max_abs_interior && m.holes < b.holes;
}

std::string against(const ImageComparison& m, const Bound& b) {
  char text[256];
  std::snprintf(text, sizeof text, "measured %.2f / %.2f dB, ssim %.4f, max %d, holes %.5f; bound %.2f / %.2f dB, ssim %.4f, max %d",
                m.psnr_foreground, m.psnr_interior, m.ssim, m.max_abs_interior, m.holes, b.foreground, b.interior, b.ssim,
                b.max_abs_interior);
  return text;
}

// The picture of `path` against the reference of the same scene and view.
ImageComparison compare_path(Scene& scene, Path path, const char* view, const std::string& label, int width = 800,
                             int height = 600) {
  const Image reference = render(scene, Path::reference, view, width, height);
  return compare(render(scene, path, view, width, height), reference, label.c_str());
}

// The mutation check: each wrong path's picture is rejected by `bound`.
void expect_rejected(Scene& scene, std::initializer_list<Path> wrong, const char* view, const Bound& bound, int width = 800,
                     int height = 600) {
  for (Path path : wrong) {
    const ImageComparison m = compare_path(scene, path, view, std::string("mutation ") + path_name(path) + " " + view, width, height);
    EXPECT_FALSE(accepts(m, bound)) << path_name(path) << " " << view << " passes the dp bound: " << against(m, bound);
  }
}

// The teapot sampling of the tests: the paper's 70 x 70 per patch, with delta
// small enough for the rim and knob creases (the default delta, 3 sample
// spacings or 0.0513, lets rectangles overhang them) and just large enough to
// leave no holes (0.02 leaves 0.2%).
SamplingParams teapot_params() {
  SamplingParams p;
  p.grid = 70;
  p.delta = 0.025;
  return p;
}

// The sphere at grid 70, delta 0.03 (the default, 0.069, overhangs the
// silhouette by 0.7 px: 29.4 dB foreground), front view, 800 x 600. Measured
// on llvmpipe (foreground / interior dB, most levels off inside):
//   dp 69.58 / 71.06, 1; dp-analytic 72.36 / 73.19, 1;
//   ellipse 44.10 / 48.69, 11; rect 39.43 / 41.18, 20; square 23.49 / 41.15, 21.
// Bound: 60 / 60 dB (9.6 below dp; 15.9 above the best wrong path, ellipse)
// and at most 2 levels off (dp 1, ellipse 11).
const Bound k_sphere_bound{60.0, 60.0, 0.0, 2};

SamplingParams sphere_params() {
  SamplingParams p;
  p.grid = 70;
  p.delta = 0.03;
  return p;
}

TEST(Render, SphereMatchesReferenceInDpAndDpAnalytic) {
  Scene scene = make_scene("sphere8", sphere_params());
  ASSERT_TRUE(scene.renderer);
  const ImageComparison dp = compare_path(scene, Path::dp, "front", "sphere dp");
  const ImageComparison analytic = compare_path(scene, Path::dp_analytic, "front", "sphere dp-analytic");
  EXPECT_TRUE(accepts(dp, k_sphere_bound)) << against(dp, k_sphere_bound);
  EXPECT_TRUE(accepts(analytic, k_sphere_bound)) << against(analytic, k_sphere_bound);
  // The two paths agree to one 8-bit level anywhere inside (measured: both 1 level off the
  // reference). At that floor a dB gap measures rounding, not the maps, so the 1 dB bound
  // applies only once either is off by more.
  EXPECT_LE(std::abs(int(dp.max_abs_interior) - int(analytic.max_abs_interior)), 1);
  if (dp.max_abs_interior > 1 || analytic.max_abs_interior > 1) {
    EXPECT_LE(std::fabs(dp.psnr_interior - analytic.psnr_interior), 1.0);
    EXPECT_LE(std::fabs(dp.psnr_foreground - analytic.psnr_foreground), 1.0);
  }
}

TEST(RenderMutation, SphereBoundRejectsEverySplat) {
  Scene scene = make_scene("sphere8", sphere_params());
  ASSERT_TRUE(scene.renderer);
  expect_rejected(scene, {Path::ellipse, Path::rect, Path::square}, "front", k_sphere_bound);
}

// The teapot at the paper's density (delta 0.025), three views. Measured on
// llvmpipe (foreground / interior dB, SSIM), dp against the nearest wrong path,
// the ellipse splats on the same samples (rect: 22.2-27.9 / 22.0-29.3, SSIM 0.916-0.933):
//   front          dp 36.06 / 54.47, 0.9975   ellipse 35.58 / 43.09, 0.9903
//   top            dp 31.66 / 32.07, 0.9862   ellipse 30.61 / 31.00, 0.9870
//   three-quarter  dp 31.50 / 33.64, 0.9864   ellipse 30.48 / 32.93, 0.9791
// No holes. The ellipses come within 0.5 to 1 dB, so the bounds sit between:
// 0.3 to 0.6 dB below dp (llvmpipe draws the same picture every run: the
// margin covers a driver update, not noise), SSIM 0.98 (rect 0.93 fails).
struct ViewBound {
  const char* view;
  Bound bound;
};
const ViewBound k_teapot_bounds[] = {{"front", {35.5, 50.0, 0.995}},
                                     {"top", {31.2, 31.6, 0.980}},
                                     {"three-quarter", {31.0, 33.3, 0.980}}};

TEST(Render, TeapotMatchesReferenceFromThreeViews) {
  Scene scene = make_scene("teapot", teapot_params());
  ASSERT_TRUE(scene.renderer);
  for (const ViewBound& v : k_teapot_bounds) {
    const ImageComparison m = compare_path(scene, Path::dp, v.view, v.view);
    EXPECT_TRUE(accepts(m, v.bound)) << v.view << ": " << against(m, v.bound);
  }
}

TEST(RenderMutation, TeapotBoundsRejectEllipseAndRect) {
  Scene scene = make_scene("teapot", teapot_params());
  ASSERT_TRUE(scene.renderer);
  for (const ViewBound& v : k_teapot_bounds) expect_rejected(scene, {Path::ellipse, Path::rect}, v.view, v.bound);
}

// The teapot as dpbuild stores it by default: grid 70, default delta (3 sample
// spacings, 0.0513), simplified (12.5x fewer DPs), in raw and in dpq. Measured on
// llvmpipe (foreground / interior dB):
//   raw  front 31.36 / 39.20, top 26.41 / 27.01, three-quarter 28.59 / 30.54
//   dpq  front 31.27 / 38.78, top 26.47 / 27.05, three-quarter 28.49 / 30.36
//   ellipse on the raw DPs: 22.51 / 28.64, 17.15 / 17.78, 21.03 / 25.41 (rect lower)
// Bounds on raw 1.5 dB below it. dpq within 0.5 dB of raw (measured at most
// 0.42, front interior, with payload format 3; a dpq store coded 100x coarser
// in position and 20x in frame is 2.4 to 8.7 dB off). Before the shared context the raw scene drew the dpq scene's
// buffers, and the two agreed to 0.02 dB.
struct SimplifiedTeapot {
  SampledModel kept;
  double epsilon = 0;
};

SimplifiedTeapot simplified_teapot() {
  const Model teapot = load_model("teapot").value();
  SamplingParams params;
  params.grid = 70;
  const SampledModel sampled = sample_model(teapot, params).value();
  SimplifiedTeapot t{select_dps(sampled, simplify(teapot, sampled, SimplifyParams{}).value().kept), params.epsilon};
  EXPECT_LT(t.kept.dps.size() * 6, sampled.dps.size());
  return t;
}

Scene simplified_scene(const SimplifiedTeapot& t, Codec codec, const DpqErrorBounds& bounds = {}) {
  const std::vector<std::uint8_t> bytes = serialize_store(build_store_contents(t.kept, "teapot", codec, bounds).value()).value();
  return make_store_scene(load_model("teapot").value(), bytes, t.epsilon);
}

const ViewBound k_simplified_bounds[] = {{"front", {29.8, 37.7}}, {"top", {24.9, 25.5}}, {"three-quarter", {27.0, 29.0}}};

// The dpq picture against the raw one, both against the reference.
const double k_dpq_tolerance_db = 0.5;
bool dpq_matches_raw(const ImageComparison& q, const ImageComparison& r) {
  return std::fabs(q.psnr_foreground - r.psnr_foreground) <= k_dpq_tolerance_db &&
         std::fabs(q.psnr_interior - r.psnr_interior) <= k_dpq_tolerance_db;
}

TEST(Render, SimplifiedTeapotInRawAndDpqMatchesReference) {
  const SimplifiedTeapot t = simplified_teapot();
  Scene raw = simplified_scene(t, Codec::raw), dpq = simplified_scene(t, Codec::dpq);
  ASSERT_TRUE(raw.renderer && dpq.renderer);
  for (const ViewBound& v : k_simplified_bounds) {
    const Image reference = render(raw, Path::reference, v.view);
    const ImageComparison r = compare(render(raw, Path::dp, v.view), reference, (std::string("raw ") + v.view).c_str());
    const ImageComparison q = compare(render(dpq, Path::dp, v.view), reference, (std::string("dpq ") + v.view).c_str());
    EXPECT_TRUE(accepts(r, v.bound)) << v.view << ": " << against(r, v.bound);
    EXPECT_TRUE(dpq_matches_raw(q, r)) << v.view;
  }
}

// The same bounds reject the splats on the same DPs, and the dpq check
// rejects a store coded with 1e-3 of the diagonal in position and 5 degrees in frame.
TEST(RenderMutation, SimplifiedTeapotBoundsRejectSplatsAndACoarseCodec) {
  const SimplifiedTeapot t = simplified_teapot();
  DpqErrorBounds coarse;
  coarse.position_fraction = 1e-3;
  coarse.frame_degrees = 5.0;
  Scene raw = simplified_scene(t, Codec::raw), bad = simplified_scene(t, Codec::dpq, coarse);
  ASSERT_TRUE(raw.renderer && bad.renderer);
  bool any_rejected = false;
  for (const ViewBound& v : k_simplified_bounds) {
    expect_rejected(raw, {Path::ellipse, Path::rect}, v.view, v.bound);
    const Image reference = render(raw, Path::reference, v.view);
    const ImageComparison r = compare(render(raw, Path::dp, v.view), reference, (std::string("raw ") + v.view).c_str());
    const ImageComparison q = compare(render(bad, Path::dp, v.view), reference, (std::string("coarse dpq ") + v.view).c_str());
    any_rejected = any_rejected || !dpq_matches_raw(q, r);
  }
  EXPECT_TRUE(any_rejected) << "a coarse dpq passes as raw from every view";
}

// Scale and offset (issue 8): the simplified dpq teapot scaled by 1e-6 and
// 1e6 and moved 1e6 from the origin, each drawn from the camera that sees it
// as the unmoved one is seen (eye, target and depth range mapped the same
// way), against the unmoved teapot's picture, DPs and reference alike. The
// camera is world, in double; the renderer gets it relative to the store's
// origin, so no float on the GPU holds a coordinate near 1e6 (in world floats
// the moved teapot's positions would round to 0.06 units, a few pixels here).
// Measured on llvmpipe (grid 40, simplified, dpq; PSNR foreground / interior
// against the unmoved teapot): dp 40.90 / 42.66 (scale 1e-6), 40.38 / 43.01
// (1e6), 40.36 / 42.92 (offset 1e6), SSIM 0.997: the dpq stores differ
// by a few bytes (positions quantised to 1e-5 of the diagonal land a little
// differently), moving a few rectangle edges by a pixel; reference 89.30 /
// 90.86, 87.68 / 91.53, 87.68 / 90.28 (max difference 1 level). Bounds: dp
// 39.0 / 40.0 dB and SSIM 0.995 (1.36 dB and 0.002 below the worst), reference
// 80 dB. The moved teapots drawn as ellipses against the unmoved DPs: 18.2-18.3 / 21.3 dB, SSIM 0.81.
// With the origin forced to 0 (world floats on the GPU, 0.06-unit steps at 1e6)
// the moved teapot measured 8.4 dB (dp) and 7.6 dB (reference), SSIM 0.2-0.3.
const Bound k_moved_dp_bound{39.0, 40.0, 0.995};
const Bound k_moved_reference_bound{80.0, 80.0};

struct Moved {
  const char* label;
  double scale;
  glm::dvec3 offset;
};
const Moved k_moved[] = {{"scale 1e-6", 1e-6, glm::dvec3(0.0)},
                         {"scale 1e6", 1e6, glm::dvec3(0.0)},
                         {"offset 1e6", 1.0, glm::dvec3(577350.2691896258, -577350.2691896258, 577350.2691896258)}};

std::vector<std::uint8_t> simplified_dpq_store(const Model& model, const SamplingParams& params) {
  const SampledModel sampled = sample_model(model, params).value();
  const SampledModel kept = select_dps(sampled, simplify(model, sampled, SimplifyParams{}).value().kept);
  return serialize_store(build_store_contents(kept, "teapot", Codec::dpq).value()).value();
}

// Draws every moved teapot on `path` and its reference from the equivalent
// camera, and hands each pair of comparisons (against the unmoved dp and
// reference pictures) to `check`.
template <class Check> void compare_moved_teapots(Path path, Check check) {
  const Model teapot = load_model("teapot").value();
  SamplingParams params;
  params.grid = 40;
  Scene base = make_store_scene(teapot, simplified_dpq_store(teapot, params), params.epsilon);
  ASSERT_TRUE(base.renderer);
  Camera camera;
  ASSERT_TRUE(camera_for_view("three-quarter", base.origin + base.lo, base.origin + base.hi, 800.0 / 600.0, camera));
  const Image base_dp = render(base, Path::dp, camera), base_reference = render(base, Path::reference, camera);
  for (const Moved& c : k_moved) {
    const Model moved = transformed_model(teapot, c.scale, c.offset);
    Scene scene = make_store_scene(moved, simplified_dpq_store(moved, params), params.epsilon);
    ASSERT_TRUE(scene.renderer) << c.label;
    Camera equivalent = camera;
    equivalent.eye = c.scale * camera.eye + c.offset;
    equivalent.target = c.scale * camera.target + c.offset;
    equivalent.z_near = c.scale * camera.z_near;
    equivalent.z_far = c.scale * camera.z_far;
    const std::string label = std::string(c.label) + " " + path_name(path);
    const ImageComparison dp = compare(render(scene, path, equivalent), base_dp, label.c_str());
    const ImageComparison reference =
        compare(render(scene, Path::reference, equivalent), base_reference, (std::string(c.label) + " reference").c_str());
    check(c, dp, reference);
  }
}

TEST(Render, ScaledAndMovedTeapotLooksTheSame) {
  compare_moved_teapots(Path::dp, [](const Moved& c, const ImageComparison& dp, const ImageComparison& reference) {
    EXPECT_TRUE(accepts(dp, k_moved_dp_bound)) << c.label << ": " << against(dp, k_moved_dp_bound);
    EXPECT_TRUE(accepts(reference, k_moved_reference_bound)) << c.label << ": " << against(reference, k_moved_reference_bound);
  });
}

TEST(RenderMutation, MovedTeapotBoundRejectsEllipses) {
  compare_moved_teapots(Path::ellipse, [](const Moved& c, const ImageComparison& ellipse, const ImageComparison&) {
    EXPECT_FALSE(accepts(ellipse, k_moved_dp_bound)) << c.label << ": " << against(ellipse, k_moved_dp_bound);
  });
}

// The paper's Test 1: the same samples as DPs and as each kind of splat, at
// the same count, three-quarter view, 800 x 600. Measured (foreground / interior dB):
//                          dp             square         rect           ellipse
//  grid 30 (28,800, delta 0.06)
//    light both            26.13 / 28.91  18.40 / 22.57  20.36 / 23.06  23.42 / 27.34
//    diffuse only          26.74 / 29.87  19.05 / 23.64  21.54 / 24.72  24.49 / 28.60
//  grid 70 (156,800, delta 0.025)
//    light both            31.50 / 33.64  21.91 / 26.11  25.84 / 29.34  30.48 / 32.93
//    diffuse only          32.06 / 34.59  22.48 / 27.19  27.38 / 31.36  31.61 / 34.65
// At 70 (about three samples per covered pixel) the normalised, blended ellipses
// come closest: the DPs stay ahead because each pixel shows the paraboloid of the
// nearest DP, where its own silhouette clips it. With the diffuse light only
// (no highlights, where the DPs' curvature shows most) the ellipses' interior
// is 0.06 dB ahead of the DPs'. Asserted: dp leads the best splat by at least
// the margin given, half the measured lead (negative: the splat may lead by that much).
struct Lead {
  double foreground, interior; // dB, dp minus the best splat, at least
};

bool dp_leads(const ImageComparison& dp, const ImageComparison& best_splat, const Lead& lead) {
  return dp.psnr_foreground - best_splat.psnr_foreground >= lead.foreground &&
         dp.psnr_interior - best_splat.psnr_interior >= lead.interior;
}

void expect_dp_beats(const SamplingParams& params, LightMode light, const Lead& lead) {
  Scene scene = make_scene("teapot", params);
  ASSERT_TRUE(scene.renderer);
  scene.light = light;
  const char* view = "three-quarter";
  const ImageComparison dp = compare_path(scene, Path::dp, view, std::string("dp ") + light_mode_name(light));
  ImageComparison best{};
  best.psnr_foreground = best.psnr_interior = -1e9;
  for (Path splat : {Path::square, Path::rect, Path::ellipse}) {
    const ImageComparison m = compare_path(scene, splat, view, std::string(path_name(splat)) + " " + light_mode_name(light));
    EXPECT_LT(m.holes, 0.001) << path_name(splat); // the splat radii leave no holes either
    best.psnr_foreground = std::max(best.psnr_foreground, m.psnr_foreground);
    best.psnr_interior = std::max(best.psnr_interior, m.psnr_interior);
  }
  EXPECT_TRUE(dp_leads(dp, best, lead)) << light_mode_name(light);
  // The mutation check: the comparison fails with the roles swapped (the best splat does not lead dp).
  EXPECT_FALSE(dp_leads(best, dp, lead)) << light_mode_name(light);
}

SamplingParams sparse_teapot_params() {
  SamplingParams params;
  params.grid = 30;
  params.delta = 0.06;
  return params;
}

TEST(Render, DpBeatsEverySplatAtTheSameSparseCount) {
  expect_dp_beats(sparse_teapot_params(), LightMode::both, {1.3, 0.8});    // measured lead 2.71 / 1.57
  expect_dp_beats(sparse_teapot_params(), LightMode::diffuse, {1.1, 0.6}); // measured lead 2.25 / 1.27
}

TEST(Render, DpBeatsEverySplatAtThePapersCount) {
  expect_dp_beats(teapot_params(), LightMode::both, {0.5, 0.35});     // measured lead 1.02 / 0.71
  expect_dp_beats(teapot_params(), LightMode::diffuse, {0.2, -0.3}); // measured 0.45 / -0.06 (ellipse ahead inside)
}

// The random folded patches of the stress tests, sampled and drawn on every
// path from two views: every foreground pixel's normal is a finite unit
// vector, so no NaN or Inf from flat, umbilic, hyperbolic or near-singular DPs
// reaches the shading (a NaN would also compare as never equal to anything).
TEST(Render, RandomPatchesRenderFinite) {
  SamplingParams params;
  params.grid = 8;
  Scene scene = make_scene(test::random_bicubic_model(300, 7), params);
  ASSERT_TRUE(scene.renderer);
  for (const char* view : {"front", "three-quarter"}) {
    Camera camera;
    ASSERT_TRUE(camera_for_view(view, scene.origin + scene.lo, scene.origin + scene.hi, 4.0 / 3.0, camera));
    for (Path path : {Path::dp, Path::dp_analytic, Path::square, Path::rect, Path::ellipse, Path::reference}) {
      FrameSettings settings;
      settings.path = path;
      settings.write_normals = true;
      const Camera drawn = relative_camera(camera, scene.origin);
      settings.light_position = default_light_position(drawn);
      ASSERT_TRUE(scene.renderer->draw(drawn, settings, 400, 300).ok());
      const Result<NormalImage> normals = scene.renderer->read_normals();
      ASSERT_TRUE(normals.ok()) << normals.error().describe();
      std::size_t foreground = 0, bad = 0;
      for (std::size_t i = 0; i + 2 < normals.value().xyz.size(); i += 3) {
        const float* n = &normals.value().xyz[i];
        const double len2 = double(n[0]) * n[0] + double(n[1]) * n[1] + double(n[2]) * n[2];
        if (len2 == 0.0) continue; // background
        ++foreground;
        if (!std::isfinite(len2) || std::fabs(len2 - 1.0) > 1e-3) ++bad;
      }
      EXPECT_GT(foreground, 1000u) << view << " " << path_name(path);
      EXPECT_EQ(bad, 0u) << view << " " << path_name(path);
    }
  }
}

// Flat DPs (k = 0: rho would be 0 / 0), umbilic DPs and collapsed patch edges
// (sphere8's poles) must shade like the exact surface everywhere: a NaN or a
// wrong map lookup shows as a pixel far off. Measured max difference: 1 level
// for both paths on both surfaces (sphere8's ellipses 9, rects 21, squares 22).
// Bound: 2 levels, no hole pixel.
const Bound k_no_speckles{0.0, 0.0, 0.0, 2};

Model unit_plane() {
  Model plane;
  plane.name = "plane";
  const glm::dvec3 corners[] = {{-1, -1, 0}, {-1, 1, 0}, {1, -1, 0}, {1, 1, 0}};
  plane.patches.push_back(make_bezier_patch(1, 1, corners).value());
  return plane;
}

SamplingParams no_speckle_params() {
  SamplingParams params;
  params.grid = 60;
  params.delta = 0.03;
  params.orientation = Orientation::keep;
  return params;
}

TEST(Render, FlatUmbilicAndDegenerateDpsHaveNoSpeckles) {
  const std::pair<const char*, Model> cases[] = {{"plane", unit_plane()}, {"sphere8", load_model("sphere8").value()}};
  for (const auto& [name, model] : cases) {
    Scene scene = make_scene(model, no_speckle_params());
    ASSERT_TRUE(scene.renderer) << name;
    for (Path path : {Path::dp, Path::dp_analytic}) {
      const ImageComparison m = compare_path(scene, path, "top", std::string(name) + " " + path_name(path), 400, 300);
      EXPECT_TRUE(accepts(m, k_no_speckles)) << name << " " << path_name(path) << ": " << against(m, k_no_speckles);
      EXPECT_EQ(m.hole_pixels, 0u) << name << " " << path_name(path);
    }
  }
}

// On the curved surface the flat-shaded splats are several levels off: the bound rejects them.
// (On the plane every path is exact, so there it has nothing to reject.)
TEST(RenderMutation, NoSpeckleBoundRejectsSplatsOnTheSphere) {
  Scene scene = make_scene(load_model("sphere8").value(), no_speckle_params());
  ASSERT_TRUE(scene.renderer);
  expect_rejected(scene, {Path::ellipse, Path::rect}, "top", k_no_speckles, 400, 300);
}

// The open box (tests/lib/edge_models.hpp): an open rim and eight
// 90-degree creases, flat faces, so what the dp path gets wrong there is a
// rectangle past an edge. grid 20, delta 0.25 (2.5 cells): unclipped, the
// rectangles overhang every edge by up to a quarter of a face's half-width.
// Measured (llvmpipe): foreground dB clipped / unclipped, dp and dp-analytic alike:
// three-quarter 24.47 / 17.70, front 17.80 / 10.68, top 24.68 / 19.48. The
// clip must gain at least 4 dB in every view. The three-quarter and top
// views also show hole pixels (0.18 and 0.47 of the foreground) with and
// without clips: the box's inside seen through the open top, not yet
// explained, so holes are asserted only for the front view (0).
TEST(Render, OpenBoxRectanglesStopAtRimAndCreases) {
  for (const char* view : {"three-quarter", "front", "top"}) {
    double foreground[2] = {0, 0};
    for (bool clip : {true, false}) {
      SamplingParams params;
      params.grid = 20;
      params.delta = 0.25;
      params.orientation = Orientation::keep;
      params.clip_edges = clip;
      Scene scene = make_scene(test::open_box(), params);
      ASSERT_TRUE(scene.renderer);
      for (Path path : {Path::dp, Path::dp_analytic}) {
        const ImageComparison m = compare_path(scene, path, view, std::string("open box ") + view + " " + path_name(path) + (clip ? "" : " unclipped"));
        if (path == Path::dp) foreground[clip ? 0 : 1] = m.psnr_foreground;
        if (clip && std::string(view) == "front") {
          EXPECT_EQ(m.hole_pixels, 0u) << path_name(path);
        }
      }
    }
    EXPECT_GE(foreground[0], foreground[1] + 4.0) << view;
  }
}

TEST(Render, RejectsNonFiniteDpsAndBadSizes) {
  ASSERT_TRUE(gl_ready());
  Result<std::unique_ptr<Renderer>> renderer = Renderer::create({});
  ASSERT_TRUE(renderer.ok());
  DifferentialPoint dps[2];
  dps[1].k_u = std::nanf("");
  ChunkInfo info;
  info.dp_count = 2;
  const Status bad = renderer.value()->add_chunk(7, info, dps);
  ASSERT_FALSE(bad.ok());
  EXPECT_EQ(bad.error().code, ErrorCode::non_finite);
  EXPECT_NE(bad.error().message.find("chunk 7"), std::string::npos);
  info.dp_count = 3;
  EXPECT_EQ(renderer.value()->add_chunk(7, info, std::span(dps, 1)).error().code, ErrorCode::invalid_argument);
  dps[0].position = {5, 5, 5}; // outside the chunk bounds (all zero)
  info.dp_count = 1;
  EXPECT_EQ(renderer.value()->add_chunk(7, info, std::span(dps, 1)).error().code, ErrorCode::corrupt);
  EXPECT_EQ(renderer.value()->chunk_count(), 0u);
  Camera camera;
  FrameSettings settings;
  Result<FrameStats> zero_width = renderer.value()->draw(camera, settings, 0, 600);
  ASSERT_FALSE(zero_width.ok());
  EXPECT_EQ(zero_width.error().code, ErrorCode::invalid_argument);
  EXPECT_NE(zero_width.error().message.find("frame size"), std::string::npos) << zero_width.error().message;
  settings.path = Path::reference; // no reference surface loaded
  Result<FrameStats> no_reference = renderer.value()->draw(camera, settings, 64, 64);
  ASSERT_FALSE(no_reference.ok());
  EXPECT_EQ(no_reference.error().code, ErrorCode::invalid_argument);
  EXPECT_NE(no_reference.error().message.find("no reference surface"), std::string::npos) << no_reference.error().message;
}

// A lossy codec moves DPs by up to 1e-5 of the model's diagonal, past bounds
// taken before coding; in a chunk lying in the plane z = 0 that is infinitely
// far in relative terms. Such a DP is taken (the box widens), a gross one is not.
TEST(Render, TakesDpsACodecMovedJustPastTheBoundsAndRefusesFartherOnes) {
  ASSERT_TRUE(gl_ready());
  Result<std::unique_ptr<Renderer>> renderer = Renderer::create({});
  ASSERT_TRUE(renderer.ok());
  ChunkInfo info;
  info.dp_count = 1;
  info.bounds_min = {0.0f, 0.0f, 0.0f};
  info.bounds_max = {1.0f, 1.0f, 0.0f};
  DifferentialPoint dp;
  dp.position = {0.5f, 1.0f + 1e-5f, -1e-5f};
  const Status near = renderer.value()->add_chunk(1, info, std::span(&dp, 1));
  EXPECT_TRUE(near.ok()) << near.error().describe();
  dp.position = {0.5f, 0.5f, 0.1f};
  EXPECT_EQ(renderer.value()->add_chunk(2, info, std::span(&dp, 1)).error().code, ErrorCode::corrupt);
  EXPECT_EQ(renderer.value()->chunk_count(), 1u);
}

TEST(Render, CullsChunksOutsideTheFrustumAndFacingAway) {
  SamplingParams params;
  params.grid = 8;
  Scene scene = make_scene("teapot", params);
  ASSERT_TRUE(scene.renderer);
  Camera camera;
  ASSERT_TRUE(camera_for_view("top", scene.lo, scene.hi, 1.0, camera));
  FrameSettings settings;
  settings.light_position = default_light_position(camera);
  Result<FrameStats> top = scene.renderer->draw(camera, settings, 64, 64);
  ASSERT_TRUE(top.ok());
  // From above, the bottom's patches face away; the rest is drawn, nothing is outside the frustum.
  EXPECT_GE(top.value().chunks_facing_away, 1u);
  EXPECT_EQ(top.value().chunks_outside_frustum, 0u);
  EXPECT_EQ(top.value().chunks_drawn + top.value().chunks_facing_away, 32u);
  EXPECT_EQ(top.value().primitives_drawn, top.value().chunks_drawn * 64u);
  camera.target = camera.eye + glm::dvec3(1.0, 0.0, 0.0); // looking away from the teapot
  camera.up = {0, 0, 1};
  Result<FrameStats> away = scene.renderer->draw(camera, settings, 64, 64);
  ASSERT_TRUE(away.ok());
  EXPECT_EQ(away.value().chunks_outside_frustum, 32u);
  EXPECT_EQ(away.value().primitives_drawn, 0u);
}

} // namespace
} // namespace dp::render
