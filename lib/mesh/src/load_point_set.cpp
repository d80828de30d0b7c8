// A mesh or cloud file by extension.
#include <dp/mesh_io.hpp>

#include <algorithm>
#include <cctype>
#include <filesystem>
#include <fstream>
#include <iterator>

namespace dp {
namespace {

std::string lower_extension(const std::string& path) {
  std::string ext = std::filesystem::path(path).extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return ext;
}

Result<std::string> read_bytes(const std::string& path) {
  std::ifstream f(path, std::ios::binary);
  if (!f) return make_error(ErrorCode::io, path + ": cannot open");
  std::string bytes((std::istreambuf_iterator<char>(f)), std::istreambuf_iterator<char>());
  if (f.bad()) return make_error(ErrorCode::io, path + ": read failed");
  return bytes;
}

} // namespace

bool is_point_set_input(const std::string& path) {
  if (is_point_set_path(path)) return true;
  if (lower_extension(path) != ".obj") return false;
  const Result<std::string> bytes = read_bytes(path);
  return bytes && obj_is_polygon_mesh(bytes.value());
}

bool is_point_set_path(const std::string& path) {
  const std::string ext = lower_extension(path);
  return ext == ".ply" || ext == ".off" || ext == ".stl" || ext == ".xyz" || ext == ".las" || ext == ".laz";
}

Result<PointSet> load_point_set(const std::string& path) {
  const Result<std::string> read = read_bytes(path);
  if (!read) return read.error();
  const std::string& bytes = read.value();
  const std::string ext = lower_extension(path);
  if (ext == ".ply") return parse_ply(bytes, path);
  if (ext == ".off") return parse_off(bytes, path);
  if (ext == ".stl") return parse_stl(bytes, path);
  if (ext == ".xyz") return parse_xyz(bytes, path);
  if (ext == ".las" || ext == ".laz") return parse_las(bytes, path);
  if (ext == ".obj") return parse_obj_mesh(bytes, path);
  return make_error(ErrorCode::invalid_argument, path + ": not a .ply, .obj, .off, .stl, .xyz or .las file");
}

} // namespace dp
