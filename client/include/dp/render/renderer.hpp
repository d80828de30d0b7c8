// The DP renderer: holds chunks of differential points (and optionally the
// exact reference surface) and draws them with one of the render paths into
// an offscreen framebuffer. Chunk-based so a network receiver can hand it
// chunks as they arrive; every frame draws everything it holds (or, after
// set_drawn, the chunks named there), skipping chunks outside the view
// frustum or whose normal cone faces away.
//
// This header has no GL in it. A Renderer needs a current OpenGL 4.5 core
// context (see gl_context.hpp) for its whole life, on the thread that made it.
#pragma once

#include <dp/camera.hpp>
#include <dp/differential_point.hpp>
#include <dp/error.hpp>
#include <dp/render/image.hpp>
#include <dp/render/reference_mesh.hpp>
#include <dp/store.hpp>

#include <glm/vec3.hpp>

#include <cstdint>
#include <memory>
#include <optional>
#include <span>
#include <string>
#include <string_view>

namespace dp::render {

enum class Path {
  dp,          // the paper's: rectangles normal-mapped from the rho-indexed map array
  dp_analytic, // the same rectangles, normal model evaluated exactly per pixel
  square,      // splat baselines (flat-shaded with the sample normal): view-aligned squares,
  rect,        //   tangent squares around the projected disc (bounding rectangle of its ellipse),
  ellipse,     //   discs from a weight texture, depth offset + blended (normalised accumulation)
  reference,   // the exact surface, tessellated, analytic normals
};
enum class LightMode { diffuse, specular, both };

const char* path_name(Path path);
std::optional<Path> parse_path(std::string_view name);
const char* light_mode_name(LightMode mode);
std::optional<LightMode> parse_light_mode(std::string_view name);
bool is_splat_path(Path path);

struct RendererConfig {
  int normal_map_count = 256; // rho layers, 2..2048
  int normal_map_size = 32;   // texels per side of the finest level (mipmapped), 2..1024
  double epsilon = 0.1;       // the DPs' sampling epsilon: sets the maps' U range
  int splat_kernel_size = 64; // texels per side of the ellipse weight map
};

struct FrameSettings {
  Path path = Path::dp;
  LightMode light = LightMode::both;
  glm::vec3 light_position{0.0f}; // point light, in the DPs' frame (world minus the store's origin)
  float shininess = 32.0f;        // Blinn-Phong exponent
  float ambient = 0.08f;          // fraction of the diffuse colour added unlit
  // Colours of the reference surface (DPs and splats carry their own).
  Rgb8 reference_diffuse{200, 180, 150}, reference_specular{255, 255, 255};
  bool write_normals = false;  // also fill a float buffer of world normals
  float ellipse_depth_offset = 0.5f; // visibility-pass push-back, in splat radii
};

struct FrameStats {
  std::uint64_t primitives_drawn = 0; // DPs or splats (triangles for reference)
  std::uint32_t chunks_drawn = 0, chunks_outside_frustum = 0, chunks_facing_away = 0;
  double gpu_ms = 0; // from a GL timer query around the frame's draw calls
  double cpu_ms = 0; // wall time of draw(), including waiting for the GPU to finish
};

// The default point light: above, to the right of and behind the eye, at the
// eye's distance from the target, so the lit side faces the viewer;
// turn_radians orbits it about the view's up axis through the target.
glm::vec3 default_light_position(const Camera& camera, double turn_radians = 0.0);

class Renderer {
public:
  // Compiles shaders and builds the normal maps. Needs a current GL 4.5 context.
  static Result<std::unique_ptr<Renderer>> create(const RendererConfig& config);
  virtual ~Renderer() = default;

  // Takes a copy of the DPs into GPU memory (the array is the per-instance
  // vertex buffer as is). A chunk id already held is replaced. The info's
  // bounds and normal cone drive culling; dp_count must match dps.size().
  virtual Status add_chunk(std::uint32_t chunk_id, const ChunkInfo& info, std::span<const DifferentialPoint> dps) = 0;
  virtual void remove_chunk(std::uint32_t chunk_id) = 0;
  // From now on draws only the held chunks listed (a cut of a hierarchy,
  // net/cut_draw.hpp); a chunk added later is drawn only once listed.
  virtual void set_drawn(std::span<const std::uint32_t> chunk_ids) = 0;
  virtual std::size_t chunk_count() const = 0;
  virtual std::uint64_t dp_count() const = 0;

  // The exact surface for Path::reference (replaces any earlier one).
  virtual Status set_reference(const ReferenceMesh& mesh) = 0;
  // Rebuilds the normal maps when the DPs' epsilon changes.
  virtual Status set_epsilon(double epsilon) = 0;

  // Draws one frame of width x height pixels. The camera is in the DPs' frame
  // (relative_camera(world camera, store origin)), as are the chunk bounds it
  // culls with and the reference mesh. Fails for a bad size, or for
  // Path::reference without a reference mesh.
  virtual Result<FrameStats> draw(const Camera& camera, const FrameSettings& settings, int width, int height) = 0;

  // The last frame: colour (alpha = coverage) and, if it was drawn with
  // write_normals, world normals.
  virtual Image read_color() const = 0;
  virtual Result<NormalImage> read_normals() const = 0;

  // Shows the last frame in the window framebuffer (default framebuffer) of that size.
  virtual void present(int window_width, int window_height) const = 0;

  // "llvmpipe (LLVM 15.0.6, 256 bits) / 4.5 (Core Profile) Mesa 22.3.6".
  virtual std::string gl_description() const = 0;
};

} // namespace dp::render
