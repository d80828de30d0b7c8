// Image error against a reference render: the measures every rendering claim
// is quoted in. Pure functions over images; no GL.
//
// A pixel is foreground when its alpha is non-zero. Definitions:
//  - psnr_foreground: PSNR of RGB over pixels that are foreground in either
//    image (so silhouette errors and holes count; background is black).
//  - psnr_interior: PSNR of RGB over reference pixels at least `margin`
//    pixels inside the reference silhouette (every pixel of the (2 margin + 1)^2
//    square around it is reference foreground): the shading accuracy.
//  - ssim: mean SSIM of luma (Rec. 601) with an 11 x 11 Gaussian window
//    (sigma 1.5, Wang et al. 2004 constants) over the foreground-in-either pixels.
//  - holes: fraction of reference-foreground pixels that are background in the test image.
//  - max_abs_interior: the largest per-channel difference over interior pixels.
// PSNR is 10 log10(255^2 / MSE) with MSE floored at 1e-10, so identical images
// give a large finite value (about 148 dB), never Inf.
#pragma once

#include <dp/error.hpp>
#include <dp/render/image.hpp>

#include <cstdint>

namespace dp::render {

struct ImageComparison {
  double psnr_foreground = 0, psnr_interior = 0, ssim = 0, holes = 0;
  int max_abs_interior = 0;
  std::uint64_t foreground_pixels = 0, interior_pixels = 0, reference_pixels = 0, hole_pixels = 0;
  // Holes inside the reference silhouette: interior pixels (margin px inside
  // it) that are background in the test image; silhouette edges do not count.
  std::uint64_t interior_hole_pixels = 0;
};

// Fails (invalid_argument) when the sizes differ or the reference has no interior pixels.
Result<ImageComparison> compare_images(const Image& test, const Image& reference, int margin = 3);

// |test - reference| per channel, scaled by 4 and clamped, opaque: where the
// errors are. Background counts as black, as in compare_images. Sizes must match.
Image difference_image(const Image& test, const Image& reference);

// Angle between the normals of pixels that are foreground in both images, in degrees.
struct NormalComparison {
  double mean_degrees = 0, p95_degrees = 0, max_degrees = 0;
  std::uint64_t pixels = 0;
};

// Fails (invalid_argument) when the sizes differ or no pixel is foreground in both.
Result<NormalComparison> compare_normals(const NormalImage& test, const NormalImage& reference);

} // namespace dp::render
