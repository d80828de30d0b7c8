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

} // namespace

bool is_point_set_path(const std::string& path) {
  const std::string ext = lower_extension(path);
  return ext == ".ply" || ext == ".off" || ext == ".stl" || ext == ".xyz" || ext == ".las" || ext == ".laz";
}

Result<PointSet> load_point_set(const std::string& path) {
  std::ifstream f(path, std::ios::binary);
  if (!f) return make_error(ErrorCode::io, path + ": cannot open");
  const std::string bytes((std::istreambuf_iterator<char>(f)), std::istreambuf_iterator<char>());
  if (f.bad()) return make_error(ErrorCode::io, path + ": read failed");
  const std::string ext = lower_extension(path);
  if (ext == ".ply") return parse_ply(bytes, path);
  if (ext == ".off") return parse_off(bytes, path);
  if (ext == ".stl") return parse_stl(bytes, path);
  if (ext == ".xyz") return parse_xyz(bytes, path);
  if (ext == ".las" || ext == ".laz") return parse_las(bytes, path);
  return make_error(ErrorCode::invalid_argument, path + ": not a .ply, .off, .stl or .xyz file");
}

} // namespace dp
