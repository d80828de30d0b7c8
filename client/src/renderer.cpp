#include "shaders.hpp"

#include <dp/render/normal_maps.hpp>
#include <dp/render/renderer.hpp>
#include <dp/render/splat_radius.hpp>

#include <epoxy/gl.h>
#include <glm/geometric.hpp>
#include <glm/gtc/matrix_transform.hpp>
#include <glm/gtc/type_ptr.hpp>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstddef>
#include <map>
#include <string>
#include <utility>
#include <vector>

namespace dp::render {

const char* path_name(Path path) {
  switch (path) {
  case Path::dp: return "dp";
  case Path::dp_analytic: return "dp-analytic";
  case Path::square: return "square";
  case Path::rect: return "rect";
  case Path::ellipse: return "ellipse";
  case Path::reference: return "reference";
  }
  return "?";
}

std::optional<Path> parse_path(std::string_view name) {
  for (Path p : {Path::dp, Path::dp_analytic, Path::square, Path::rect, Path::ellipse, Path::reference})
    if (name == path_name(p)) return p;
  return std::nullopt;
}

const char* light_mode_name(LightMode mode) {
  switch (mode) {
  case LightMode::diffuse: return "diffuse";
  case LightMode::specular: return "specular";
  case LightMode::both: return "both";
  }
  return "?";
}

std::optional<LightMode> parse_light_mode(std::string_view name) {
  for (LightMode m : {LightMode::diffuse, LightMode::specular, LightMode::both})
    if (name == light_mode_name(m)) return m;
  return std::nullopt;
}

bool is_splat_path(Path path) { return path == Path::square || path == Path::rect || path == Path::ellipse; }

glm::vec3 default_light_position(const Camera& camera, double turn_radians) {
  const glm::dvec3 forward = glm::normalize(camera.target - camera.eye);
  const glm::dvec3 right = glm::normalize(glm::cross(forward, camera.up));
  const glm::dvec3 up = glm::cross(right, forward);
  const double distance = glm::length(camera.eye - camera.target);
  const glm::dvec3 offset = camera.eye - camera.target + distance * (0.6 * right + 0.9 * up);
  const glm::dvec3 turned = glm::dvec3(glm::rotate(glm::dmat4(1.0), turn_radians, up) * glm::dvec4(offset, 0.0));
  return glm::vec3(camera.target + turned);
}

namespace {

// An owned GL object name of one kind.
class GlName {
public:
  enum Kind { buffer, texture, framebuffer, vertex_array, query, program };
  GlName() = default;
  GlName(Kind kind, GLuint id) : kind_(kind), id_(id) {}
  GlName(GlName&& o) noexcept : kind_(o.kind_), id_(std::exchange(o.id_, 0)) {}
  GlName& operator=(GlName&& o) noexcept {
    if (this != &o) {
      release();
      kind_ = o.kind_;
      id_ = std::exchange(o.id_, 0);
    }
    return *this;
  }
  ~GlName() { release(); }
  GLuint id() const { return id_; }

  static GlName create(Kind kind, GLenum target = 0) {
    GLuint id = 0;
    switch (kind) {
    case buffer: glCreateBuffers(1, &id); break;
    case texture: glCreateTextures(target, 1, &id); break;
    case framebuffer: glCreateFramebuffers(1, &id); break;
    case vertex_array: glCreateVertexArrays(1, &id); break;
    case query: glCreateQueries(target, 1, &id); break;
    case program: id = glCreateProgram(); break;
    }
    return GlName(kind, id);
  }

private:
  void release() {
    if (!id_) return;
    switch (kind_) {
    case buffer: glDeleteBuffers(1, &id_); break;
    case texture: glDeleteTextures(1, &id_); break;
    case framebuffer: glDeleteFramebuffers(1, &id_); break;
    case vertex_array: glDeleteVertexArrays(1, &id_); break;
    case query: glDeleteQueries(1, &id_); break;
    case program: glDeleteProgram(id_); break;
    }
    id_ = 0;
  }
  Kind kind_ = buffer;
  GLuint id_ = 0;
};

Result<GLuint> compile_shader(GLenum stage, const std::string& source, const std::string& name) {
  const GLuint shader = glCreateShader(stage);
  const char* text = source.c_str();
  glShaderSource(shader, 1, &text, nullptr);
  glCompileShader(shader);
  GLint ok = 0;
  glGetShaderiv(shader, GL_COMPILE_STATUS, &ok);
  if (!ok) {
    GLint length = 0;
    glGetShaderiv(shader, GL_INFO_LOG_LENGTH, &length);
    std::string log(std::size_t(std::max(length, 1)), '\0');
    glGetShaderInfoLog(shader, length, nullptr, log.data());
    glDeleteShader(shader);
    return make_error(ErrorCode::invalid_argument, "shader " + name + " does not compile: " + log);
  }
  return shader;
}

Result<GlName> link_program(const char* vertex, const char* fragment, const std::vector<std::string>& defines,
                            const std::string& name) {
  std::string header = "#version 450 core\n";
  for (const std::string& d : defines) header += "#define " + d + "\n";
  header += shaders::common;
  Result<GLuint> vs = compile_shader(GL_VERTEX_SHADER, header + vertex, name + " (vertex)");
  if (!vs) return vs.error();
  Result<GLuint> fs = compile_shader(GL_FRAGMENT_SHADER, header + fragment, name + " (fragment)");
  if (!fs) {
    glDeleteShader(vs.value());
    return fs.error();
  }
  GlName program = GlName::create(GlName::program);
  glAttachShader(program.id(), vs.value());
  glAttachShader(program.id(), fs.value());
  glLinkProgram(program.id());
  glDeleteShader(vs.value());
  glDeleteShader(fs.value());
  GLint ok = 0;
  glGetProgramiv(program.id(), GL_LINK_STATUS, &ok);
  if (!ok) {
    GLint length = 0;
    glGetProgramiv(program.id(), GL_INFO_LOG_LENGTH, &length);
    std::string log(std::size_t(std::max(length, 1)), '\0');
    glGetProgramInfoLog(program.id(), length, nullptr, log.data());
    return make_error(ErrorCode::invalid_argument, "program " + name + " does not link: " + log);
  }
  return program;
}

struct Chunk {
  GlName dps;         // the DifferentialPoint array, 72 bytes per instance
  GlName radii;       // one float per DP, made on the first splat frame
  std::uint32_t count = 0;
  glm::dvec3 lo{0.0}, hi{0.0};
  double rectangle_reach = 0; // how far a DP rectangle reaches beyond its centre
  double splat_reach = 0;     // the same for the splat square's corners
  glm::dvec3 cone_axis{0.0, 0.0, 1.0};
  double cone_cos = -1.0;
  bool drawn = true; // see set_drawn
};

class GlRenderer final : public Renderer {
public:
  Status init(const RendererConfig& config);

  Status add_chunk(std::uint32_t chunk_id, const ChunkInfo& info, std::span<const DifferentialPoint> dps) override;
  void remove_chunk(std::uint32_t chunk_id) override { chunks_.erase(chunk_id); }
  std::size_t chunk_count() const override { return chunks_.size(); }
  void set_drawn(std::span<const std::uint32_t> chunk_ids) override {
    for (auto& [id, c] : chunks_) c.drawn = false;
    for (std::uint32_t id : chunk_ids)
      if (auto it = chunks_.find(id); it != chunks_.end()) it->second.drawn = true;
    draw_all_ = false;
  }
  std::uint64_t dp_count() const override {
    std::uint64_t n = 0;
    for (const auto& [id, c] : chunks_) n += c.count;
    return n;
  }
  Status set_reference(const ReferenceMesh& mesh) override;
  Status set_epsilon(double epsilon) override;
  Result<FrameStats> draw(const Camera& camera, const FrameSettings& settings, int width, int height) override;
  Image read_color() const override;
  Result<NormalImage> read_normals() const override;
  void present(int window_width, int window_height) const override;
  std::string gl_description() const override;

private:
  Result<GLuint> program(const char* vertex, const char* fragment, std::vector<std::string> defines,
                         const std::string& name);
  void resize_targets(int width, int height);
  void make_splat_radii(Chunk& chunk);
  void set_common_uniforms(GLuint program, const Camera& camera, const FrameSettings& settings) const;
  void draw_chunks(GLuint vao, bool splats, const Camera& camera, FrameStats& stats);
  Status check_frame(const FrameSettings& settings, int width, int height) const;
  void begin_target(GLuint fbo, bool normals) const;
  // One method a render path; each draws into the bound target and counts what it drew.
  using Defines = std::vector<std::string>;
  Status draw_dp(const Camera& camera, const FrameSettings& s, const Defines& defines, FrameStats& stats);
  Status draw_flat_splats(const Camera& camera, const FrameSettings& s, const Defines& defines, FrameStats& stats);
  Status draw_ellipses(const Camera& camera, const FrameSettings& s, const Defines& defines, FrameStats& stats);
  Status draw_reference(const Camera& camera, const FrameSettings& s, const Defines& defines, FrameStats& stats);

  RendererConfig config_;
  std::map<std::uint32_t, Chunk> chunks_;
  bool draw_all_ = true; // until set_drawn is called
  std::map<std::string, GlName> programs_;
  GlName dp_vao_, splat_vao_, reference_vao_, empty_vao_;
  GlName normal_maps_, splat_kernel_;
  GlName reference_vertices_, reference_indices_;
  std::size_t reference_index_count_ = 0;
  GlName timer_;
  // Render targets: colour + optional normals + depth, and the ellipse path's accumulators.
  int width_ = 0, height_ = 0;
  GlName fbo_, accum_fbo_, color_, normals_, depth_, accum_color_, accum_normals_;
  bool last_frame_has_normals_ = false;
};

Status GlRenderer::init(const RendererConfig& config) {
  if (config.normal_map_count < 2 || config.normal_map_count > 2048)
    return make_error(ErrorCode::invalid_argument, "normal map count must be 2..2048");
  if (config.normal_map_size < 2 || config.normal_map_size > 1024)
    return make_error(ErrorCode::invalid_argument, "normal map size must be 2..1024");
  if (config.splat_kernel_size < 2 || config.splat_kernel_size > 4096)
    return make_error(ErrorCode::invalid_argument, "splat kernel size must be 2..4096");
  if (epoxy_gl_version() < 45) return make_error(ErrorCode::io, "OpenGL 4.5 is required, the context has " +
                                                                    std::to_string(epoxy_gl_version()));
  config_ = config;

  // The DP array is the per-instance vertex buffer as is.
  dp_vao_ = GlName::create(GlName::vertex_array);
  splat_vao_ = GlName::create(GlName::vertex_array);
  for (GLuint vao : {dp_vao_.id(), splat_vao_.id()}) {
    auto attrib = [vao](GLuint index, GLint size, GLenum type, GLboolean normalized, std::size_t offset) {
      glEnableVertexArrayAttrib(vao, index);
      glVertexArrayAttribFormat(vao, index, size, type, normalized, GLuint(offset));
      glVertexArrayAttribBinding(vao, index, 0);
    };
    attrib(0, 3, GL_FLOAT, GL_FALSE, offsetof(DifferentialPoint, position));
    attrib(1, 3, GL_FLOAT, GL_FALSE, offsetof(DifferentialPoint, normal));
    attrib(2, 3, GL_FLOAT, GL_FALSE, offsetof(DifferentialPoint, dir_u));
    attrib(3, 3, GL_FLOAT, GL_FALSE, offsetof(DifferentialPoint, dir_v));
    attrib(4, 2, GL_FLOAT, GL_FALSE, offsetof(DifferentialPoint, k_u));
    attrib(5, 2, GL_FLOAT, GL_FALSE, offsetof(DifferentialPoint, lambda_u));
    attrib(6, 3, GL_UNSIGNED_BYTE, GL_TRUE, offsetof(DifferentialPoint, diffuse));
    attrib(7, 3, GL_UNSIGNED_BYTE, GL_TRUE, offsetof(DifferentialPoint, specular));
    glEnableVertexArrayAttrib(vao, 9); // the edge clip codes, as integers
    glVertexArrayAttribIFormat(vao, 9, 2, GL_UNSIGNED_BYTE, GLuint(offsetof(DifferentialPoint, clip)));
    glVertexArrayAttribBinding(vao, 9, 0);
    glVertexArrayBindingDivisor(vao, 0, 1);
  }
  glEnableVertexArrayAttrib(splat_vao_.id(), 8);
  glVertexArrayAttribFormat(splat_vao_.id(), 8, 1, GL_FLOAT, GL_FALSE, 0);
  glVertexArrayAttribBinding(splat_vao_.id(), 8, 1);
  glVertexArrayBindingDivisor(splat_vao_.id(), 1, 1);

  reference_vao_ = GlName::create(GlName::vertex_array);
  for (GLuint index : {0u, 1u}) {
    glEnableVertexArrayAttrib(reference_vao_.id(), index);
    glVertexArrayAttribFormat(reference_vao_.id(), index, 3, GL_FLOAT, GL_FALSE,
                              GLuint(index == 0 ? offsetof(ReferenceVertex, position) : offsetof(ReferenceVertex, normal)));
    glVertexArrayAttribBinding(reference_vao_.id(), index, 0);
  }
  empty_vao_ = GlName::create(GlName::vertex_array);
  timer_ = GlName::create(GlName::query, GL_TIME_ELAPSED);

  // The ellipse weight map: a truncated Gaussian over the unit disc, zero outside.
  const int k = config.splat_kernel_size;
  std::vector<float> kernel(std::size_t(k) * k);
  for (int y = 0; y < k; ++y)
    for (int x = 0; x < k; ++x) {
      const double sx = 2.0 * (x + 0.5) / k - 1.0, sy = 2.0 * (y + 0.5) / k - 1.0;
      const double r2 = sx * sx + sy * sy;
      kernel[std::size_t(y) * k + x] = r2 <= 1.0 ? float(std::exp(-2.0 * r2)) : 0.0f;
    }
  splat_kernel_ = GlName::create(GlName::texture, GL_TEXTURE_2D);
  glTextureStorage2D(splat_kernel_.id(), 1, GL_R32F, k, k);
  glTextureSubImage2D(splat_kernel_.id(), 0, 0, 0, k, k, GL_RED, GL_FLOAT, kernel.data());
  glTextureParameteri(splat_kernel_.id(), GL_TEXTURE_MIN_FILTER, GL_LINEAR);
  glTextureParameteri(splat_kernel_.id(), GL_TEXTURE_MAG_FILTER, GL_LINEAR);
  glTextureParameteri(splat_kernel_.id(), GL_TEXTURE_WRAP_S, GL_CLAMP_TO_EDGE);
  glTextureParameteri(splat_kernel_.id(), GL_TEXTURE_WRAP_T, GL_CLAMP_TO_EDGE);

  if (Status s = set_epsilon(config.epsilon); !s) return s;
  if (GLenum e = glGetError(); e != GL_NO_ERROR)
    return make_error(ErrorCode::io, "OpenGL error " + std::to_string(e) + " while setting up the renderer");
  return {};
}

Status GlRenderer::set_epsilon(double epsilon) {
  if (!(epsilon > 0.0 && epsilon <= 1.0))
    return make_error(ErrorCode::invalid_argument, "epsilon must be in (0, 1], got " + std::to_string(epsilon));
  if (normal_maps_.id() && epsilon == config_.epsilon) return {};
  config_.epsilon = epsilon;
  const NormalMapParams params{config_.normal_map_count, config_.normal_map_size, epsilon};
  const std::vector<std::uint16_t> texels = make_normal_maps(params);
  const int levels = int(std::floor(std::log2(double(params.size)))) + 1;
  normal_maps_ = GlName::create(GlName::texture, GL_TEXTURE_2D_ARRAY);
  glTextureStorage3D(normal_maps_.id(), levels, GL_RGBA16, params.size, params.size, params.count);
  glTextureSubImage3D(normal_maps_.id(), 0, 0, 0, 0, params.size, params.size, params.count, GL_RGBA,
                      GL_UNSIGNED_SHORT, texels.data());
  glGenerateTextureMipmap(normal_maps_.id());
  glTextureParameteri(normal_maps_.id(), GL_TEXTURE_MIN_FILTER, GL_LINEAR_MIPMAP_LINEAR);
  glTextureParameteri(normal_maps_.id(), GL_TEXTURE_MAG_FILTER, GL_LINEAR);
  glTextureParameteri(normal_maps_.id(), GL_TEXTURE_WRAP_S, GL_CLAMP_TO_EDGE);
  glTextureParameteri(normal_maps_.id(), GL_TEXTURE_WRAP_T, GL_CLAMP_TO_EDGE);
  return {};
}

Status GlRenderer::add_chunk(std::uint32_t chunk_id, const ChunkInfo& info, std::span<const DifferentialPoint> dps) {
  const std::string name = "chunk " + std::to_string(chunk_id);
  if (info.dp_count != dps.size())
    return make_error(ErrorCode::invalid_argument, name + ": info says " + std::to_string(info.dp_count) +
                                                       " DPs, " + std::to_string(dps.size()) + " given");
  Chunk c;
  c.count = std::uint32_t(dps.size());
  c.lo = glm::dvec3(info.bounds_min);
  c.hi = glm::dvec3(info.bounds_max);
  c.cone_axis = glm::dvec3(info.cone_axis);
  c.cone_cos = info.cone_cos;
  if (!std::isfinite(glm::dot(c.lo + c.hi, c.cone_axis)) || !std::isfinite(c.cone_cos) ||
      glm::any(glm::greaterThan(c.lo, c.hi)))
    return make_error(ErrorCode::corrupt, name + ": bounds or normal cone are not finite and ordered");
  // Culling trusts the bounds, so check them; a NaN would show as a speckle, so refuse it.
  // Lossy codecs (dpq: 1e-5 of the model's diagonal) move DPs slightly past
  // bounds taken before coding, and a chunk lying in a coordinate plane has
  // almost no relative slack there: a DP within 1e-3 of the chunk's diagonal
  // of the box widens it (culling stays exact), only one farther is corrupt.
  const glm::dvec3 slack = 1e-5 * (glm::abs(c.lo) + glm::abs(c.hi)) + 1e-3 * glm::length(c.hi - c.lo) + 1e-30;
  const glm::dvec3 lo = c.lo, hi = c.hi;
  for (std::size_t i = 0; i < dps.size(); ++i) {
    const DifferentialPoint& dp = dps[i];
    if (!is_finite(dp)) return make_error(ErrorCode::non_finite, name + ": DP " + std::to_string(i) + " is not finite");
    const glm::dvec3 p(dp.position);
    if (glm::any(glm::lessThan(p, lo - slack)) || glm::any(glm::greaterThan(p, hi + slack)))
      return make_error(ErrorCode::corrupt, name + ": DP " + std::to_string(i) + " lies outside the chunk bounds");
    c.lo = glm::min(c.lo, p);
    c.hi = glm::max(c.hi, p);
    c.rectangle_reach = std::max(c.rectangle_reach, std::hypot(double(dp.lambda_u), double(dp.lambda_v)));
  }
  if (!dps.empty()) {
    c.dps = GlName::create(GlName::buffer);
    glNamedBufferStorage(c.dps.id(), GLsizeiptr(dps.size_bytes()), dps.data(), 0);
  }
  c.drawn = draw_all_;
  chunks_[chunk_id] = std::move(c);
  return {};
}

void GlRenderer::make_splat_radii(Chunk& chunk) {
  std::vector<DifferentialPoint> dps(chunk.count);
  glGetNamedBufferSubData(chunk.dps.id(), 0, GLsizeiptr(dps.size() * sizeof(DifferentialPoint)), dps.data());
  std::vector<float> radii(dps.size());
  splat_radii(dps, radii);
  for (float r : radii) chunk.splat_reach = std::max(chunk.splat_reach, std::sqrt(2.0) * r);
  chunk.radii = GlName::create(GlName::buffer);
  glNamedBufferStorage(chunk.radii.id(), GLsizeiptr(radii.size() * sizeof(float)), radii.data(), 0);
}

Status GlRenderer::set_reference(const ReferenceMesh& mesh) {
  for (std::uint32_t i : mesh.indices)
    if (i >= mesh.vertices.size()) return make_error(ErrorCode::out_of_range, "reference mesh index out of range");
  reference_vertices_ = GlName::create(GlName::buffer);
  reference_indices_ = GlName::create(GlName::buffer);
  if (!mesh.vertices.empty())
    glNamedBufferStorage(reference_vertices_.id(), GLsizeiptr(mesh.vertices.size() * sizeof(ReferenceVertex)),
                         mesh.vertices.data(), 0);
  if (!mesh.indices.empty())
    glNamedBufferStorage(reference_indices_.id(), GLsizeiptr(mesh.indices.size() * sizeof(std::uint32_t)),
                         mesh.indices.data(), 0);
  reference_index_count_ = mesh.indices.size();
  glVertexArrayVertexBuffer(reference_vao_.id(), 0, reference_vertices_.id(), 0, sizeof(ReferenceVertex));
  glVertexArrayElementBuffer(reference_vao_.id(), reference_indices_.id());
  return {};
}

Result<GLuint> GlRenderer::program(const char* vertex, const char* fragment, std::vector<std::string> defines,
                                   const std::string& name) {
  std::string key = name;
  for (const std::string& d : defines) key += " " + d;
  auto it = programs_.find(key);
  if (it != programs_.end()) return it->second.id();
  Result<GlName> p = link_program(vertex, fragment, defines, key);
  if (!p) return p.error();
  const GLuint id = p.value().id();
  programs_.emplace(key, std::move(p.value()));
  return id;
}

void GlRenderer::resize_targets(int width, int height) {
  if (width == width_ && height == height_) return;
  width_ = width;
  height_ = height;
  auto target = [&](GLenum format) {
    GlName t = GlName::create(GlName::texture, GL_TEXTURE_2D);
    glTextureStorage2D(t.id(), 1, format, width, height);
    glTextureParameteri(t.id(), GL_TEXTURE_MIN_FILTER, GL_NEAREST);
    glTextureParameteri(t.id(), GL_TEXTURE_MAG_FILTER, GL_NEAREST);
    return t;
  };
  color_ = target(GL_RGBA8);
  normals_ = target(GL_RGBA32F);
  depth_ = target(GL_DEPTH_COMPONENT32F);
  accum_color_ = target(GL_RGBA32F);
  accum_normals_ = target(GL_RGBA32F);
  fbo_ = GlName::create(GlName::framebuffer);
  glNamedFramebufferTexture(fbo_.id(), GL_COLOR_ATTACHMENT0, color_.id(), 0);
  glNamedFramebufferTexture(fbo_.id(), GL_COLOR_ATTACHMENT1, normals_.id(), 0);
  glNamedFramebufferTexture(fbo_.id(), GL_DEPTH_ATTACHMENT, depth_.id(), 0);
  accum_fbo_ = GlName::create(GlName::framebuffer);
  glNamedFramebufferTexture(accum_fbo_.id(), GL_COLOR_ATTACHMENT0, accum_color_.id(), 0);
  glNamedFramebufferTexture(accum_fbo_.id(), GL_COLOR_ATTACHMENT1, accum_normals_.id(), 0);
  glNamedFramebufferTexture(accum_fbo_.id(), GL_DEPTH_ATTACHMENT, depth_.id(), 0);
}

void GlRenderer::set_common_uniforms(GLuint p, const Camera& camera, const FrameSettings& s) const {
  const glm::mat4 view_projection(projection_matrix(camera) * view_matrix(camera));
  glProgramUniformMatrix4fv(p, glGetUniformLocation(p, "u_view_projection"), 1, GL_FALSE,
                            glm::value_ptr(view_projection));
  glProgramUniform3fv(p, glGetUniformLocation(p, "u_eye"), 1, glm::value_ptr(glm::vec3(camera.eye)));
  glProgramUniform3fv(p, glGetUniformLocation(p, "u_light"), 1, glm::value_ptr(s.light_position));
  glProgramUniform1f(p, glGetUniformLocation(p, "u_shininess"), s.shininess);
  glProgramUniform1f(p, glGetUniformLocation(p, "u_ambient"), s.ambient);
}

void GlRenderer::draw_chunks(GLuint vao, bool splats, const Camera& camera, FrameStats& stats) {
  const Frustum frustum = make_frustum(camera);
  glBindVertexArray(vao);
  for (auto& [id, c] : chunks_) {
    if (c.count == 0 || !(draw_all_ || c.drawn)) continue;
    const double reach = splats ? c.splat_reach : c.rectangle_reach;
    const glm::dvec3 lo = c.lo - reach, hi = c.hi + reach;
    if (box_outside_frustum(frustum, lo, hi)) {
      ++stats.chunks_outside_frustum;
      continue;
    }
    // A drawn cut (set_drawn) holds facing-away nodes on purpose: the back of
    // an open surface shows through its openings (lod_select.hpp).
    if (draw_all_ && cone_faces_away(lo, hi, c.cone_axis, c.cone_cos, camera.eye)) {
      ++stats.chunks_facing_away;
      continue;
    }
    glVertexArrayVertexBuffer(vao, 0, c.dps.id(), 0, sizeof(DifferentialPoint));
    if (splats) glVertexArrayVertexBuffer(vao, 1, c.radii.id(), 0, sizeof(float));
    glDrawArraysInstanced(GL_TRIANGLE_STRIP, 0, 4, GLsizei(c.count));
    ++stats.chunks_drawn;
    stats.primitives_drawn += c.count;
  }
}

Status GlRenderer::check_frame(const FrameSettings& s, int width, int height) const {
  if (width < 1 || height < 1 || width > k_max_image_side || height > k_max_image_side)
    return make_error(ErrorCode::invalid_argument, "frame size " + std::to_string(width) + " x " +
                                                       std::to_string(height) + " is out of range");
  if (s.path == Path::reference && reference_index_count_ == 0)
    return make_error(ErrorCode::invalid_argument, "the reference path needs a model (no reference surface loaded)");
  if (!(s.shininess > 0.0f) || !std::isfinite(s.shininess) || !std::isfinite(s.ambient) ||
      !std::isfinite(glm::dot(s.light_position, s.light_position)))
    return make_error(ErrorCode::invalid_argument, "shininess, ambient and light position must be finite (shininess > 0)");
  return {};
}

// Binds fbo (colour, and normals when asked for) cleared, with the depth
// state every path starts from.
void GlRenderer::begin_target(GLuint fbo, bool normals) const {
  const GLenum both_buffers[] = {GL_COLOR_ATTACHMENT0, GL_COLOR_ATTACHMENT1};
  glNamedFramebufferDrawBuffers(fbo, normals ? 2 : 1, both_buffers);
  glBindFramebuffer(GL_FRAMEBUFFER, fbo);
  const float zero[4] = {0, 0, 0, 0};
  glClearNamedFramebufferfv(fbo, GL_COLOR, 0, zero);
  if (normals) glClearNamedFramebufferfv(fbo, GL_COLOR, 1, zero);
}

Result<FrameStats> GlRenderer::draw(const Camera& camera, const FrameSettings& s, int width, int height) {
  const auto t0 = std::chrono::steady_clock::now();
  if (Status st = check_frame(s, width, height); !st) return st.error();
  if (is_splat_path(s.path))
    for (auto& [id, c] : chunks_)
      if (c.count && !c.radii.id()) make_splat_radii(c);
  resize_targets(width, height);

  std::vector<std::string> defines;
  if (s.light != LightMode::specular) defines.push_back("LIGHT_DIFFUSE");
  if (s.light != LightMode::diffuse) defines.push_back("LIGHT_SPECULAR");
  if (s.write_normals) defines.push_back("WRITE_NORMALS");

  begin_target(fbo_.id(), s.write_normals);
  glViewport(0, 0, width, height);
  const float far_depth = 1.0f;
  glClearNamedFramebufferfv(fbo_.id(), GL_DEPTH, 0, &far_depth);
  glEnable(GL_DEPTH_TEST);
  glDepthFunc(GL_LESS);
  glDepthMask(GL_TRUE);
  glDisable(GL_BLEND);
  glDisable(GL_CULL_FACE);
  glColorMask(GL_TRUE, GL_TRUE, GL_TRUE, GL_TRUE);

  FrameStats stats;
  glBeginQuery(GL_TIME_ELAPSED, timer_.id());
  Status status;
  switch (s.path) {
  case Path::dp:
  case Path::dp_analytic: status = draw_dp(camera, s, defines, stats); break;
  case Path::square:
  case Path::rect: status = draw_flat_splats(camera, s, defines, stats); break;
  case Path::ellipse: status = draw_ellipses(camera, s, defines, stats); break;
  case Path::reference: status = draw_reference(camera, s, defines, stats); break;
  }
  glEndQuery(GL_TIME_ELAPSED);
  glFinish();
  GLuint64 elapsed_ns = 0;
  glGetQueryObjectui64v(timer_.id(), GL_QUERY_RESULT, &elapsed_ns);
  glBindVertexArray(0);
  glUseProgram(0);
  glBindFramebuffer(GL_FRAMEBUFFER, 0);
  if (!status) return status.error();
  if (GLenum e = glGetError(); e != GL_NO_ERROR)
    return make_error(ErrorCode::io, "OpenGL error " + std::to_string(e) + " while drawing " + path_name(s.path));
  last_frame_has_normals_ = s.write_normals;
  stats.gpu_ms = double(elapsed_ns) * 1e-6;
  stats.cpu_ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  return stats;
}

std::vector<std::string> with_defines(std::vector<std::string> defines, std::initializer_list<const char*> extra) {
  defines.insert(defines.end(), extra.begin(), extra.end());
  return defines;
}

// dp and dp-analytic: tangent rectangles, ray-cast onto each DP's paraboloid,
// normal-mapped (dp) or with the normal model per pixel (ANALYTIC).
Status GlRenderer::draw_dp(const Camera& camera, const FrameSettings& s, const std::vector<std::string>& defines,
                           FrameStats& stats) {
  Result<GLuint> p = program(shaders::dp_vertex, shaders::dp_fragment,
                             s.path == Path::dp ? defines : with_defines(defines, {"ANALYTIC"}), "dp");
  if (!p) return p.error();
  set_common_uniforms(p.value(), camera, s);
  glProgramUniform1i(p.value(), glGetUniformLocation(p.value(), "u_map_count"), config_.normal_map_count);
  glProgramUniform1f(p.value(), glGetUniformLocation(p.value(), "u_map_extent"), float(map_u_extent(config_.epsilon)));
  glProgramUniform1i(p.value(), glGetUniformLocation(p.value(), "u_maps"), 0);
  glBindTextureUnit(0, normal_maps_.id());
  glUseProgram(p.value());
  draw_chunks(dp_vao_.id(), false, camera, stats);
  return {};
}

// square and rect: screen-aligned flat-shaded splats.
Status GlRenderer::draw_flat_splats(const Camera& camera, const FrameSettings& s,
                                    const std::vector<std::string>& defines, FrameStats& stats) {
  Result<GLuint> p = program(shaders::splat_vertex, shaders::splat_fragment,
                             with_defines(defines, {s.path == Path::square ? "SPLAT_SQUARE" : "SPLAT_RECT"}), "splat");
  if (!p) return p.error();
  const glm::dmat4 view = view_matrix(camera);
  const glm::vec3 camera_right(view[0][0], view[1][0], view[2][0]), camera_up(view[0][1], view[1][1], view[2][1]);
  set_common_uniforms(p.value(), camera, s);
  glProgramUniform3fv(p.value(), glGetUniformLocation(p.value(), "u_camera_right"), 1, glm::value_ptr(camera_right));
  glProgramUniform3fv(p.value(), glGetUniformLocation(p.value(), "u_camera_up"), 1, glm::value_ptr(camera_up));
  glProgramUniform1f(p.value(), glGetUniformLocation(p.value(), "u_depth_offset"), 0.0f);
  glUseProgram(p.value());
  draw_chunks(splat_vao_.id(), true, camera, stats);
  return {};
}

// ellipse, in three passes:
// 1: visibility: depth of the discs pushed back along the view ray.
// 2: every disc within that offset of the front adds weight x colour.
// 3: the sums are normalised into the frame.
Status GlRenderer::draw_ellipses(const Camera& camera, const FrameSettings& s, const std::vector<std::string>& defines,
                                 FrameStats& stats) {
  Result<GLuint> depth_pass = program(shaders::splat_vertex, shaders::splat_fragment,
                                      {"SPLAT_ELLIPSE", "DEPTH_ONLY"}, "splat");
  Result<GLuint> accumulate = program(shaders::splat_vertex, shaders::splat_fragment,
                                      with_defines(defines, {"SPLAT_ELLIPSE", "ACCUMULATE"}), "splat");
  Result<GLuint> resolve = program(shaders::resolve_vertex, shaders::resolve_fragment, defines, "resolve");
  if (!depth_pass) return depth_pass.error();
  if (!accumulate) return accumulate.error();
  if (!resolve) return resolve.error();
  for (GLuint p : {depth_pass.value(), accumulate.value()}) {
    set_common_uniforms(p, camera, s);
    glProgramUniform1i(p, glGetUniformLocation(p, "u_kernel"), 0);
  }
  glBindTextureUnit(0, splat_kernel_.id());
  glProgramUniform1f(depth_pass.value(), glGetUniformLocation(depth_pass.value(), "u_depth_offset"),
                     s.ellipse_depth_offset);
  glProgramUniform1f(accumulate.value(), glGetUniformLocation(accumulate.value(), "u_depth_offset"), 0.0f);
  glColorMask(GL_FALSE, GL_FALSE, GL_FALSE, GL_FALSE);
  glUseProgram(depth_pass.value());
  draw_chunks(splat_vao_.id(), true, camera, stats);
  glColorMask(GL_TRUE, GL_TRUE, GL_TRUE, GL_TRUE);

  begin_target(accum_fbo_.id(), s.write_normals);
  glDepthFunc(GL_LEQUAL);
  glDepthMask(GL_FALSE);
  glEnable(GL_BLEND);
  glBlendFunc(GL_ONE, GL_ONE);
  glUseProgram(accumulate.value());
  FrameStats second_pass; // the same splats again: count them once
  draw_chunks(splat_vao_.id(), true, camera, second_pass);
  glDisable(GL_BLEND);

  glBindFramebuffer(GL_FRAMEBUFFER, fbo_.id());
  glDisable(GL_DEPTH_TEST);
  glProgramUniform1i(resolve.value(), glGetUniformLocation(resolve.value(), "u_accum_color"), 1);
  glProgramUniform1i(resolve.value(), glGetUniformLocation(resolve.value(), "u_accum_normal"), 2);
  glBindTextureUnit(1, accum_color_.id());
  glBindTextureUnit(2, accum_normals_.id());
  glUseProgram(resolve.value());
  glBindVertexArray(empty_vao_.id());
  glDrawArrays(GL_TRIANGLES, 0, 3);
  glDepthMask(GL_TRUE);
  glEnable(GL_DEPTH_TEST);
  return {};
}

// reference: the model's exact surface, tessellated, analytic normals.
Status GlRenderer::draw_reference(const Camera& camera, const FrameSettings& s,
                                  const std::vector<std::string>& defines, FrameStats& stats) {
  Result<GLuint> p = program(shaders::reference_vertex, shaders::reference_fragment, defines, "reference");
  if (!p) return p.error();
  set_common_uniforms(p.value(), camera, s);
  const glm::vec3 kd = glm::vec3(s.reference_diffuse.r, s.reference_diffuse.g, s.reference_diffuse.b) / 255.0f;
  const glm::vec3 ks = glm::vec3(s.reference_specular.r, s.reference_specular.g, s.reference_specular.b) / 255.0f;
  glProgramUniform3fv(p.value(), glGetUniformLocation(p.value(), "u_kd"), 1, glm::value_ptr(kd));
  glProgramUniform3fv(p.value(), glGetUniformLocation(p.value(), "u_ks"), 1, glm::value_ptr(ks));
  glUseProgram(p.value());
  glBindVertexArray(reference_vao_.id());
  glDrawElements(GL_TRIANGLES, GLsizei(reference_index_count_), GL_UNSIGNED_INT, nullptr);
  stats.primitives_drawn = reference_index_count_ / 3;
  return {};
}

Image GlRenderer::read_color() const {
  Image image;
  if (!width_) return image;
  image.width = width_;
  image.height = height_;
  std::vector<std::uint8_t> bottom_up(std::size_t(width_) * height_ * 4);
  glPixelStorei(GL_PACK_ALIGNMENT, 1);
  glGetTextureImage(color_.id(), 0, GL_RGBA, GL_UNSIGNED_BYTE, GLsizei(bottom_up.size()), bottom_up.data());
  image.rgba.resize(bottom_up.size());
  const std::size_t row = std::size_t(width_) * 4;
  for (int y = 0; y < height_; ++y)
    std::copy_n(&bottom_up[std::size_t(height_ - 1 - y) * row], row, &image.rgba[std::size_t(y) * row]);
  return image;
}

Result<NormalImage> GlRenderer::read_normals() const {
  if (!width_ || !last_frame_has_normals_)
    return make_error(ErrorCode::invalid_argument, "the last frame was not drawn with write_normals");
  NormalImage image;
  image.width = width_;
  image.height = height_;
  std::vector<float> bottom_up(std::size_t(width_) * height_ * 3);
  glPixelStorei(GL_PACK_ALIGNMENT, 1);
  glGetTextureImage(normals_.id(), 0, GL_RGB, GL_FLOAT, GLsizei(bottom_up.size() * sizeof(float)), bottom_up.data());
  image.xyz.resize(bottom_up.size());
  const std::size_t row = std::size_t(width_) * 3;
  for (int y = 0; y < height_; ++y)
    std::copy_n(&bottom_up[std::size_t(height_ - 1 - y) * row], row, &image.xyz[std::size_t(y) * row]);
  return image;
}

void GlRenderer::present(int window_width, int window_height) const {
  if (!width_) return;
  glBlitNamedFramebuffer(fbo_.id(), 0, 0, 0, width_, height_, 0, 0, window_width, window_height,
                         GL_COLOR_BUFFER_BIT, GL_LINEAR);
}

std::string GlRenderer::gl_description() const {
  const auto text = [](GLenum name) {
    const GLubyte* s = glGetString(name);
    return s ? std::string(reinterpret_cast<const char*>(s)) : std::string("?");
  };
  return text(GL_RENDERER) + " / " + text(GL_VERSION);
}

} // namespace

Result<std::unique_ptr<Renderer>> Renderer::create(const RendererConfig& config) {
  auto renderer = std::make_unique<GlRenderer>();
  if (Status s = renderer->init(config); !s) return s.error();
  return std::unique_ptr<Renderer>(std::move(renderer));
}

} // namespace dp::render
