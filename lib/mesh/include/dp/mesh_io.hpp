// Reading triangle meshes and point clouds: PLY (ASCII, binary little and big
// endian), OBJ polygons, OFF, STL (binary and ASCII), XYZ, LAS.
//
// Every error names the source and where: "bunny.ply:12: ..." for a line of
// text, "bunny.ply: byte 4711: ..." in binary data. A set is returned whole or
// not at all. No count or length read from the input is trusted: each is
// checked against the bytes left before anything is reserved. Polygons are
// split into triangle fans; every index is checked against the vertex count;
// every coordinate must be finite.
#pragma once

#include <dp/error.hpp>
#include <dp/point_set.hpp>

#include <string>
#include <string_view>

namespace dp {

// PLY: elements "vertex" (properties x y z, optional nx ny nz, any others
// skipped, any scalar types) and "face" (a list property vertex_indices or
// vertex_index); any other element is read past. A file with no faces is a cloud.
Result<PointSet> parse_ply(std::string_view bytes, std::string_view source);

// OFF (also NOFF and COFF headers): "OFF", "nv nf ne", nv vertex lines
// (x y z, further columns ignored), nf face lines "n i1 .. in" (colour
// columns after the indices ignored). '#' starts a comment.
Result<PointSet> parse_off(std::string_view text, std::string_view source);

// STL: binary when the size is 84 + 50 * (triangle count at byte 80), ASCII
// ("solid ... facet normal ... outer loop vertex x y z ... endsolid") otherwise.
// Vertices with bit-identical coordinates are welded into one.
Result<PointSet> parse_stl(std::string_view bytes, std::string_view source);

// XYZ: one point a line, "x y z" or "x y z nx ny nz", the same column count
// on every line; blank lines and '#' comments skipped.
Result<PointSet> parse_xyz(std::string_view text, std::string_view source);

// LAS 1.0 to 1.4, uncompressed point data formats 0 to 10: X Y Z of every
// record, scaled and offset as the header says (other fields skipped). LAZ
// (compressed) input is refused with unsupported_version: Debian has no LASzip.
Result<PointSet> parse_las(std::string_view bytes, std::string_view source);

// OBJ polygon meshes: "v x y z [w]" (w ignored) and "f c1 c2 c3 ..." with
// corners "v", "v/vt", "v//vn" or "v/vt/vn" (1-based; negative counts back
// from the last v read); a line ending in '\' continues on the next; vt, vn,
// l, p, g, o, s, usemtl, mtllib and other statements are read past (normals
// come from the winding). Free-form statements (cstype, surf) are refused:
// such files are patch models (dp/model_io.hpp). A file with no f is a cloud.
Result<PointSet> parse_obj_mesh(std::string_view text, std::string_view source);

// True when the OBJ text has f statements and no free-form surfaces (no
// cstype or surf), i.e. it is for parse_obj_mesh rather than parse_obj.
bool obj_is_polygon_mesh(std::string_view text);

// True when the path's extension is one of .ply .off .stl .xyz .las .laz (any case).
bool is_point_set_path(const std::string& path);

// is_point_set_path, or an .obj file (any case) that obj_is_polygon_mesh
// accepts (the file is read; false when it cannot be).
bool is_point_set_input(const std::string& path);

// Reads the file and parses it by extension (.obj as a polygon mesh); io errors name the path.
Result<PointSet> load_point_set(const std::string& path);

} // namespace dp
