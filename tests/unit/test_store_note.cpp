// The store's optional note section (store_note.hpp): written after the last
// payload, read back exactly, and every damage to it refused with a named error.
#include "../lib/error_code.hpp"
#include <dp/model_io.hpp>
#include <dp/sampling.hpp>
#include <dp/store.hpp>
#include <dp/store_builder.hpp>
#include <dp/store_note.hpp>

#include <gtest/gtest.h>

#include <string>

namespace dp {
namespace {

StoreContents sphere_contents() {
  SamplingParams params;
  params.grid = 3;
  const SampledModel s = sample_model(builtin_model("sphere8").value(), params).value();
  return build_store_contents(s, "sphere8", Codec::raw).value();
}

TEST(StoreNote, RoundTripsAfterThePayloads) {
  StoreContents contents = sphere_contents();
  const std::vector<std::uint8_t> plain = serialize_store(contents).value();
  EXPECT_TRUE(StoreView::parse(plain, "mem").value().note().empty());
  contents.note = R"({"estimator":{"radius":0.25}})";
  const std::vector<std::uint8_t> noted = serialize_store(contents).value();
  ASSERT_EQ(noted.size(), plain.size() + contents.note.size() + k_store_note_overhead);
  EXPECT_TRUE(std::equal(plain.begin(), plain.end(), noted.begin())) << "header, table and payloads unchanged";
  const Result<StoreView> view = StoreView::parse(noted, "mem");
  ASSERT_TRUE(view.ok()) << view.error().describe();
  EXPECT_EQ(view.value().note(), contents.note);
}

TEST(StoreNote, DamageIsRefused) {
  StoreContents contents = sphere_contents();
  const std::size_t plain = serialize_store(contents).value().size();
  contents.note = "settings";
  const std::vector<std::uint8_t> noted = serialize_store(contents).value();
  auto code = [](const std::vector<std::uint8_t>& b) { return test::error_code(StoreView::parse(b, "mem")); };
  std::vector<std::uint8_t> b = noted;
  b[plain + 16] ^= 1;
  EXPECT_EQ(code(b), ErrorCode::checksum_mismatch) << "a flipped text bit";
  b = noted;
  b[plain] = 'X';
  EXPECT_EQ(code(b), ErrorCode::corrupt) << "not a note section";
  b = noted;
  b[plain + 8] = 2;
  EXPECT_EQ(code(b), ErrorCode::unsupported_version);
  b = noted;
  b.pop_back();
  EXPECT_EQ(code(b), ErrorCode::truncated);
  b = noted;
  b.push_back(0);
  EXPECT_EQ(code(b), ErrorCode::corrupt) << "a byte after the section";
  b = noted;
  b[plain + 12] = 0, b[plain + 13] = 0, b[plain + 14] = 1; // length 65536
  EXPECT_EQ(code(b), ErrorCode::out_of_range);
  contents.note.assign(k_store_note_max_bytes + 1, 'x');
  EXPECT_EQ(serialize_store(contents).error().code, ErrorCode::invalid_argument);
}

} // namespace
} // namespace dp
