// dpcompare: image error of a render against a reference render (PSNR over
// the foreground and the interior, SSIM, holes), or the angle error between
// two normal buffers written by dpview --normals-out.
#include <dp/render/image.hpp>
#include <dp/render/image_compare.hpp>

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include <cstdio>
#include <iostream>

namespace {

int fail(const dp::Error& e) {
  std::fprintf(stderr, "dpcompare: error: %s\n", e.describe().c_str());
  return 1;
}

} // namespace

int main(int argc, char** argv) {
  CLI::App app{"Compare a render (TEST) with a reference render (REFERENCE) of the same camera.\n"
               "PNG inputs: PSNR over foreground and interior, SSIM, holes. PFM inputs (--normals): normal angle error."};
  std::string test_path, reference_path, diff_path;
  int margin = 3;
  bool json = false, normals = false;
  app.add_option("TEST", test_path, "the image to judge (PNG, or PFM with --normals)")->required();
  app.add_option("REFERENCE", reference_path, "the ground truth of the same size")->required();
  app.add_option("--margin", margin, "interior: pixels at least this far inside the reference silhouette")
      ->capture_default_str()->check(CLI::Range(0, 1000));
  app.add_option("--diff-out", diff_path, "write |TEST - REFERENCE| x 4 per channel as a PNG (colour inputs)");
  app.add_flag("--normals", normals, "compare normal buffers (PFM) instead of colour images");
  app.add_flag("--json", json, "print one JSON object");
  CLI11_PARSE(app, argc, argv);

  nlohmann::json j;
  if (normals) {
    dp::Result<dp::render::NormalImage> a = dp::render::read_pfm(test_path);
    if (!a) return fail(a.error());
    dp::Result<dp::render::NormalImage> b = dp::render::read_pfm(reference_path);
    if (!b) return fail(b.error());
    dp::Result<dp::render::NormalComparison> c = dp::render::compare_normals(a.value(), b.value());
    if (!c) return fail(c.error());
    j = {{"mean_degrees", c.value().mean_degrees},
         {"p95_degrees", c.value().p95_degrees},
         {"max_degrees", c.value().max_degrees},
         {"pixels", c.value().pixels}};
  } else {
    dp::Result<dp::render::Image> a = dp::render::read_png(test_path);
    if (!a) return fail(a.error());
    dp::Result<dp::render::Image> b = dp::render::read_png(reference_path);
    if (!b) return fail(b.error());
    dp::Result<dp::render::ImageComparison> c = dp::render::compare_images(a.value(), b.value(), margin);
    if (!c) return fail(c.error());
    if (!diff_path.empty())
      if (dp::Status s = dp::render::write_png(diff_path, dp::render::difference_image(a.value(), b.value())); !s)
        return fail(s.error());
    j = {{"psnr_foreground", c.value().psnr_foreground},
         {"psnr_interior", c.value().psnr_interior},
         {"ssim", c.value().ssim},
         {"holes", c.value().holes},
         {"max_abs_interior", c.value().max_abs_interior},
         {"foreground_pixels", c.value().foreground_pixels},
         {"interior_pixels", c.value().interior_pixels},
         {"reference_pixels", c.value().reference_pixels},
         {"hole_pixels", c.value().hole_pixels},
         {"interior_hole_pixels", c.value().interior_hole_pixels}};
  }
  if (json) {
    std::cout << j.dump() << "\n";
  } else {
    for (auto& [key, value] : j.items()) std::cout << key << " " << value.dump() << "\n";
  }
  return 0;
}
