#include <dp/render/image_compare.hpp>

#include <glm/geometric.hpp>
#include <glm/vec3.hpp>

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

namespace dp::render {
namespace {

double psnr_from_mse(double mse) { return 10.0 * std::log10(255.0 * 255.0 / std::max(mse, 1e-10)); }

std::string size_text(int w, int h) { return std::to_string(w) + " x " + std::to_string(h); }

// mask eroded by a (2 margin + 1)^2 square, separably: a pixel stays set only
// if every pixel within `margin` along x, then along y, is set. Outside the image counts as unset.
std::vector<std::uint8_t> erode(const std::vector<std::uint8_t>& mask, int w, int h, int margin) {
  std::vector<std::uint8_t> rows(mask.size()), out(mask.size());
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      bool all = x - margin >= 0 && x + margin < w;
      for (int dx = -margin; all && dx <= margin; ++dx) all = mask[std::size_t(y) * w + x + dx] != 0;
      rows[std::size_t(y) * w + x] = all;
    }
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      bool all = y - margin >= 0 && y + margin < h;
      for (int dy = -margin; all && dy <= margin; ++dy) all = rows[std::size_t(y + dy) * w + x] != 0;
      out[std::size_t(y) * w + x] = all;
    }
  return out;
}

// Separable Gaussian blur (11 taps, sigma 1.5), edges clamped.
std::vector<double> gaussian_blur(const std::vector<double>& in, int w, int h) {
  constexpr int radius = 5;
  double kernel[2 * radius + 1];
  double sum = 0;
  for (int i = -radius; i <= radius; ++i) sum += kernel[i + radius] = std::exp(-double(i * i) / (2.0 * 1.5 * 1.5));
  for (double& k : kernel) k /= sum;
  std::vector<double> tmp(in.size()), out(in.size());
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      double acc = 0;
      for (int i = -radius; i <= radius; ++i) acc += kernel[i + radius] * in[std::size_t(y) * w + std::clamp(x + i, 0, w - 1)];
      tmp[std::size_t(y) * w + x] = acc;
    }
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      double acc = 0;
      for (int i = -radius; i <= radius; ++i) acc += kernel[i + radius] * tmp[std::size_t(std::clamp(y + i, 0, h - 1)) * w + x];
      out[std::size_t(y) * w + x] = acc;
    }
  return out;
}

} // namespace

Result<ImageComparison> compare_images(const Image& test, const Image& reference, int margin) {
  if (test.width != reference.width || test.height != reference.height)
    return make_error(ErrorCode::invalid_argument, "image sizes differ: " + size_text(test.width, test.height) +
                                                       " against reference " +
                                                       size_text(reference.width, reference.height));
  const int w = reference.width, h = reference.height;
  const std::size_t n = std::size_t(w) * h;
  if (test.rgba.size() != n * 4 || reference.rgba.size() != n * 4)
    return make_error(ErrorCode::invalid_argument, "image pixel data does not match its size");
  if (margin < 0) return make_error(ErrorCode::invalid_argument, "interior margin must be >= 0");

  std::vector<std::uint8_t> ref_mask(n);
  for (std::size_t i = 0; i < n; ++i) ref_mask[i] = reference.rgba[i * 4 + 3] != 0;
  const std::vector<std::uint8_t> interior = erode(ref_mask, w, h, margin);

  ImageComparison c;
  double sq_fg = 0, sq_interior = 0;
  std::vector<double> luma_t(n), luma_r(n);
  for (std::size_t i = 0; i < n; ++i) {
    const std::uint8_t* a = &test.rgba[i * 4];
    const std::uint8_t* b = &reference.rgba[i * 4];
    const bool fg_t = a[3] != 0, fg_r = b[3] != 0;
    // Background is black whatever the file's RGB holds there.
    double ca[3], cb[3];
    for (int k = 0; k < 3; ++k) ca[k] = fg_t ? a[k] : 0.0, cb[k] = fg_r ? b[k] : 0.0;
    luma_t[i] = 0.299 * ca[0] + 0.587 * ca[1] + 0.114 * ca[2];
    luma_r[i] = 0.299 * cb[0] + 0.587 * cb[1] + 0.114 * cb[2];
    if (!fg_t && !fg_r) continue;
    double sq = 0;
    int max_diff = 0;
    for (int k = 0; k < 3; ++k) {
      const double d = ca[k] - cb[k];
      sq += d * d;
      max_diff = std::max(max_diff, int(std::fabs(d)));
    }
    ++c.foreground_pixels;
    sq_fg += sq;
    if (fg_r) ++c.reference_pixels;
    if (fg_r && !fg_t) ++c.hole_pixels;
    if (interior[i]) {
      ++c.interior_pixels;
      c.interior_hole_pixels += !fg_t;
      sq_interior += sq;
      c.max_abs_interior = std::max(c.max_abs_interior, max_diff);
    }
  }
  if (c.interior_pixels == 0)
    return make_error(ErrorCode::invalid_argument,
                      "the reference has no pixel " + std::to_string(margin) + " px inside its silhouette");
  c.psnr_foreground = psnr_from_mse(sq_fg / (3.0 * double(c.foreground_pixels)));
  c.psnr_interior = psnr_from_mse(sq_interior / (3.0 * double(c.interior_pixels)));
  c.holes = double(c.hole_pixels) / double(c.reference_pixels);

  std::vector<double> tt(n), rr(n), tr(n);
  for (std::size_t i = 0; i < n; ++i) {
    tt[i] = luma_t[i] * luma_t[i];
    rr[i] = luma_r[i] * luma_r[i];
    tr[i] = luma_t[i] * luma_r[i];
  }
  const std::vector<double> mu_t = gaussian_blur(luma_t, w, h), mu_r = gaussian_blur(luma_r, w, h);
  const std::vector<double> e_tt = gaussian_blur(tt, w, h), e_rr = gaussian_blur(rr, w, h),
                            e_tr = gaussian_blur(tr, w, h);
  const double c1 = (0.01 * 255) * (0.01 * 255), c2 = (0.03 * 255) * (0.03 * 255);
  double ssim_sum = 0;
  for (std::size_t i = 0; i < n; ++i) {
    if (test.rgba[i * 4 + 3] == 0 && reference.rgba[i * 4 + 3] == 0) continue;
    const double var_t = std::max(0.0, e_tt[i] - mu_t[i] * mu_t[i]);
    const double var_r = std::max(0.0, e_rr[i] - mu_r[i] * mu_r[i]);
    const double cov = e_tr[i] - mu_t[i] * mu_r[i];
    ssim_sum += (2 * mu_t[i] * mu_r[i] + c1) * (2 * cov + c2) /
                ((mu_t[i] * mu_t[i] + mu_r[i] * mu_r[i] + c1) * (var_t + var_r + c2));
  }
  c.ssim = ssim_sum / double(c.foreground_pixels);
  return c;
}

Image difference_image(const Image& test, const Image& reference) {
  Image d;
  d.width = reference.width;
  d.height = reference.height;
  d.rgba.assign(reference.rgba.size(), 255);
  for (std::size_t i = 0; i + 3 < reference.rgba.size() && i + 3 < test.rgba.size(); i += 4)
    for (int k = 0; k < 3; ++k) {
      const int a = test.rgba[i + 3] ? test.rgba[i + k] : 0, b = reference.rgba[i + 3] ? reference.rgba[i + k] : 0;
      d.rgba[i + k] = std::uint8_t(std::min(255, 4 * std::abs(a - b)));
    }
  return d;
}

Result<NormalComparison> compare_normals(const NormalImage& test, const NormalImage& reference) {
  if (test.width != reference.width || test.height != reference.height)
    return make_error(ErrorCode::invalid_argument, "normal image sizes differ: " +
                                                       size_text(test.width, test.height) + " against reference " +
                                                       size_text(reference.width, reference.height));
  const std::size_t n = std::size_t(reference.width) * reference.height;
  if (test.xyz.size() != n * 3 || reference.xyz.size() != n * 3)
    return make_error(ErrorCode::invalid_argument, "normal image data does not match its size");
  std::vector<double> angles;
  for (std::size_t i = 0; i < n; ++i) {
    const glm::dvec3 a(test.xyz[i * 3], test.xyz[i * 3 + 1], test.xyz[i * 3 + 2]);
    const glm::dvec3 b(reference.xyz[i * 3], reference.xyz[i * 3 + 1], reference.xyz[i * 3 + 2]);
    const double la = glm::length(a), lb = glm::length(b);
    if (!(la > 0.5) || !(lb > 0.5)) continue; // background (zero) in either
    angles.push_back(std::acos(std::clamp(glm::dot(a, b) / (la * lb), -1.0, 1.0)) * 180.0 / M_PI);
  }
  if (angles.empty()) return make_error(ErrorCode::invalid_argument, "no pixel is foreground in both normal images");
  NormalComparison c;
  c.pixels = angles.size();
  double sum = 0;
  for (double a : angles) sum += a;
  c.mean_degrees = sum / double(angles.size());
  std::sort(angles.begin(), angles.end());
  c.p95_degrees = angles[std::min(angles.size() - 1, std::size_t(0.95 * double(angles.size())))];
  c.max_degrees = angles.back();
  return c;
}

} // namespace dp::render
