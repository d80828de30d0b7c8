// Headless render tests on whatever OpenGL 4.5 the machine has (llvmpipe in CI):
// DP renders against the exact reference surface of the same camera.
// Thresholds come from measurement on llvmpipe with a margin (see each test).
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

struct Scene {
  std::unique_ptr<HeadlessContext> context;
  std::unique_ptr<Renderer> renderer;
  glm::dvec3 lo{0.0}, hi{0.0}; // relative to origin, as the DPs and the reference mesh
  glm::dvec3 origin{0.0};
};

// DPs of `model` (one chunk per patch, as a store holds them) and its reference surface.
Scene make_scene(const Model& model, const SamplingParams& params) {
  Scene scene;
  Result<std::unique_ptr<HeadlessContext>> context = HeadlessContext::create();
  EXPECT_TRUE(context.ok()) << context.error().describe();
  if (!context) return scene;
  scene.context = std::move(context.value());
  RendererConfig config;
  config.epsilon = params.epsilon;
  Result<std::unique_ptr<Renderer>> renderer = Renderer::create(config);
  EXPECT_TRUE(renderer.ok()) << renderer.error().describe();
  if (!renderer) return scene;
  scene.renderer = std::move(renderer.value());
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
  Result<ReferenceMesh> mesh = tessellate_model(relative_to(model, scene.origin), 96);
  EXPECT_TRUE(mesh.ok());
  if (mesh) {
    EXPECT_TRUE(scene.renderer->set_reference(mesh.value()).ok());
  }
  return scene;
}

// A scene from a store's bytes: the DPs as a reader decodes them, chunk by chunk.
Scene make_store_scene(const Model& model, const std::vector<std::uint8_t>& bytes, double epsilon) {
  Scene scene;
  Result<std::unique_ptr<HeadlessContext>> context = HeadlessContext::create();
  EXPECT_TRUE(context.ok());
  if (!context) return scene;
  scene.context = std::move(context.value());
  RendererConfig config;
  config.epsilon = epsilon;
  Result<std::unique_ptr<Renderer>> renderer = Renderer::create(config);
  EXPECT_TRUE(renderer.ok());
  if (!renderer) return scene;
  scene.renderer = std::move(renderer.value());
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
  Result<ReferenceMesh> mesh = tessellate_model(relative_to(model, scene.origin), 96);
  EXPECT_TRUE(mesh.ok());
  if (mesh) {
    EXPECT_TRUE(scene.renderer->set_reference(mesh.value()).ok());
  }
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

// The teapot sampling of the tests: the paper's 70 x 70 per patch, with delta
// small enough for the rim and knob creases (see README: the default delta,
// 2% of the diagonal, lets rectangles overhang them) and just large enough to
// leave no holes (0.02 leaves 0.2%).
SamplingParams teapot_params() {
  SamplingParams p;
  p.grid = 70;
  p.delta = 0.025;
  return p;
}

TEST(Render, SphereMatchesReferenceInDpAndDpAnalytic) {
  SamplingParams params;
  params.grid = 70;
  params.delta = 0.03; // the default (0.069) overhangs the silhouette by 0.7 px: 29.4 dB foreground
  Scene scene = make_scene("sphere8", params);
  ASSERT_TRUE(scene.renderer);
  const Image reference = render(scene, Path::reference, "front");
  const ImageComparison dp = compare(render(scene, Path::dp, "front"), reference, "sphere dp");
  const ImageComparison analytic = compare(render(scene, Path::dp_analytic, "front"), reference, "sphere dp-analytic");
  for (const ImageComparison* m : {&dp, &analytic}) {
    EXPECT_GE(m->psnr_interior, 38.0);
    EXPECT_GE(m->psnr_foreground, 30.0);
    EXPECT_LT(m->holes, 0.001);
  }
  // Measured: dp 69.6 / 71.1 dB, dp-analytic 72.4 / 73.2 (foreground / interior), both at most one
  // 8-bit level off the reference anywhere inside. At that floor a dB gap measures rounding, not
  // the maps: the 1 dB bound applies once either path is off by more than one level.
  if (dp.max_abs_interior > 1 || analytic.max_abs_interior > 1) {
    EXPECT_LE(std::fabs(dp.psnr_interior - analytic.psnr_interior), 1.0);
    EXPECT_LE(std::fabs(dp.psnr_foreground - analytic.psnr_foreground), 1.0);
  }
  EXPECT_LE(dp.max_abs_interior, 2);
}

// Measured on llvmpipe (delta 0.025): front 36.1 / 54.5 dB, top 31.7 / 32.1,
// three-quarter 31.5 / 33.6 (foreground / interior; the top view sees the
// rim and knob creases most); SSIM 0.986-0.998; no holes. Thresholds are 1.5 dB lower.
TEST(Render, TeapotMatchesReferenceFromThreeViews) {
  Scene scene = make_scene("teapot", teapot_params());
  ASSERT_TRUE(scene.renderer);
  struct Expect {
    const char* view;
    double foreground, interior;
  };
  for (const Expect& e : {Expect{"front", 34.5, 52.9}, Expect{"top", 30.1, 30.5}, Expect{"three-quarter", 30.0, 32.1}}) {
    const Image reference = render(scene, Path::reference, e.view);
    const ImageComparison m = compare(render(scene, Path::dp, e.view), reference, e.view);
    EXPECT_GE(m.psnr_foreground, e.foreground) << e.view;
    EXPECT_GE(m.psnr_interior, e.interior) << e.view;
    EXPECT_LT(m.holes, 0.001) << e.view;
    EXPECT_GT(m.ssim, 0.9) << e.view;
  }
}

// The teapot as dpbuild stores it by default: grid 70, default delta (3 sample
// spacings, 0.0513), simplified (12.5x fewer DPs), in raw and in dpq. Measured on
// llvmpipe (foreground / interior dB): raw front 31.39 / 38.93, top 26.45 / 27.03,
// three-quarter 28.46 / 30.30; dpq within 0.02 dB of raw. Thresholds 1.5 dB lower;
// dpq must stay within 0.5 dB of raw (issue: codec error invisible in the image).
TEST(Render, SimplifiedTeapotInRawAndDpqMatchesReference) {
  const Model teapot = load_model("teapot").value();
  SamplingParams params;
  params.grid = 70;
  const SampledModel sampled = sample_model(teapot, params).value();
  const SimplifyResult simplified = simplify(teapot, sampled, SimplifyParams{}).value();
  const SampledModel kept = select_dps(sampled, simplified.kept);
  ASSERT_LT(kept.dps.size() * 6, sampled.dps.size());
  auto store_bytes = [&](Codec codec) {
    return serialize_store(build_store_contents(kept, "teapot", codec).value()).value();
  };
  Scene raw = make_store_scene(teapot, store_bytes(Codec::raw), params.epsilon);
  Scene dpq = make_store_scene(teapot, store_bytes(Codec::dpq), params.epsilon);
  ASSERT_TRUE(raw.renderer && dpq.renderer);
  struct Expect {
    const char* view;
    double foreground, interior;
  };
  for (const Expect& e : {Expect{"front", 29.8, 37.4}, Expect{"top", 24.9, 25.5}, Expect{"three-quarter", 26.9, 28.8}}) {
    const Image reference = render(raw, Path::reference, e.view);
    const ImageComparison r = compare(render(raw, Path::dp, e.view), reference, (std::string("raw ") + e.view).c_str());
    const ImageComparison q = compare(render(dpq, Path::dp, e.view), reference, (std::string("dpq ") + e.view).c_str());
    EXPECT_GE(r.psnr_foreground, e.foreground) << e.view;
    EXPECT_GE(r.psnr_interior, e.interior) << e.view;
    EXPECT_LT(r.holes, 0.001) << e.view;
    EXPECT_LT(std::fabs(q.psnr_foreground - r.psnr_foreground), 0.5) << e.view;
    EXPECT_LT(std::fabs(q.psnr_interior - r.psnr_interior), 0.5) << e.view;
  }
}

// Scale and offset (issue 8): the simplified dpq teapot scaled by 1e-6 and
// 1e6 and moved 1e6 from the origin, each drawn from the camera that sees it
// as the unmoved one is seen (eye, target and depth range mapped the same
// way), against the unmoved teapot's picture, DPs and reference alike. The
// camera is world, in double; the renderer gets it relative to the store's
// origin, so no float on the GPU holds a coordinate near 1e6 (in world floats
// the moved teapot's positions would round to 0.06 units, a few pixels here).
// Measured on llvmpipe (grid 40, simplified, dpq; PSNR foreground / interior
// against the unmoved teapot): dp 40.2 / 41.4 (scale 1e-6), 41.7 / 43.5
// (1e6), 39.9 / 40.9 (offset 1e6), SSIM 0.996: the dpq stores differ by a
// few bytes (positions quantised to 1e-5 of the diagonal land a little
// differently), most likely moving a few rectangle edges by a pixel; reference 91.3 / 90.9, 88.6 / 89.3,
// 88.0 / 90.3 (max difference 1 level). Bounds 3 dB and 8 dB lower. With
// the origin forced to 0 (world floats on the GPU, 0.06-unit steps at 1e6)
// the moved teapot measured 8.4 dB (dp) and 7.6 dB (reference), SSIM 0.2-0.3.
TEST(Render, ScaledAndMovedTeapotLooksTheSame) {
  const Model teapot = load_model("teapot").value();
  SamplingParams params;
  params.grid = 40;
  auto store_of = [&](const Model& model) {
    const SampledModel sampled = sample_model(model, params).value();
    const SampledModel kept = select_dps(sampled, simplify(model, sampled, SimplifyParams{}).value().kept);
    return serialize_store(build_store_contents(kept, "teapot", Codec::dpq).value()).value();
  };
  Image base_dp, base_reference;
  Camera camera;
  {
    Scene base = make_store_scene(teapot, store_of(teapot), params.epsilon);
    ASSERT_TRUE(base.renderer);
    ASSERT_TRUE(camera_for_view("three-quarter", base.origin + base.lo, base.origin + base.hi, 800.0 / 600.0, camera));
    base_dp = render(base, Path::dp, camera);
    base_reference = render(base, Path::reference, camera);
  }
  struct Case {
    const char* label;
    double scale;
    glm::dvec3 offset;
  };
  for (const Case& c : {Case{"scale 1e-6", 1e-6, glm::dvec3(0.0)}, Case{"scale 1e6", 1e6, glm::dvec3(0.0)},
                        Case{"offset 1e6", 1.0, glm::dvec3(577350.2691896258, -577350.2691896258, 577350.2691896258)}}) {
    const Model moved = transformed_model(teapot, c.scale, c.offset);
    Scene scene = make_store_scene(moved, store_of(moved), params.epsilon);
    ASSERT_TRUE(scene.renderer) << c.label;
    Camera equivalent = camera;
    equivalent.eye = c.scale * camera.eye + c.offset;
    equivalent.target = c.scale * camera.target + c.offset;
    equivalent.z_near = c.scale * camera.z_near;
    equivalent.z_far = c.scale * camera.z_far;
    const ImageComparison dp =
        compare(render(scene, Path::dp, equivalent), base_dp, (std::string(c.label) + " dp").c_str());
    const ImageComparison reference = compare(render(scene, Path::reference, equivalent), base_reference,
                                              (std::string(c.label) + " reference").c_str());
    EXPECT_GE(dp.psnr_foreground, 37.0) << c.label;
    EXPECT_GE(dp.psnr_interior, 38.0) << c.label;
    EXPECT_GT(dp.ssim, 0.99) << c.label;
    EXPECT_LT(dp.holes, 0.001) << c.label;
    EXPECT_GE(reference.psnr_foreground, 80.0) << c.label;
    EXPECT_GE(reference.psnr_interior, 80.0) << c.label;
  }
}

// The paper's Test 1: the same samples as DPs and as each kind of splat, at
// the same count. Measured (three-quarter view, 800 x 600, foreground / interior dB):
//  grid 30 (28,800, delta 0.06): dp 26.1 / 28.9, square 18.4 / 22.6, rect 20.4 / 23.1, ellipse 23.4 / 27.3.
//  grid 70 (156,800, delta 0.025): dp 31.5 / 33.6, square 21.9 / 26.1, rect 25.8 / 29.3, ellipse 30.5 / 32.9.
// At 70 (about three samples per covered pixel) the normalised, blended ellipses
// come closest: the DPs stay ahead because each pixel shows the paraboloid of the
// nearest DP, where its own silhouette clips it.
void expect_dp_beats(const SamplingParams& params) {
  Scene scene = make_scene("teapot", params);
  ASSERT_TRUE(scene.renderer);
  const Image reference = render(scene, Path::reference, "three-quarter");
  const ImageComparison dp = compare(render(scene, Path::dp, "three-quarter"), reference, "dp");
  for (Path splat : {Path::square, Path::rect, Path::ellipse}) {
    const ImageComparison m = compare(render(scene, splat, "three-quarter"), reference, path_name(splat));
    EXPECT_GT(dp.psnr_foreground, m.psnr_foreground) << path_name(splat);
    EXPECT_GT(dp.psnr_interior, m.psnr_interior) << path_name(splat);
    EXPECT_LT(m.holes, 0.001) << path_name(splat); // the splat radii leave no holes either
  }
}

TEST(Render, DpBeatsEverySplatAtTheSameSparseCount) {
  SamplingParams params;
  params.grid = 30;
  params.delta = 0.06;
  expect_dp_beats(params);
}

TEST(Render, DpBeatsEverySplatAtThePapersCount) { expect_dp_beats(teapot_params()); }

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
// for both paths on both surfaces.
TEST(Render, FlatUmbilicAndDegenerateDpsHaveNoSpeckles) {
  Model plane;
  plane.name = "plane";
  const glm::dvec3 corners[] = {{-1, -1, 0}, {-1, 1, 0}, {1, -1, 0}, {1, 1, 0}};
  Result<Patch> patch = make_bezier_patch(1, 1, corners);
  ASSERT_TRUE(patch.ok());
  plane.patches.push_back(patch.value());
  SamplingParams params;
  params.grid = 60;
  params.delta = 0.03;
  params.orientation = Orientation::keep;
  struct Case {
    Scene scene;
    const char* name;
    int bound;
  };
  Case cases[] = {{make_scene(plane, params), "plane", 4}, {make_scene("sphere8", params), "sphere8", 4}};
  for (Case& c : cases) {
    ASSERT_TRUE(c.scene.renderer) << c.name;
    const Image reference = render(c.scene, Path::reference, "top", 400, 300);
    for (Path path : {Path::dp, Path::dp_analytic}) {
      const ImageComparison m = compare(render(c.scene, path, "top", 400, 300), reference, c.name);
      EXPECT_LE(m.max_abs_interior, c.bound) << c.name << " " << path_name(path);
      EXPECT_EQ(m.hole_pixels, 0u) << c.name << " " << path_name(path);
    }
  }
}

TEST(Render, RejectsNonFiniteDpsAndBadSizes) {
  Result<std::unique_ptr<HeadlessContext>> context = HeadlessContext::create();
  ASSERT_TRUE(context.ok()) << context.error().describe();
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
  EXPECT_FALSE(renderer.value()->draw(camera, settings, 0, 600).ok());
  settings.path = Path::reference; // no reference surface loaded
  EXPECT_FALSE(renderer.value()->draw(camera, settings, 64, 64).ok());
}

// A lossy codec moves DPs by up to 1e-5 of the model's diagonal, past bounds
// taken before coding; in a chunk lying in the plane z = 0 that is infinitely
// far in relative terms. Such a DP is taken (the box widens), a gross one is not.
TEST(Render, TakesDpsACodecMovedJustPastTheBoundsAndRefusesFartherOnes) {
  Result<std::unique_ptr<HeadlessContext>> context = HeadlessContext::create();
  ASSERT_TRUE(context.ok()) << context.error().describe();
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
