// Model parsers: valid inputs parse to the right surfaces; every malformed
// input gets one clear error naming the source and the line.
#include "analytic_surfaces.hpp"

#include "../lib/error_code.hpp"
#include <dp/geometry.hpp>
#include <dp/model_io.hpp>

#include <glm/geometric.hpp>

#include <fstream>
#include <sstream>
#include <string>

namespace dp {
namespace {

std::string read_file(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

std::string bilinear_bpt() {
  return "1\n1 1\n0 0 0\n0 1 0\n1 0 0\n1 1 1\n";
}

// Expects failure with the given code whose message names "src:LINE:" and contains `what`.
void expect_error(const Result<Model>& r, ErrorCode code, int line, const std::string& what) {
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.error().code, code) << r.error().describe();
  EXPECT_NE(r.error().message.find("src:" + std::to_string(line) + ":"), std::string::npos) << r.error().message;
  EXPECT_NE(r.error().message.find(what), std::string::npos) << r.error().message;
  EXPECT_EQ(r.error().message.find('\n'), std::string::npos) << "one line";
}

TEST(Bpt, ShippedFilesParseLikeTheBuiltIns) {
  for (const auto& [file, name] : {std::pair{"teapot.bpt", "teapot"}, {"sphere8_generated.bpt", "sphere8"},
                                   {"geomdl_surface01.bpt", "geomdl_surface01"}}) {
    const std::string path = std::string(DP_TEST_DATA_DIR) + "/" + file;
    Result<Model> from_file = load_model(path);
    ASSERT_TRUE(from_file.ok()) << from_file.error().describe();
    const Model builtin = builtin_model(name).value();
    ASSERT_EQ(from_file.value().patches.size(), builtin.patches.size());
    for (std::size_t p = 0; p < builtin.patches.size(); ++p)
      EXPECT_EQ(from_file.value().patches[p].control, builtin.patches[p].control);
  }
}

TEST(Bpt, ParsesAndEvaluates) {
  Result<Model> r = parse_bpt(bilinear_bpt(), "src");
  ASSERT_TRUE(r.ok()) << r.error().describe();
  ASSERT_EQ(r.value().patches.size(), 1u);
  // P[i][j], i along u: P[1][0] = (1,0,0) is at u=1, v=0.
  EXPECT_EQ(evaluate(r.value().patches[0], 1.0, 0.0).p, glm::dvec3(1, 0, 0));
  EXPECT_EQ(evaluate(r.value().patches[0], 0.0, 1.0).p, glm::dvec3(0, 1, 0));
  EXPECT_EQ(evaluate(r.value().patches[0], 1.0, 1.0).p, glm::dvec3(1, 1, 1));
}

TEST(Bpt, MalformedInputsGiveClearErrors) {
  expect_error(parse_bpt("", "src"), ErrorCode::parse, 1, "empty");
  expect_error(parse_bpt("x\n", "src"), ErrorCode::parse, 1, "number of patches");
  expect_error(parse_bpt("0\n", "src"), ErrorCode::parse, 1, "patch count");
  expect_error(parse_bpt("2\n1 1\n0 0 0\n0 1 0\n1 0 0\n1 1 1\n", "src"), ErrorCode::parse, 6, "expected 2 patches");
  expect_error(parse_bpt("1\n1\n0 0 0\n", "src"), ErrorCode::parse, 2, "degrees");
  expect_error(parse_bpt("1\n0 1\n", "src"), ErrorCode::parse, 2, "degrees must be");
  // Missing control points: truncated file.
  expect_error(parse_bpt("1\n1 1\n0 0 0\n0 1 0\n", "src"), ErrorCode::parse, 4, "needs 4 control points, found 2");
  // Too few points in a patch: the next patch header is caught as a bad point line.
  expect_error(parse_bpt("2\n1 1\n0 0 0\n0 1 0\n1 0 0\n1 1\n0 0 0\n0 1 0\n1 0 0\n1 1 1\n", "src"), ErrorCode::parse,
               6, "control point 3");
  expect_error(parse_bpt("1\n1 1\n0 0 0\n0 1\n1 0 0\n1 1 1\n", "src"), ErrorCode::parse, 4, "expected 3 numbers");
  expect_error(parse_bpt("1\n1 1\n0 0 0\n0 1 0\n1 zero 0\n1 1 1\n", "src"), ErrorCode::parse, 5, "'zero' is not a number");
  expect_error(parse_bpt("1\n1 1\n0 0 0\n0 nan 0\n1 0 0\n1 1 1\n", "src"), ErrorCode::non_finite, 4, "not a finite");
  expect_error(parse_bpt("1\n1 1\n0 0 0\n0 1 0\n1 0 inf\n1 1 1\n", "src"), ErrorCode::non_finite, 5, "not a finite");
  expect_error(parse_bpt("1\n1 1\n0 0 0\n0 1 0\n1 0 1e999\n1 1 1\n", "src"), ErrorCode::non_finite, 5, "not a finite");
  expect_error(parse_bpt(bilinear_bpt() + "garbage\n", "src"), ErrorCode::parse, 7, "unexpected content");
  expect_error(parse_bpt(std::string("1\n1 1\n0 0 0\n\x01\x02\xff 0 0\n"), "src"), ErrorCode::parse, 4, "not a number");
}

TEST(Bpt, TruncatedTeapotNeverParsesPartially) {
  const std::string text = read_file(std::string(DP_TEST_DATA_DIR) + "/teapot.bpt");
  for (std::size_t cut = 0; cut < text.size(); cut += 97) {
    if (text.find_first_not_of(" \t\r\n", cut) == std::string::npos) break; // only whitespace cut off
    Result<Model> r = parse_bpt(std::string_view(text).substr(0, cut), "src");
    // Cutting inside a number can leave a valid shorter number, but the file
    // then lacks control points: only the whole file parses.
    EXPECT_EQ(test::error_code(r), ErrorCode::parse) << "cut at " << cut << ": " << test::error_message(r);
  }
}

constexpr const char* k_obj_bezier = R"(# a bicubic Bezier patch, u fastest
v 0 0 0
v 1 0 0
v 2 0 0
v 3 0 0
v 0 1 0
v 1 1 1
v 2 1 1
v 3 1 0
v 0 2 0
v 1 2 1
v 2 2 1
v 3 2 0
v 0 3 0
v 1 3 0
v 2 3 0
v 3 3 0
cstype bezier
deg 3 3
surf 0 1 0 1 1 2 3 4 5 6 7 8 9 10 \
  11 12 13 14 15 16
parm u 0 1
parm v 0 1
end
)";

TEST(Obj, BezierSurfaceWithUFastestOrder) {
  Result<Model> r = parse_obj(k_obj_bezier, "src");
  ASSERT_TRUE(r.ok()) << r.error().describe();
  ASSERT_EQ(r.value().patches.size(), 1u);
  const Patch& p = r.value().patches[0];
  EXPECT_EQ(evaluate(p, 1.0, 0.0).p, glm::dvec3(3, 0, 0)); // vertex 4: u = 1, v = 0
  EXPECT_EQ(evaluate(p, 0.0, 1.0).p, glm::dvec3(0, 3, 0)); // vertex 13
  EXPECT_GT(evaluate(p, 0.5, 0.5).p.z, 0.3);
}

// A rational B-spline sphere written as OBJ, compared with the same surface built directly.
TEST(Obj, RationalBsplineSphere) {
  const Patch ref = test::sphere(1.5);
  std::ostringstream obj;
  obj.precision(17);
  for (int j = 0; j < ref.count_v; ++j)
    for (int i = 0; i < ref.count_u; ++i) {
      const glm::dvec4& c = ref.control[std::size_t(i * ref.count_v + j)];
      obj << "v " << c.x / c.w << " " << c.y / c.w << " " << c.z / c.w << " " << c.w << "\n";
    }
  obj << "cstype rat bspline\ndeg 2 2\nsurf 0 1 0 1";
  for (int k = 1; k <= ref.count_u * ref.count_v; ++k) obj << " " << k << "/" << k;
  obj << "\nparm u";
  for (double k : ref.knots_u) obj << " " << k;
  obj << "\nparm v";
  for (double k : ref.knots_v) obj << " " << k;
  obj << "\nend\n";
  Result<Model> r = parse_obj(obj.str(), "src");
  ASSERT_TRUE(r.ok()) << r.error().describe();
  const Patch& p = r.value().patches[0];
  for (double u : {0.1, 0.4, 0.9})
    for (double v : {0.2, 0.5, 0.8}) {
      EXPECT_LT(glm::length(evaluate(p, u, v).p - evaluate(ref, u, v).p), 1e-12);
      EXPECT_NEAR(surface_frame(p, u, v).value().k_u, -1 / 1.5, 1e-9);
    }
}

TEST(Obj, MalformedInputsGiveClearErrors) {
  const std::string v4 = "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 1 1 0\n";
  const std::string head = v4 + "cstype bezier\ndeg 1 1\n";
  expect_error(parse_obj("", "src"), ErrorCode::parse, 1, "no free-form surfaces");
  expect_error(parse_obj("v 0 0\n", "src"), ErrorCode::parse, 1, "3 or 4 numbers");
  expect_error(parse_obj("v 0 nan 0\n", "src"), ErrorCode::non_finite, 1, "not a finite");
  expect_error(parse_obj("v 0 0 0 -1\n", "src"), ErrorCode::parse, 1, "weight must be positive");
  expect_error(parse_obj("cstype taylor\n", "src"), ErrorCode::parse, 1, "unsupported cstype");
  expect_error(parse_obj(v4 + "deg 1 1\nsurf 0 1 0 1 1 2 3 4\nparm u 0 1\nparm v 0 1\nend\n", "src"),
               ErrorCode::parse, 6, "without a preceding cstype");
  expect_error(parse_obj(head + "surf 0 1 0 1 1 2 3\nparm u 0 1\nparm v 0 1\nend\n", "src"), ErrorCode::parse, 7,
               "lists 3 control vertices");
  expect_error(parse_obj(head + "surf 0 1 0 1 1 2 3 9\nparm u 0 1\nparm v 0 1\nend\n", "src"), ErrorCode::parse, 7,
               "out of range");
  expect_error(parse_obj(head + "surf 0 1 0 1 1 2 3 x\nparm u 0 1\nparm v 0 1\nend\n", "src"), ErrorCode::parse, 7,
               "not a vertex index");
  expect_error(parse_obj(head + "surf 0 1 0 1 1 2 3 4\nparm u 0 1\nend\n", "src"), ErrorCode::parse, 9,
               "parm v");
  expect_error(parse_obj(head + "surf 0 1 0 1 1 2 3 4\nparm u 0 1\nparm v 0 1\n", "src"), ErrorCode::parse, 9,
               "end of file inside the surf started on line 7");
  expect_error(parse_obj(head + "surf 0 2 0 1 1 2 3 4\nparm u 0 1\nparm v 0 1\nend\n", "src"), ErrorCode::parse, 7,
               "surf range");
  expect_error(parse_obj(head + "end\n", "src"), ErrorCode::parse, 7, "'end' without a surf");
  expect_error(parse_obj(head + "parm u 0 1\n", "src"), ErrorCode::parse, 7, "outside");
  expect_error(parse_obj(head + "surf 0 1 0 1 1 2 3 4\nparm u 1 0\nparm v 0 1\nend\n", "src"), ErrorCode::parse,
               8, "must not decrease");
}

TEST(LoadModel, UnknownNamesAndMissingFiles) {
  EXPECT_EQ(load_model("no-such-model").error().code, ErrorCode::invalid_argument);
  EXPECT_EQ(load_model("/nonexistent/x.bpt").error().code, ErrorCode::io);
  EXPECT_TRUE(load_model("teapot").ok());
}

} // namespace
} // namespace dp
