// The mesh and point-cloud readers: each format's valid forms, and malformed
// input refused with an error that names the place and the problem.
#include <dp/mesh_io.hpp>

#include <gtest/gtest.h>

#include <array>
#include <bit>
#include <cstring>
#include <string>

namespace dp {
namespace {

std::string err_of(const Result<PointSet>& r) { return r.ok() ? std::string("(ok)") : r.error().describe(); }

const char* k_ascii_ply =
    "ply\nformat ascii 1.0\ncomment two triangles\nelement vertex 4\nproperty float x\nproperty float y\n"
    "property float z\nproperty uchar red\nelement face 1\nproperty list uchar int vertex_indices\n"
    "element edge 1\nproperty int a\nproperty int b\nend_header\n"
    "0 0 0 1\n1 0 0 2\n1 1 0 3\n0 1 0 4\n4 0 1 2 3\n0 1\n";

TEST(MeshIo, PlyAsciiQuadBecomesTwoTriangles) {
  const Result<PointSet> r = parse_ply(k_ascii_ply, "q.ply");
  ASSERT_TRUE(r.ok()) << err_of(r);
  ASSERT_EQ(r.value().positions.size(), 4u);
  ASSERT_EQ(r.value().triangles.size(), 2u);
  EXPECT_EQ(r.value().triangles[1], (std::array<std::uint32_t, 3>{0, 2, 3}));
  EXPECT_EQ(r.value().positions[2], glm::dvec3(1, 1, 0));
  EXPECT_TRUE(r.value().normals.empty());
}

template <class T>
void put(std::string& s, T v, bool big) {
  char b[sizeof(T)];
  std::memcpy(b, &v, sizeof(T));
  if (big != (std::endian::native == std::endian::big))
    for (std::size_t i = 0; i < sizeof(T) / 2; ++i) std::swap(b[i], b[sizeof(T) - 1 - i]);
  s.append(b, sizeof(T));
}

std::string binary_ply(bool big) {
  std::string s = std::string("ply\nformat ") + (big ? "binary_big_endian" : "binary_little_endian") +
                  " 1.0\nelement vertex 3\nproperty double x\nproperty double y\nproperty double z\n"
                  "property float nx\nproperty float ny\nproperty float nz\n"
                  "element face 1\nproperty list uchar uint vertex_indices\nend_header\n";
  for (int i = 0; i < 3; ++i) {
    put<double>(s, i, big); put<double>(s, i * 2.5, big); put<double>(s, -1.0, big);
    put<float>(s, 0, big); put<float>(s, 0, big); put<float>(s, 1, big);
  }
  put<std::uint8_t>(s, 3, big);
  for (std::uint32_t i : {2u, 1u, 0u}) put<std::uint32_t>(s, i, big);
  return s;
}

TEST(MeshIo, PlyBinaryBothByteOrdersAgree) {
  for (bool big : {false, true}) {
    const Result<PointSet> r = parse_ply(binary_ply(big), "b.ply");
    ASSERT_TRUE(r.ok()) << err_of(r);
    ASSERT_EQ(r.value().positions.size(), 3u);
    EXPECT_EQ(r.value().positions[2], glm::dvec3(2, 5, -1));
    ASSERT_EQ(r.value().normals.size(), 3u);
    EXPECT_EQ(r.value().normals[1], glm::dvec3(0, 0, 1));
    ASSERT_EQ(r.value().triangles.size(), 1u);
    EXPECT_EQ(r.value().triangles[0], (std::array<std::uint32_t, 3>{2, 1, 0}));
  }
}

TEST(MeshIo, PlyMalformedNamesPlace) {
  std::string s = k_ascii_ply;
  EXPECT_NE(err_of(parse_ply(std::string(s).replace(s.find("4 0 1 2 3"), 9, "4 0 1 2 9"), "q.ply")).find("q.ply:19: vertex index 9"), std::string::npos);
  EXPECT_NE(err_of(parse_ply(std::string(s).replace(s.find("1 1 0 3"), 7, "1 x 0 3"), "q.ply")).find("q.ply:17: 'x' is not"), std::string::npos);
  EXPECT_NE(err_of(parse_ply(std::string(s).replace(s.find("vertex 4"), 8, "vertex 99999999"), "q.ply")).find("more than the file holds"), std::string::npos);
  EXPECT_NE(err_of(parse_ply("ply\nformat ascii 2.0\nend_header\n", "v.ply")).find("v.ply:2:"), std::string::npos);
  EXPECT_NE(err_of(parse_ply("plx\n", "m.ply")).find("bad_magic"), std::string::npos);
  // Found by the fuzzer: a vertex element with normals, then one without.
  EXPECT_NE(err_of(parse_ply("ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\nproperty float y\n"
                             "property float z\nproperty float nx\nproperty float ny\nproperty float nz\n"
                             "element vertex 1\nproperty float x\nproperty float y\nproperty float z\n"
                             "end_header\n0 0 0 0 0 1\n1 0 0\n", "d.ply"))
                .find("more than one element vertex"), std::string::npos);
  const std::string b = binary_ply(false);
  EXPECT_NE(err_of(parse_ply(b.substr(0, b.size() - 3), "t.ply")).find("byte"), std::string::npos);
  EXPECT_NE(err_of(parse_ply(b + "x", "t.ply")).find("1 bytes after the last element"), std::string::npos);
  std::string nan = binary_ply(false);
  const std::size_t body = nan.find("end_header\n") + 11;
  put<double>(nan, 0, false);
  std::memset(nan.data() + body, 0xff, 8);
  EXPECT_NE(err_of(parse_ply(nan.substr(0, nan.size() - 8), "n.ply")).find("byte " + std::to_string(body) + ": value is not finite"), std::string::npos);
}

TEST(MeshIo, OffReadsAndRefuses) {
  const Result<PointSet> r = parse_off("OFF\n# c\n4 1 0\n0 0 0\n1 0 0\n1 1 0\n0 1 0\n4 0 1 2 3 255 0 0\n", "s.off");
  ASSERT_TRUE(r.ok()) << err_of(r);
  EXPECT_EQ(r.value().triangles.size(), 2u);
  EXPECT_NE(err_of(parse_off("OFF\n3 1 0\n0 0 0\n1 0 0\n1 1\n3 0 1 2\n", "s.off")).find("s.off:5: expected 3 finite numbers"), std::string::npos);
  EXPECT_NE(err_of(parse_off("OFF\n3 1 0\n0 0 0\n1 0 0\n1 1 0\n3 0 1 3\n", "s.off")).find("s.off:6: vertex index 3"), std::string::npos);
  EXPECT_NE(err_of(parse_off("OFF\n900000000 1 0\n0 0 0\n", "s.off")).find("exceed"), std::string::npos);
  EXPECT_NE(err_of(parse_off("OFF\n3 1 0\n0 0 0\n1 0 0\n1 1 0\n5 0 1 2\n", "s.off")).find("promises 5"), std::string::npos);
}

TEST(MeshIo, ObjPolygonsFanCornersAndRelativeIndices) {
  const char* quad = "# q\nv 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0 1\nvt 0 0\nvn 0 0 1\ng a\nusemtl m\n"
                     "f 1/1/1 2/1/1 3/1/1 4/1/1\nf -4//1 -2//1 \\\n -1//1\nl 1 2\n";
  const Result<PointSet> r = parse_obj_mesh(quad, "q.obj");
  ASSERT_TRUE(r.ok()) << err_of(r);
  ASSERT_EQ(r.value().positions.size(), 4u);
  ASSERT_EQ(r.value().triangles.size(), 3u);
  EXPECT_EQ(r.value().triangles[0], (std::array<std::uint32_t, 3>{0, 1, 2})); // the quad's fan
  EXPECT_EQ(r.value().triangles[1], (std::array<std::uint32_t, 3>{0, 2, 3}));
  EXPECT_EQ(r.value().triangles[2], (std::array<std::uint32_t, 3>{0, 2, 3})); // -4 -2 -1 after four vertices, continued
  EXPECT_TRUE(obj_is_polygon_mesh(quad));
  EXPECT_FALSE(obj_is_polygon_mesh("v 0 0 0\ncstype bezier\nf 1 1 1\n"));
  EXPECT_FALSE(obj_is_polygon_mesh("v 0 0 0\n"));
  // A face may name a vertex listed after it.
  EXPECT_TRUE(parse_obj_mesh("v 0 0 0\nv 1 0 0\nf 1 2 3\nv 0 1 0\n", "late.obj").ok());
  EXPECT_NE(err_of(parse_obj_mesh("v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 4\n", "a.obj")).find("a.obj:4: vertex index 3 outside 0..2"), std::string::npos);
  EXPECT_NE(err_of(parse_obj_mesh("v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 0\n", "b.obj")).find("b.obj:4: '0' is not a vertex reference"), std::string::npos);
  EXPECT_NE(err_of(parse_obj_mesh("v 0 0\n", "c.obj")).find("c.obj:1: expected 'v x y z [w]'"), std::string::npos);
  EXPECT_NE(err_of(parse_obj_mesh("v 0 0 0\nf 1 1\n", "d.obj")).find("d.obj:2: a face needs at least 3 vertices"), std::string::npos);
  EXPECT_NE(err_of(parse_obj_mesh("v 0 0 0\ncstype bezier\n", "e.obj")).find("e.obj:2: free-form"), std::string::npos);
  EXPECT_NE(err_of(parse_obj_mesh("# nothing\n", "f.obj")).find("no vertices"), std::string::npos);
}

TEST(MeshIo, XyzWithAndWithoutNormals) {
  const Result<PointSet> a = parse_xyz("0 0 0\n1 2 3\n\n# c\n4 5 6\n", "a.xyz");
  ASSERT_TRUE(a.ok()) << err_of(a);
  EXPECT_EQ(a.value().positions.size(), 3u);
  EXPECT_TRUE(a.value().normals.empty());
  const Result<PointSet> b = parse_xyz("0 0 0 0 0 1\n1 2 3 0 1 0\n", "b.xyz");
  ASSERT_TRUE(b.ok()) << err_of(b);
  EXPECT_EQ(b.value().normals[1], glm::dvec3(0, 1, 0));
  EXPECT_NE(err_of(parse_xyz("0 0 0\n1 2 3 4 5 6\n", "c.xyz")).find("c.xyz:2: expected 3 numbers"), std::string::npos);
  EXPECT_NE(err_of(parse_xyz("0 0 nan\n", "d.xyz")).find("d.xyz:1: 'nan' is not a finite number"), std::string::npos);
  EXPECT_NE(err_of(parse_xyz("\n", "e.xyz")).find("no points"), std::string::npos);
}

std::string binary_stl() {
  std::string s(80, ' ');
  put<std::uint32_t>(s, 2, false);
  const float tri[2][9] = {{0, 0, 0, 1, 0, 0, 1, 1, 0}, {0, 0, 0, 1, 1, 0, 0, 1, 0}};
  for (const auto& t : tri) {
    for (int i = 0; i < 3; ++i) put<float>(s, 0, false);
    for (float f : t) put<float>(s, f, false);
    put<std::uint16_t>(s, 0, false);
  }
  return s;
}

TEST(MeshIo, StlBinaryAndAsciiWeldVertices) {
  const Result<PointSet> b = parse_stl(binary_stl(), "b.stl");
  ASSERT_TRUE(b.ok()) << err_of(b);
  EXPECT_EQ(b.value().positions.size(), 4u);
  EXPECT_EQ(b.value().triangles.size(), 2u);
  const std::string facet1 = "facet normal 0 0 1\nouter loop\nvertex 0 0 0\nvertex 1 0 0\nvertex 1 1 0\nendloop\nendfacet\n";
  const std::string facet2 = "facet normal 0 0 1\nouter loop\nvertex 0 0 0\nvertex 1 1 0\nvertex 0 1 0\nendloop\nendfacet\n";
  const Result<PointSet> a = parse_stl("solid x\n" + facet1 + facet2 + "endsolid x\n", "a.stl");
  ASSERT_TRUE(a.ok()) << err_of(a);
  EXPECT_EQ(a.value().positions.size(), 4u);
  EXPECT_EQ(a.value().triangles, b.value().triangles);
  EXPECT_NE(err_of(parse_stl("solid x\n" + facet1, "a.stl")).find("a.stl:8: file ends without endsolid"), std::string::npos);
  EXPECT_NE(err_of(parse_stl("solid x\nfacet normal 0 0 1\nouter loop\nvertex 0 0\n", "a.stl")).find("a.stl:4: expected 'vertex x y z'"), std::string::npos);
  const std::string bin = binary_stl();
  EXPECT_NE(err_of(parse_stl(bin.substr(0, bin.size() - 1), "t.stl")).find("not 84 + 50"), std::string::npos);
}

} // namespace
} // namespace dp

namespace dp {
namespace {

// A LAS file: header of the version's size, no VLRs, points (X Y Z ints, rest zero).
std::string las_file(int minor, int format, std::uint16_t record, const std::vector<std::array<std::int32_t, 3>>& pts,
                     bool wide_count = false) {
  const std::uint16_t header = minor >= 4 ? 375 : (minor == 3 ? 235 : 227);
  std::string s(header, '\0');
  std::memcpy(s.data(), "LASF", 4);
  s[24] = 1;
  s[25] = static_cast<char>(minor);
  auto at = [&](std::size_t off, auto v) { std::string b; put(b, v, false); std::memcpy(s.data() + off, b.data(), b.size()); };
  at(94, header);
  at(96, std::uint32_t(header));
  s[104] = static_cast<char>(format);
  at(105, record);
  at(107, std::uint32_t(wide_count ? 0 : pts.size()));
  if (wide_count) at(247, std::uint64_t(pts.size()));
  for (int k = 0; k < 3; ++k) { at(131 + 8 * k, 0.01); at(155 + 8 * k, 100.0 * (k + 1)); }
  for (const auto& p : pts) {
    std::string r(record, '\0');
    for (int k = 0; k < 3; ++k) { std::string b; put(b, p[static_cast<std::size_t>(k)], false); std::memcpy(r.data() + 4 * k, b.data(), 4); }
    s += r;
  }
  return s;
}

TEST(MeshIo, LasFormatsAndVersions) {
  const Result<PointSet> a = parse_las(las_file(2, 1, 28, {{{0, 0, 0}}, {{150, -50, 7}}}), "a.las");
  ASSERT_TRUE(a.ok()) << err_of(a);
  ASSERT_EQ(a.value().positions.size(), 2u);
  EXPECT_NEAR(a.value().positions[1].x, 101.5, 1e-12);
  EXPECT_NEAR(a.value().positions[1].y, 199.5, 1e-12);
  EXPECT_NEAR(a.value().positions[1].z, 300.07, 1e-12);
  const Result<PointSet> b = parse_las(las_file(4, 6, 30, {{{1, 2, 3}}}, true), "b.las");
  ASSERT_TRUE(b.ok()) << err_of(b);
  EXPECT_EQ(b.value().positions.size(), 1u);
  EXPECT_NE(err_of(parse_las(las_file(2, 1 | 0x80, 28, {{{0, 0, 0}}}), "c.laz")).find("c.laz: byte 104: LAZ"), std::string::npos);
  EXPECT_NE(err_of(parse_las(las_file(5, 1, 28, {{{0, 0, 0}}}), "d.las")).find("LAS version 1.5"), std::string::npos);
  EXPECT_NE(err_of(parse_las(las_file(2, 1, 20, {{{0, 0, 0}}}), "e.las")).find("record length 20 below format 1's 28"), std::string::npos);
  const std::string t = las_file(2, 0, 20, {{{0, 0, 0}}, {{1, 1, 1}}});
  EXPECT_NE(err_of(parse_las(t.substr(0, t.size() - 1), "t.las")).find("2 points promised, the file holds 1"), std::string::npos);
  EXPECT_NE(err_of(parse_las("LASX", "x.las")).find("bad_magic"), std::string::npos);
}

} // namespace
} // namespace dp
