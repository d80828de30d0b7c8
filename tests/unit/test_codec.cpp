// Chunk codecs: dpq meets its error bounds in every order, baselines meet the
// same bounds, and every decoder refuses damaged payloads with a named error.
#include <dp/codec.hpp>
#include <dp/codec_dpq.hpp>
#include <dp/compare.hpp>
#include <dp/geometry.hpp>
#include <dp/model_io.hpp>
#include <dp/sampling.hpp>
#include <dp/store_builder.hpp>
#include <dp/warp.hpp>

#include <zstd.h>

#include <gtest/gtest.h>

#include <glm/geometric.hpp>

#include <cstring>

namespace dp {
namespace {

struct Chunk {
  StoreHeader header;
  std::vector<DifferentialPoint> dps; // one patch
};

Chunk sample_chunk(const Model& model, int grid, Codec codec, int patch = 5) {
  SamplingParams params;
  params.grid = grid;
  const SampledModel s = sample_model(model, params).value();
  const StoreContents contents = build_store_contents(s, model.name, codec).value();
  Chunk c;
  c.header = contents.header;
  c.dps.assign(s.dps.begin() + s.patch_first[patch], s.dps.begin() + s.patch_first[patch + 1]);
  return c;
}

double diagonal(const StoreHeader& h) { return glm::length(h.bounds_max - h.bounds_min); }

CompareStats round_trip(const Chunk& c, std::vector<std::uint8_t>& payload) {
  payload = encode_chunk_payload(c.header, c.dps).value();
  std::vector<DifferentialPoint> out(c.dps.size());
  const Status s = decode_chunk_payload(c.header, payload, out);
  EXPECT_TRUE(s.ok()) << s.error().describe();
  for (const DifferentialPoint& dp : out) {
    EXPECT_TRUE(is_finite(dp));
    EXPECT_GE(std::fabs(dp.k_u), std::fabs(dp.k_v));
    EXPECT_NEAR(glm::dot(glm::cross(dp.dir_u, dp.dir_v), dp.normal), 1.0f, 1e-5f);
  }
  CompareStats stats;
  compare_dps(c.dps, out, DpqErrorBounds{}.curvature_floor_fraction / diagonal(c.header), stats);
  return stats;
}

void expect_within_bounds(const CompareStats& st, const StoreHeader& h) {
  EXPECT_EQ(st.unmatched, 0u);
  EXPECT_LE(st.max_position_error, 1e-5 * diagonal(h));
  EXPECT_LE(st.max_frame_degrees, 0.25);
  EXPECT_LE(st.max_curvature_relative, 0.01);
  EXPECT_EQ(st.colour_mismatches, 0u);
}

TEST(Dpq, MeetsBoundsOnTeapotWarpedTeapotAndBspline) {
  const Model teapot = builtin_model("teapot").value();
  for (const Model& m : {teapot, warp_model(teapot, 3), builtin_model("geomdl_surface01").value()}) {
    const Chunk c = sample_chunk(m, 24, Codec::dpq, 0);
    std::vector<std::uint8_t> payload;
    const CompareStats st = round_trip(c, payload);
    SCOPED_TRACE(m.name);
    expect_within_bounds(st, c.header);
    EXPECT_LT(payload.size(), c.dps.size() * 8) << "dpq must be far below 62 B/DP";
  }
}

TEST(Dpq, EveryOrderDecodesWithinBounds) {
  const Chunk c = sample_chunk(builtin_model("teapot").value(), 20, Codec::dpq);
  for (DpqOrder order : {DpqOrder::input, DpqOrder::morton, DpqOrder::chain}) {
    std::vector<std::uint8_t> payload;
    ASSERT_TRUE(encode_dpq(c.dps, c.header.dpq, {order}, payload).ok());
    EXPECT_EQ(payload[1], std::uint8_t(order));
    std::vector<DifferentialPoint> out(c.dps.size());
    ASSERT_TRUE(decode_dpq(payload, c.header.dpq, c.header.epsilon, c.header.delta, out).ok());
    CompareStats st;
    compare_dps(c.dps, out, 1e-3 / diagonal(c.header), st);
    expect_within_bounds(st, c.header);
  }
}

TEST(Dpq, HalfWidthsRecomputedAndColoursFromPalette) {
  Chunk c = sample_chunk(builtin_model("sphere8").value(), 10, Codec::dpq, 0);
  for (std::size_t i = 0; i < c.dps.size(); ++i) c.dps[i].diffuse = Rgb8{std::uint8_t(i % 3 * 100), 7, 9};
  std::vector<std::uint8_t> payload = encode_chunk_payload(c.header, c.dps).value();
  std::vector<DifferentialPoint> out(c.dps.size());
  ASSERT_TRUE(decode_chunk_payload(c.header, payload, out).ok());
  CompareStats st;
  compare_dps(c.dps, out, 1e-3 / diagonal(c.header), st);
  EXPECT_EQ(st.colour_mismatches, 0u);
  for (const DifferentialPoint& dp : out) {
    EXPECT_EQ(dp.lambda_u, half_width(dp.k_u, c.header.epsilon, c.header.delta));
    EXPECT_EQ(dp.lambda_v, half_width(dp.k_v, c.header.epsilon, c.header.delta));
  }
}

TEST(Dpq, FlatAndZeroCurvatureAndEmptyChunks) {
  Chunk c = sample_chunk(builtin_model("teapot").value(), 6, Codec::dpq);
  for (DifferentialPoint& dp : c.dps) dp.k_u = dp.k_v = 0.0f;
  std::vector<std::uint8_t> payload = encode_chunk_payload(c.header, c.dps).value();
  std::vector<DifferentialPoint> out(c.dps.size());
  ASSERT_TRUE(decode_chunk_payload(c.header, payload, out).ok());
  for (const DifferentialPoint& dp : out) EXPECT_EQ(dp.k_u, 0.0f);
  const std::vector<std::uint8_t> empty = encode_chunk_payload(c.header, {}).value();
  EXPECT_TRUE(decode_chunk_payload(c.header, empty, {}).ok());
}

TEST(Dpq, RefusesNonFiniteInputAndBadParams) {
  Chunk c = sample_chunk(builtin_model("teapot").value(), 4, Codec::dpq);
  std::vector<std::uint8_t> out;
  c.dps[3].k_u = std::numeric_limits<float>::quiet_NaN();
  EXPECT_EQ(encode_dpq(c.dps, c.header.dpq, {}, out).error().code, ErrorCode::non_finite);
  EXPECT_EQ(encode_dpq(c.dps, DpqParams{}, {}, out).error().code, ErrorCode::out_of_range);
}

TEST(Baselines, DracoAndMeshoptMeetTheSameBounds) {
  const Model teapot = builtin_model("teapot").value();
  for (Codec codec : {Codec::draco, Codec::meshopt}) {
    const Chunk c = sample_chunk(teapot, 20, codec);
    std::vector<std::uint8_t> payload;
    SCOPED_TRACE(codec_name(codec));
    expect_within_bounds(round_trip(c, payload), c.header);
  }
}

// Every decoder, on every truncation and on flipped bytes: a named error or,
// for a flip the format cannot detect, DPs that are still finite and valid.
TEST(Decoders, TruncatedAndFlippedPayloadsAreRefusedOrValid) {
  const Model teapot = builtin_model("teapot").value();
  for (Codec codec : {Codec::dpq, Codec::meshopt, Codec::draco, Codec::raw}) {
    const Chunk c = sample_chunk(teapot, 6, codec);
    const std::vector<std::uint8_t> payload = encode_chunk_payload(c.header, c.dps).value();
    std::vector<DifferentialPoint> out(c.dps.size());
    SCOPED_TRACE(codec_name(codec));
    for (std::size_t len = 0; len < payload.size(); ++len) {
      const Status s = decode_chunk_payload(c.header, std::span(payload.data(), len), out);
      ASSERT_FALSE(s.ok()) << "length " << len;
      EXPECT_FALSE(s.error().message.empty());
    }
    for (std::size_t i = 0; i < payload.size(); ++i) {
      std::vector<std::uint8_t> bad = payload;
      bad[i] ^= std::uint8_t(1u << (i % 8));
      if (decode_chunk_payload(c.header, bad, out).ok()) {
        for (const DifferentialPoint& dp : out) ASSERT_TRUE(is_finite(dp)) << "flip at " << i;
      }
    }
    // A wrong DP count is refused, never padded or cut.
    std::vector<DifferentialPoint> more(c.dps.size() + 1), fewer(c.dps.size() - 1);
    EXPECT_FALSE(decode_chunk_payload(c.header, payload, more).ok());
    EXPECT_FALSE(decode_chunk_payload(c.header, payload, fewer).ok());
  }
}

TEST(Decoders, DpqNamedErrors) {
  const Chunk c = sample_chunk(builtin_model("teapot").value(), 6, Codec::dpq);
  std::vector<std::uint8_t> payload = encode_chunk_payload(c.header, c.dps).value();
  std::vector<DifferentialPoint> out(c.dps.size());
  const auto code_of = [&](std::vector<std::uint8_t> p) {
    return decode_chunk_payload(c.header, p, out).error().code;
  };
  std::vector<std::uint8_t> p = payload;
  p[0] = 9;
  EXPECT_EQ(code_of(p), ErrorCode::unsupported_version);
  p = payload, p[0] = 1;
  EXPECT_EQ(code_of(p), ErrorCode::unsupported_version) << "format 1 payloads are not read as format 2";
  p = payload, p[3] = 0x80;
  EXPECT_EQ(code_of(p), ErrorCode::corrupt) << "unknown predictor bits";
  p = payload, p.push_back(0);
  EXPECT_EQ(code_of(p), ErrorCode::corrupt) << "trailing bytes";
  p = payload, p.resize(p.size() - 3);
  EXPECT_NE(code_of(p), ErrorCode::ok);
  const float nan = std::numeric_limits<float>::quiet_NaN();
  p = payload, std::memcpy(p.data() + 12, &nan, 4);
  EXPECT_EQ(code_of(p), ErrorCode::non_finite);
}

std::uint32_t row_stride(const std::vector<std::uint8_t>& payload) {
  std::uint32_t stride;
  std::memcpy(&stride, payload.data() + 8, 4);
  return stride;
}

// A dense grid is coded row after row, each DP predicted from the row above
// as well: well under a byte per DP on the B-spline surface.
TEST(Dpq, DenseGridIsCodedInRows) {
  const Chunk c = sample_chunk(builtin_model("geomdl_surface01").value(), 100, Codec::dpq, 0);
  std::vector<std::uint8_t> payload;
  const CompareStats st = round_trip(c, payload);
  expect_within_bounds(st, c.header);
  EXPECT_EQ(payload[1], std::uint8_t(DpqOrder::input));
  EXPECT_EQ(row_stride(payload), 100u);
  EXPECT_NE(payload[3], 0) << "a predictor using the row above";
  EXPECT_LT(payload.size(), c.dps.size()) << "dense grid at " << double(payload.size()) / double(c.dps.size())
                                          << " B/DP";
}

TEST(Decoders, DpqRefusesBadRowStride) {
  const Chunk c = sample_chunk(builtin_model("teapot").value(), 12, Codec::dpq);
  const std::vector<std::uint8_t> payload = encode_chunk_payload(c.header, c.dps).value();
  ASSERT_EQ(row_stride(payload), 12u);
  std::vector<DifferentialPoint> out(c.dps.size());
  const auto with_stride = [&](std::uint32_t stride, std::uint8_t predictor) {
    std::vector<std::uint8_t> p = payload;
    std::memcpy(p.data() + 8, &stride, 4);
    p[3] = predictor;
    return decode_chunk_payload(c.header, p, out);
  };
  for (std::uint32_t stride : {1u, std::uint32_t(c.dps.size()), std::uint32_t(c.dps.size() + 1), 0xFFFFFFFFu}) {
    const Status s = with_stride(stride, payload[3]);
    ASSERT_FALSE(s.ok()) << "stride " << stride;
    EXPECT_EQ(s.error().code, ErrorCode::corrupt);
    EXPECT_NE(s.error().message.find("stride"), std::string::npos) << s.error().describe();
  }
  EXPECT_EQ(with_stride(0, 1).error().code, ErrorCode::corrupt) << "a predictor without rows";
  // A well-formed but wrong stride decodes other DPs or fails, never to garbage.
  for (std::uint32_t stride : {2u, 11u, 13u, 70u}) {
    if (!with_stride(stride, payload[3]).ok()) continue;
    for (const DifferentialPoint& dp : out) ASSERT_TRUE(is_finite(dp)) << "stride " << stride;
  }
}

TEST(Decoders, ZstdFrameClaimingHugeSizeIsRefusedBeforeAllocating) {
  const Chunk c = sample_chunk(builtin_model("teapot").value(), 6, Codec::meshopt);
  std::vector<std::uint8_t> payload = encode_chunk_payload(c.header, c.dps).value();
  // Replace the frame with one whose header claims 1 TiB of content.
  std::vector<std::uint8_t> huge(payload.begin(), payload.begin() + 28);
  const std::uint8_t frame[] = {0x28, 0xB5, 0x2F, 0xFD, // magic
                                0xE0,                   // FCS 8 bytes, single segment
                                0, 0, 0, 0, 0, 1, 0, 0}; // 2^40
  huge.insert(huge.end(), std::begin(frame), std::end(frame));
  std::vector<DifferentialPoint> out(c.dps.size());
  const Status s = decode_chunk_payload(c.header, huge, out);
  ASSERT_FALSE(s.ok());
  EXPECT_EQ(s.error().code, ErrorCode::out_of_range) << s.error().describe();
  EXPECT_NE(s.error().message.find("claims"), std::string::npos);
}

TEST(Store, DpqStoreRoundTripAndHeaderParams) {
  SamplingParams params;
  params.grid = 8;
  const SampledModel s = sample_model(builtin_model("teapot").value(), params).value();
  const StoreContents contents = build_store_contents(s, "teapot", Codec::dpq).value();
  const std::vector<std::uint8_t> bytes = serialize_store(contents).value();
  const StoreView view = StoreView::parse(bytes, "mem").value();
  EXPECT_EQ(view.header().version_minor, k_store_version_minor);
  EXPECT_EQ(view.header().codec, Codec::dpq);
  EXPECT_EQ(view.header().dpq, contents.header.dpq);
  std::vector<DifferentialPoint> dps;
  for (std::size_t i = 0; i < view.chunks().size(); ++i) EXPECT_TRUE(dp::decode_chunk(view, i, dps).ok());
  // dpq parameters on a raw store are refused when writing.
  StoreContents raw = build_store_contents(s, "teapot", Codec::raw).value();
  raw.header.dpq = contents.header.dpq;
  EXPECT_FALSE(serialize_store(raw).ok());
}

} // namespace
} // namespace dp
