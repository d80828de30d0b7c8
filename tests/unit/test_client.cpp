// The renderer's GL-free parts: normal model and maps, splat radii, reference
// tessellation, images and their comparison.
#include "../lib/error_code.hpp"
#include <dp/model_io.hpp>
#include <dp/render/image.hpp>
#include <dp/render/image_compare.hpp>
#include <dp/render/normal_maps.hpp>
#include <dp/render/reference_mesh.hpp>
#include <dp/render/splat_radius.hpp>

#include <glm/geometric.hpp>
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>

namespace dp::render {
namespace {

TEST(NormalModel, SphereNormalsTiltAwayFromTheCentre) {
  // Outward sphere of radius 2: k_u = k_v = -1/2, rho = 1. At tangent offset u
  // along dir_u the true normal tilts toward +dir_u by asin(u / R); the model
  // (first order along the arc) tilts by atan(asin(u / R)) (docs/dp-method.md, section 11).
  const double R = 2.0, k = -1.0 / R;
  for (double u : {0.05, 0.2, 0.4}) {
    const glm::dvec3 n = map_normal(k * u, 0.0, 1.0);
    EXPECT_GT(n.x, 0.0);
    EXPECT_NEAR(std::atan2(n.x, n.z), std::atan(std::asin(u / R)), 1e-12);
  }
  // Concave (k > 0): tilts the other way.
  EXPECT_LT(map_normal(0.3, 0.0, 1.0).x, 0.0);
}

TEST(NormalModel, FlatHyperbolicAndCentreAreFinite) {
  EXPECT_EQ(map_normal(0.0, 0.0, 0.3), glm::dvec3(0.0, 0.0, 1.0));
  for (double rho : {-1.0, -0.5, 0.0, 1e-9, 1.0})
    for (double U : {-0.4, 0.0, 1e-12, 0.4})
      for (double V : {-50.0, 0.0, 1e-12, 3.0}) {
        const glm::dvec3 n = map_normal(U, V, rho);
        EXPECT_TRUE(std::isfinite(n.x) && std::isfinite(n.y) && std::isfinite(n.z));
        EXPECT_NEAR(glm::length(n), 1.0, 1e-12);
        EXPECT_GT(n.z, 0.0);
      }
  EXPECT_NEAR(arcsin_ratio(1e-6), 1.0, 1e-12);
  EXPECT_NEAR(arcsin_ratio(1.0), M_PI / 2, 1e-12);
  EXPECT_NEAR(arcsin_ratio(3.0), M_PI / 2, 1e-12); // clamped to the arcsin domain
}

TEST(NormalMaps, TexelsHoldTheModelAtTheirCoordinates) {
  NormalMapParams p;
  p.count = 5;
  p.size = 8;
  p.epsilon = 0.1;
  const std::vector<std::uint16_t> texels = make_normal_maps(p);
  ASSERT_EQ(texels.size(), std::size_t(5 * 8 * 8 * 4));
  const double a = map_u_extent(p.epsilon);
  for (int layer = 0; layer < p.count; ++layer) {
    const double rho = layer_rho(layer, p.count);
    for (int row = 0; row < p.size; ++row)
      for (int col = 0; col < p.size; ++col) {
        // Recover (U, V) from the texel centre through the documented inverse, and back.
        const double s = (col + 0.5) / p.size, t = (row + 0.5) / p.size;
        const double U = a * (2 * s - 1), q = (2 * t - 1) / (1 + std::fabs(rho)), V = a * q / (1 - std::fabs(q));
        const glm::dvec2 back = map_coordinate(U, V, rho, a);
        EXPECT_NEAR(back.x, s, 1e-12);
        EXPECT_NEAR(back.y, t, 1e-12);
        const glm::dvec3 n = map_normal(U, V, rho);
        const std::uint16_t* texel = &texels[((std::size_t(layer) * p.size + row) * p.size + col) * 4];
        for (int c = 0; c < 3; ++c) EXPECT_NEAR(texel[c] / 65535.0 * 2 - 1, n[c], 2.0 / 65535);
        EXPECT_EQ(texel[3], 65535);
      }
  }
  EXPECT_DOUBLE_EQ(layer_rho(0, 256), -1.0);
  EXPECT_DOUBLE_EQ(layer_rho(255, 256), 1.0);
}

std::vector<DifferentialPoint> plane_grid(int nu, int nv, double hu, double hv) {
  std::vector<DifferentialPoint> dps;
  for (int i = 0; i < nu; ++i)
    for (int j = 0; j < nv; ++j) {
      DifferentialPoint dp;
      dp.position = glm::vec3(float(i * hu), float(j * hv), 0.0f);
      dp.lambda_u = dp.lambda_v = 0.5f;
      dps.push_back(dp);
    }
  return dps;
}

TEST(SplatRadius, SquareGridGivesTheCoveringRadius) {
  const double h = 0.1;
  const std::vector<DifferentialPoint> dps = plane_grid(30, 30, h, h);
  std::vector<float> radii(dps.size());
  splat_radii(dps, radii);
  for (int i = 1; i < 29; ++i)
    for (int j = 1; j < 29; ++j) EXPECT_NEAR(radii[i * 30 + j], h / std::sqrt(2.0), 1e-5) << i << " " << j;
  // Border and corner samples reach as far out as in.
  EXPECT_NEAR(radii[0 * 30 + 15], h / std::sqrt(2.0), 1e-5);
  EXPECT_NEAR(radii[0], h / std::sqrt(2.0), 1e-5);
}

TEST(SplatRadius, AnisotropicGridCoversTheWideSpacing) {
  const std::vector<DifferentialPoint> dps = plane_grid(60, 12, 0.02, 0.1);
  std::vector<float> radii(dps.size());
  splat_radii(dps, radii);
  // Discs cover the plane when r >= half the cell diagonal.
  const double need = 0.5 * std::hypot(0.02, 0.1);
  for (int i = 2; i < 58; ++i)
    for (int j = 2; j < 10; ++j) {
      EXPECT_GE(radii[i * 12 + j], need * 0.999);
      EXPECT_LE(radii[i * 12 + j], 2.0 * need);
    }
}

TEST(SplatRadius, LoneSampleFallsBackToItsRectangle) {
  std::vector<DifferentialPoint> dps(1);
  dps[0].lambda_u = 0.3f;
  dps[0].lambda_v = 0.4f;
  std::vector<float> radii(1);
  splat_radii(dps, radii);
  EXPECT_NEAR(radii[0], 0.5f, 1e-6);
}

TEST(ReferenceMesh, SphereIsTessellatedWithOutwardUnitNormals) {
  Result<Model> model = load_model("sphere8");
  ASSERT_TRUE(model.ok());
  Result<ReferenceMesh> mesh = tessellate_model(model.value(), 12);
  ASSERT_TRUE(mesh.ok()) << mesh.error().describe();
  EXPECT_EQ(mesh.value().vertices.size(), 8u * 13 * 13);
  EXPECT_EQ(mesh.value().indices.size(), 8u * 12 * 12 * 6);
  for (const ReferenceVertex& v : mesh.value().vertices) {
    EXPECT_NEAR(glm::length(v.normal), 1.0f, 1e-5f);
    EXPECT_GT(glm::dot(v.normal, glm::normalize(v.position)), 0.99f); // poles included
  }
  EXPECT_EQ(tessellate_model(model.value(), 0).error().code, ErrorCode::invalid_argument);
}

Image solid(int w, int h, std::uint8_t value, std::uint8_t alpha = 255) {
  Image image;
  image.width = w;
  image.height = h;
  image.rgba.assign(std::size_t(w) * h * 4, value);
  for (std::size_t i = 3; i < image.rgba.size(); i += 4) image.rgba[i] = alpha;
  return image;
}

TEST(ImageCompare, PsnrOfAConstantOffsetAndHoles) {
  const Image reference = solid(40, 30, 100);
  const Image test = solid(40, 30, 110);
  Result<ImageComparison> c = compare_images(test, reference);
  ASSERT_TRUE(c.ok());
  EXPECT_NEAR(c.value().psnr_foreground, 20 * std::log10(255.0 / 10.0), 1e-9);
  EXPECT_NEAR(c.value().psnr_interior, 20 * std::log10(255.0 / 10.0), 1e-9);
  EXPECT_EQ(c.value().interior_pixels, 34u * 24u); // 3 px margin on each side
  EXPECT_EQ(c.value().max_abs_interior, 10);
  EXPECT_EQ(c.value().holes, 0.0);
  // Identical images: finite, high PSNR and SSIM 1.
  Result<ImageComparison> same = compare_images(reference, reference);
  ASSERT_TRUE(same.ok());
  EXPECT_GT(same.value().psnr_foreground, 140.0);
  EXPECT_TRUE(std::isfinite(same.value().psnr_foreground));
  EXPECT_NEAR(same.value().ssim, 1.0, 1e-12);
  // A test image with a background hole of 10 pixels.
  Image holed = reference;
  for (int i = 0; i < 10; ++i) holed.rgba[std::size_t(15 * 40 + 5 + i) * 4 + 3] = 0;
  Result<ImageComparison> h = compare_images(holed, reference);
  ASSERT_TRUE(h.ok());
  EXPECT_EQ(h.value().hole_pixels, 10u);
  EXPECT_NEAR(h.value().holes, 10.0 / 1200.0, 1e-12);
  EXPECT_EQ(h.value().interior_hole_pixels, 10u);
  EXPECT_LT(h.value().ssim, 1.0);
  // One more at the silhouette's corner: a hole, not one inside the silhouette.
  holed.rgba[3] = 0;
  h = compare_images(holed, reference);
  ASSERT_TRUE(h.ok());
  EXPECT_EQ(h.value().hole_pixels, 11u);
  EXPECT_EQ(h.value().interior_hole_pixels, 10u);
  EXPECT_EQ(compare_images(solid(4, 4, 0), reference).error().code, ErrorCode::invalid_argument);
  EXPECT_EQ(test::error_code(compare_images(solid(40, 30, 0, 0), solid(40, 30, 0, 0))), ErrorCode::invalid_argument)
      << "no interior";
}

TEST(ImageCompare, NormalAngles) {
  NormalImage a, b;
  a.width = b.width = 2;
  a.height = b.height = 1;
  a.xyz = {0, 0, 1, 0, 0, 0};                      // second pixel background
  b.xyz = {0, std::sin(0.1f), std::cos(0.1f), 0, 0, 1};
  Result<NormalComparison> c = compare_normals(a, b);
  ASSERT_TRUE(c.ok());
  EXPECT_EQ(c.value().pixels, 1u);
  EXPECT_NEAR(c.value().max_degrees, 0.1 * 180 / M_PI, 1e-4);
}

class ImageFiles : public ::testing::Test {
protected:
  std::filesystem::path dir = std::filesystem::temp_directory_path() /
                              ("dp_image_test_" + std::to_string(::testing::UnitTest::GetInstance()->random_seed()) +
                               "_" + ::testing::UnitTest::GetInstance()->current_test_info()->name());
  void SetUp() override { std::filesystem::create_directories(dir); }
  void TearDown() override { std::filesystem::remove_all(dir); }
};

TEST_F(ImageFiles, PngAndPfmRoundTrip) {
  Image image = solid(5, 3, 7);
  image.rgba[4] = 200; // pixel (1, 0) red
  ASSERT_TRUE(write_png((dir / "a.png").string(), image).ok());
  Result<Image> back = read_png((dir / "a.png").string());
  ASSERT_TRUE(back.ok()) << back.error().describe();
  EXPECT_EQ(back.value().rgba, image.rgba);
  NormalImage normals;
  normals.width = 2;
  normals.height = 2;
  normals.xyz = {1, 0, 0, 0, 1, 0, 0, 0, 1, 0, 0, -1};
  ASSERT_TRUE(write_pfm((dir / "n.pfm").string(), normals).ok());
  Result<NormalImage> n = read_pfm((dir / "n.pfm").string());
  ASSERT_TRUE(n.ok()) << n.error().describe();
  EXPECT_EQ(n.value().xyz, normals.xyz); // rows flipped on write and back on read
}

TEST_F(ImageFiles, BadFilesGetNamedErrors) {
  const std::string path = (dir / "bad.pfm").string();
  auto write = [&](const std::string& bytes) { std::ofstream(path, std::ios::binary) << bytes; };
  write("PF\n2 2\n-1\n" + std::string(40, '\0')); // 48 bytes needed
  EXPECT_EQ(read_pfm(path).error().code, ErrorCode::truncated);
  write("P6\n2 2\n255\n");
  EXPECT_EQ(read_pfm(path).error().code, ErrorCode::bad_magic);
  write("PF\n99999999 2\n-1\n");
  EXPECT_EQ(read_pfm(path).error().code, ErrorCode::parse);
  write("PF\n1 1\n-1\n" + std::string("\x00\x00\xc0\x7f\x00\x00\x00\x00\x00\x00\x00\x00", 12)); // a NaN
  EXPECT_EQ(read_pfm(path).error().code, ErrorCode::non_finite);
  write("not a png");
  EXPECT_EQ(read_png(path).error().code, ErrorCode::parse);
  EXPECT_EQ(read_png((dir / "missing.png").string()).error().code, ErrorCode::io);
}

} // namespace
} // namespace dp::render
