// Chunk codecs: dpq meets its error bounds in every order, baselines meet the
// same bounds, and every decoder refuses damaged payloads with a named error.
#include "../lib/error_code.hpp"
#include <dp/clip_table.hpp>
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

#include <algorithm>
#include <cmath>
#include <cstdio>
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
  // These tests are about the codecs' own bytes: a 1.3 header's payloads are
  // those alone (1.4 appends the edge-clip table, tested in test_edges.cpp).
  c.header.version_minor = 3;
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

// v turned by `degrees` about the unit axis (Rodrigues), in double.
glm::vec3 turned(const glm::vec3& v, const glm::dvec3& axis, double degrees) {
  const double a = degrees * M_PI / 180.0;
  const glm::dvec3 x(v);
  return glm::vec3(x * std::cos(a) + glm::cross(axis, x) * std::sin(a) + axis * glm::dot(axis, x) * (1 - std::cos(a)));
}

// compare_dps on one perturbation of a teapot chunk (patch 5 at grid 10, 100
// DPs): `change` edits the reference copy and the other copy.
template <class Change> CompareStats compare_after(Change change, double floor = 1e-3) {
  const Chunk c = sample_chunk(builtin_model("teapot").value(), 10, Codec::raw);
  std::vector<DifferentialPoint> reference = c.dps, other = c.dps;
  change(reference, other);
  CompareStats st;
  compare_dps(reference, other, floor, st);
  return st;
}

// compare_dps, the check behind every codec bound here and in dpinfo --compare:
// each known perturbation is reported as the error put in, and only that one.
TEST(Compare, ReportsKnownPerturbations) {
  using Dps = std::vector<DifferentialPoint>;
  const CompareStats same = compare_after([](Dps&, Dps& o) { std::reverse(o.begin(), o.end()); });
  EXPECT_EQ(same.reference_dps, 100u);
  EXPECT_EQ(same.other_dps, 100u);
  EXPECT_EQ(same.unmatched, 0u) << "a reordered copy matches one to one";
  EXPECT_EQ(same.max_position_error, 0.0);
  EXPECT_EQ(same.max_frame_degrees, 0.0);
  EXPECT_EQ(same.max_curvature_relative, 0.0);
  EXPECT_EQ(same.colour_mismatches, 0u);
  // DP 3 moved 1e-4 along its normal (far below the spacing: still its own nearest).
  const CompareStats moved = compare_after([](Dps&, Dps& o) { o[3].position += 1e-4f * o[3].normal; });
  EXPECT_NEAR(moved.max_position_error, 1e-4, 1e-6); // float positions near 3: rounding 2.4e-7
  EXPECT_NEAR(moved.mean_position_error(), 1e-6, 1e-8);
  EXPECT_EQ(moved.max_frame_degrees, 0.0);
  // DP 7's frame turned 2 degrees about its normal, DP 8's 0.5 degree about an oblique axis.
  const CompareStats frame = compare_after([](Dps&, Dps& o) {
    o[7].dir_u = turned(o[7].dir_u, glm::dvec3(o[7].normal), 2.0);
    o[7].dir_v = turned(o[7].dir_v, glm::dvec3(o[7].normal), 2.0);
    const glm::dvec3 axis = glm::normalize(glm::dvec3(o[8].normal + o[8].dir_u + o[8].dir_v));
    for (glm::vec3* v : {&o[8].dir_u, &o[8].dir_v, &o[8].normal}) *v = turned(*v, axis, 0.5);
  });
  EXPECT_NEAR(frame.max_frame_degrees, 2.0, 1e-4);
  EXPECT_EQ(frame.max_position_error, 0.0);
  // k_u of DP 11 3% larger; DP 12's k_v 0 in the reference and a quarter of the floor in the copy.
  const CompareStats k = compare_after([](Dps&, Dps& o) { o[11].k_u *= 1.03f; });
  EXPECT_NEAR(k.max_curvature_relative, 0.03, 1e-6);
  const CompareStats k_floor = compare_after([](Dps& r, Dps& o) { r[12].k_v = 0.0f, o[12].k_v = 0.25e-3f; });
  EXPECT_NEAR(k_floor.max_curvature_relative, 0.25, 1e-6) << "below the floor the error is relative to the floor";
  const CompareStats colour = compare_after([](Dps&, Dps& o) { o[20].diffuse.g ^= 1, o[21].specular.b ^= 1; });
  EXPECT_EQ(colour.colour_mismatches, 2u);
  EXPECT_EQ(colour.max_position_error, 0.0);
  // DP 5 dropped; DP 6 in place of DP 5: one reference DP unmatched each time.
  const CompareStats dropped = compare_after([](Dps&, Dps& o) { o.erase(o.begin() + 5); });
  EXPECT_EQ(dropped.other_dps, 99u);
  EXPECT_EQ(dropped.unmatched, 1u);
  glm::dvec3 gap(0.0);
  const CompareStats twice = compare_after([&](Dps&, Dps& o) {
    gap = glm::dvec3(o[6].position - o[5].position);
    o[5] = o[6];
  });
  EXPECT_EQ(twice.unmatched, 1u);
  EXPECT_EQ(twice.max_position_error, 0.0) << "the copy of DP 6 is nearest DP 6";
  EXPECT_GT(glm::length(gap), 0.01);
}

TEST(Compare, FrameAngleOfAKnownRotation) {
  DifferentialPoint a, b;
  const glm::dvec3 axis = glm::normalize(glm::dvec3(1, 2, 3));
  for (double degrees : {0.01, 0.25, 10.0, 90.0, 179.0}) {
    for (glm::vec3 DifferentialPoint::*v : {&DifferentialPoint::dir_u, &DifferentialPoint::dir_v, &DifferentialPoint::normal})
      b.*v = turned(a.*v, axis, degrees);
    EXPECT_NEAR(frame_angle_radians(a, b) * 180.0 / M_PI, degrees, 1e-4) << degrees;
  }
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

// Payload format 2 (written by earlier builds, read by this one with its own
// frame rounding), and format 3 as written: committed teapot grid-30 chunks,
// fuzz seeds (codec
// byte, u16 count, payload; header as tests/fuzz/fuzz_chunk_decoder.cpp
// sets it), decodes within the bounds of the DPs it was encoded from, and
// the same payload relabelled with the other format does not decode to the same DPs.
void expect_committed_chunk_decodes(const char* name, std::uint8_t format, std::uint8_t other_format) {
  SCOPED_TRACE(name);
  std::FILE* f = std::fopen((std::string(DP_TEST_FUZZ_CHUNK_DIR "/") + name).c_str(), "rb");
  ASSERT_NE(f, nullptr);
  std::vector<std::uint8_t> seed(1 << 16);
  seed.resize(std::fread(seed.data(), 1, seed.size(), f));
  std::fclose(f);
  ASSERT_GT(seed.size(), 3u);
  ASSERT_EQ(seed[3], format);
  SamplingParams sp;
  sp.grid = 30;
  const SampledModel s = sample_model(builtin_model("teapot").value(), sp).value();
  const std::span<const DifferentialPoint> truth(s.dps.data(), s.patch_first[1]);
  ASSERT_EQ(std::size_t(seed[1] | seed[2] << 8), truth.size());
  StoreHeader h;
  h.version_minor = 3; // the committed payloads are codec bytes alone (no 1.4 clip table)
  h.codec = Codec::dpq, h.epsilon = 0.1, h.delta = 0.05;
  h.bounds_min = glm::dvec3(-2.0), h.bounds_max = glm::dvec3(2.0);
  h.dpq = dpq_params_for(4.0);
  const std::span<const std::uint8_t> payload(seed.data() + 3, seed.size() - 3);
  std::vector<DifferentialPoint> out(truth.size());
  ASSERT_TRUE(decode_chunk_payload(h, payload, out).ok());
  CompareStats st;
  compare_dps(truth, out, 1e-3 / diagonal(h), st);
  EXPECT_EQ(st.unmatched, 0u);
  EXPECT_LE(st.max_position_error, dpq_max_position_error(h.dpq) * 1.001);
  EXPECT_LE(st.max_frame_degrees, dpq_max_frame_error_degrees(h.dpq));
  EXPECT_LE(st.max_curvature_relative, k_dpq_max_curvature_relative_error);
  std::vector<std::uint8_t> relabelled(payload.begin(), payload.end());
  relabelled[0] = other_format;
  std::vector<DifferentialPoint> other(truth.size());
  if (decode_chunk_payload(h, relabelled, other).ok()) {
    EXPECT_NE(std::memcmp(out.data(), other.data(), out.size() * sizeof(DifferentialPoint)), 0)
        << "formats 2 and 3 round frames alike";
  }
}

TEST(Dpq, ReadsPayloadFormats2And3) {
  expect_committed_chunk_decodes("dpq_format2_teapot_30", k_dpq_format_exact, k_dpq_format);
  expect_committed_chunk_decodes("dpq_format3_teapot_30", k_dpq_format, k_dpq_format_exact);
}

TEST(Dpq, ReadsPayloadFormat4) {
  expect_committed_chunk_decodes("dpq_format4_teapot_30", k_dpq_format_fast, k_dpq_format);
}

// The fast profile changes only the entropy stage: the same candidate, the
// same quantization and prediction, so it decodes to the very DPs of the
// default profile (hence the same error bounds), in the same order, on a
// sparse and a dense grid (rows and predictors), a chain and a simplified set.
TEST(Dpq, FastProfileDecodesToTheDefaultProfilesDps) {
  const Model teapot = builtin_model("teapot").value();
  for (const Model& m : {teapot, warp_model(teapot, 3), builtin_model("geomdl_surface01").value()})
    for (int grid : {6, 40}) {
      SCOPED_TRACE(m.name + " grid " + std::to_string(grid));
      Chunk c = sample_chunk(m, grid, Codec::dpq, 0);
      if (grid == 40) { // every seventh DP dropped: no grid left, a chain or sampling order
        std::vector<DifferentialPoint> kept;
        for (std::size_t i = 0; i < c.dps.size(); ++i)
          if (i % 7 != 1) kept.push_back(c.dps[i]);
        c.dps = kept;
      }
      std::vector<std::uint8_t> compact, fast;
      const CompareStats st = round_trip(c, compact);
      expect_within_bounds(st, c.header);
      Chunk f = c;
      f.header.codec = Codec::dpq_fast;
      const CompareStats fst = round_trip(f, fast);
      expect_within_bounds(fst, f.header);
      ASSERT_EQ(fast[0], k_dpq_format_fast);
      ASSERT_EQ(compact[0], k_dpq_format);
      std::vector<DifferentialPoint> a(c.dps.size()), b(c.dps.size());
      ASSERT_TRUE(decode_chunk_payload(c.header, compact, a).ok());
      ASSERT_TRUE(decode_chunk_payload(f.header, fast, b).ok());
      EXPECT_EQ(std::memcmp(a.data(), b.data(), a.size() * sizeof(DifferentialPoint)), 0);
      EXPECT_EQ(st.max_position_error, fst.max_position_error);
      EXPECT_EQ(st.max_frame_degrees, fst.max_frame_degrees);
      // Either codec id reads either format: the payload says which it is.
      ASSERT_TRUE(decode_chunk_payload(c.header, fast, b).ok());
      EXPECT_EQ(std::memcmp(a.data(), b.data(), a.size() * sizeof(DifferentialPoint)), 0);
    }
}

// Format 4 keeps a payload at most k_dpq_max_dps_per_byte DPs a byte, however
// well zstd compresses it: a chunk of one DP repeated is padded, and the
// padding must be exactly that and zero.
TEST(Dpq, FastProfilePadsConstantChunks) {
  Chunk c = sample_chunk(builtin_model("teapot").value(), 6, Codec::dpq_fast);
  c.dps.assign(20000, c.dps[7]);
  const std::vector<std::uint8_t> payload = encode_chunk_payload(c.header, c.dps).value();
  EXPECT_EQ(payload.size(), (c.dps.size() - 64 + 63) / 64) << "padded to the least size a reader accepts";
  EXPECT_TRUE(check_payload_holds(Codec::dpq_fast, c.dps.size(), payload.size()).ok()) << payload.size();
  EXPECT_EQ(payload.back(), 0);
  std::vector<DifferentialPoint> out(c.dps.size());
  ASSERT_TRUE(decode_chunk_payload(c.header, payload, out).ok());
  for (const DifferentialPoint& dp : out)
    ASSERT_LE(glm::length(glm::dvec3(dp.position) - glm::dvec3(c.dps[0].position)), dpq_max_position_error(c.header.dpq));
  std::vector<std::uint8_t> p = payload;
  p.back() = 1;
  EXPECT_EQ(test::error_code(decode_chunk_payload(c.header, p, out)), ErrorCode::corrupt) << "non-zero padding";
  p = payload, p.pop_back();
  EXPECT_EQ(test::error_code(decode_chunk_payload(c.header, p, out)), ErrorCode::corrupt) << "short padding";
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
  // lambda = min(delta, sqrt(2 eps - eps^2) / |k|) (docs/dp-method.md, section 4), in double here.
  const double eps = c.header.epsilon, delta = c.header.delta, a = std::sqrt(2 * eps - eps * eps);
  const auto expected = [&](float k) { return std::min(delta, a / std::fabs(double(k))); };
  std::size_t clipped = 0;
  for (const DifferentialPoint& dp : out) {
    EXPECT_NEAR(dp.lambda_u, expected(dp.k_u), 1e-6 * delta);
    EXPECT_NEAR(dp.lambda_v, expected(dp.k_v), 1e-6 * delta);
    clipped += dp.lambda_u < delta;
  }
  // sphere8 (|k| about 1) at grid 10: a / |k| = 0.436 < delta = 0.460, so every width is
  // a / |k| (measured: 100 of 100); the delta branch is checked in FlatAndZeroCurvatureAndEmptyChunks.
  EXPECT_EQ(clipped, out.size()) << "eps " << eps << " delta " << delta;
}

TEST(Dpq, FlatAndZeroCurvatureAndEmptyChunks) {
  Chunk c = sample_chunk(builtin_model("teapot").value(), 6, Codec::dpq);
  for (DifferentialPoint& dp : c.dps) dp.k_u = dp.k_v = 0.0f;
  std::vector<std::uint8_t> payload = encode_chunk_payload(c.header, c.dps).value();
  std::vector<DifferentialPoint> out(c.dps.size());
  ASSERT_TRUE(decode_chunk_payload(c.header, payload, out).ok());
  for (const DifferentialPoint& dp : out) {
    EXPECT_EQ(dp.k_u, 0.0f);
    EXPECT_EQ(dp.k_v, 0.0f);
    EXPECT_EQ(dp.lambda_u, float(c.header.delta)) << "flat: the half-width is delta";
  }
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

// How many one-bit flips of the 6 x 6 chunk each decoder takes (the payload
// formats detect the rest; the store's chunk checksum catches them all).
// Measured, of every flip: dpq 49 of 281 (48 while format 3 was the only one read: the flip
// of the format byte's low bit reads the payload as format 2), meshopt 397 of 504, draco 1183 of
// 1314, raw 2232 of 2232 (raw has no redundancy). Asserted: the finite-DP check
// ran on decoded flips (at least 40 each), and no decoder takes more flips than
// measured (one that stopped detecting damage fails).
void expect_flips_decoded(Codec codec, std::size_t decoded, std::size_t flips) {
  struct Measured {
    Codec codec;
    std::size_t decoded, flips;
  };
  for (const Measured& m : {Measured{Codec::dpq, 49, 281}, Measured{Codec::dpq_fast, 173, 365},
                            Measured{Codec::meshopt, 397, 504},
                            Measured{Codec::draco, 1183, 1314}, Measured{Codec::raw, 2232, 2232}}) {
    if (m.codec != codec) continue;
    EXPECT_EQ(flips, m.flips) << "payload size changed: re-measure";
    EXPECT_LE(decoded, m.decoded);
    EXPECT_GE(decoded, 40u);
    return;
  }
  ADD_FAILURE() << "no measurement for " << codec_name(codec);
}

// Every decoder, on every truncation and on flipped bytes: a named error or,
// for a flip the format cannot detect, DPs that are still finite and valid.
// The codes a damaged payload may be refused with: the ones that name bad
// bytes, not a failure of the caller or the machine (io, invalid_argument).
bool is_payload_error(ErrorCode code) {
  switch (code) {
  case ErrorCode::truncated:
  case ErrorCode::corrupt:
  case ErrorCode::out_of_range:
  case ErrorCode::non_finite:
  case ErrorCode::too_large:
  case ErrorCode::unsupported_version:
  case ErrorCode::bad_magic:
  case ErrorCode::unknown_codec: return true;
  default: return false;
  }
}

TEST(Decoders, TruncatedAndFlippedPayloadsAreRefusedOrValid) {
  const Model teapot = builtin_model("teapot").value();
  for (Codec codec : {Codec::dpq, Codec::dpq_fast, Codec::meshopt, Codec::draco, Codec::raw}) {
    const Chunk c = sample_chunk(teapot, 6, codec);
    const std::vector<std::uint8_t> payload = encode_chunk_payload(c.header, c.dps).value();
    std::vector<DifferentialPoint> out(c.dps.size());
    SCOPED_TRACE(codec_name(codec));
    for (std::size_t len = 0; len < payload.size(); ++len) {
      const Status s = decode_chunk_payload(c.header, std::span(payload.data(), len), out);
      ASSERT_FALSE(s.ok()) << "length " << len;
      EXPECT_TRUE(is_payload_error(s.error().code)) << "length " << len << ": " << s.error().describe();
      EXPECT_FALSE(s.error().message.empty());
    }
    std::size_t decoded = 0;
    for (std::size_t i = 0; i < payload.size(); ++i) {
      std::vector<std::uint8_t> bad = payload;
      bad[i] ^= std::uint8_t(1u << (i % 8));
      const Status s = decode_chunk_payload(c.header, bad, out);
      if (!s.ok()) {
        EXPECT_TRUE(is_payload_error(s.error().code)) << "flip at " << i << ": " << s.error().describe();
        EXPECT_FALSE(s.error().message.empty()) << "flip at " << i;
        continue;
      }
      ++decoded;
      for (const DifferentialPoint& dp : out) ASSERT_TRUE(is_finite(dp)) << "flip at " << i;
    }
    std::printf("%s: %zu of %zu one-bit flips decoded\n", codec_name(codec), decoded, payload.size());
    expect_flips_decoded(codec, decoded, payload.size());
    // A wrong DP count is refused, never padded or cut.
    std::vector<DifferentialPoint> more(c.dps.size() + 1), fewer(c.dps.size() - 1);
    // (raw has no count of its own: its length is too short for one more DP, too long for one fewer)
    const bool raw = codec == Codec::raw;
    EXPECT_EQ(test::error_code(decode_chunk_payload(c.header, payload, more)), raw ? ErrorCode::truncated : ErrorCode::corrupt);
    EXPECT_EQ(test::error_code(decode_chunk_payload(c.header, payload, fewer)),
              raw ? ErrorCode::out_of_range : ErrorCode::corrupt);
  }
}

TEST(Decoders, DpqNamedErrors) {
  for (Codec codec : {Codec::dpq, Codec::dpq_fast}) {
  SCOPED_TRACE(codec_name(codec));
  const Chunk c = sample_chunk(builtin_model("teapot").value(), 6, codec);
  std::vector<std::uint8_t> payload = encode_chunk_payload(c.header, c.dps).value();
  std::vector<DifferentialPoint> out(c.dps.size());
  const auto code_of = [&](std::vector<std::uint8_t> p) {
    return decode_chunk_payload(c.header, p, out).error().code;
  };
  std::vector<std::uint8_t> p = payload;
  p[0] = 9;
  EXPECT_EQ(code_of(p), ErrorCode::unsupported_version);
  p = payload, p[0] = 1;
  EXPECT_EQ(code_of(p), ErrorCode::unsupported_version) << "format 1 payloads are refused";
  p = payload, p[3] = 0x80;
  EXPECT_EQ(code_of(p), ErrorCode::corrupt) << "unknown predictor bits";
  p = payload, p.push_back(0);
  EXPECT_EQ(code_of(p), ErrorCode::corrupt) << "trailing bytes";
  p = payload, p.resize(p.size() - 3);
  EXPECT_EQ(code_of(p), ErrorCode::truncated);
  const float nan = std::numeric_limits<float>::quiet_NaN();
  p = payload, std::memcpy(p.data() + 12, &nan, 4);
  EXPECT_EQ(code_of(p), ErrorCode::non_finite);
  p = payload, p[2] ^= 1;
  EXPECT_EQ(code_of(p), ErrorCode::corrupt) << "entropy byte that does not match the format";
  }
}

// A header's dpq parameters scale every decoded value: a payload decoded with
// a huge position step, curvature floor or delta must be refused by name or
// decode to finite DPs, never to Inf/NaN (the store fuzzer found a huge
// position step; tests/fuzz/corpus_store/dpq_huge_position_step).
TEST(Decoders, DpqHugeParametersGiveFiniteDpsOrNamedErrors) {
  const Chunk c = sample_chunk(builtin_model("teapot").value(), 12, Codec::dpq);
  const std::vector<std::uint8_t> payload = encode_chunk_payload(c.header, c.dps).value();
  std::vector<DifferentialPoint> out(c.dps.size());
  ASSERT_TRUE(decode_chunk_payload(c.header, payload, out).ok());
  for (double scale : {1e3, 1e10, 1e20, 1e25, 1e30, 1e35, 1e38, 1e45, 1e100, 1e300}) {
    for (int field = 0; field < 3; ++field) {
      StoreHeader h = c.header;
      if (field == 0) h.dpq.position_step *= scale;
      if (field == 1) h.dpq.curvature_floor *= scale;
      if (field == 2) h.delta *= scale;
      const Status s = decode_chunk_payload(h, payload, out);
      SCOPED_TRACE("field " + std::to_string(field) + " scaled by " + std::to_string(scale));
      // A wrong position step or curvature floor derails the prediction (positions are
      // predicted along the curvature): refused, by the parameter check (out_of_range) or the
      // decoder's finiteness check (corrupt). Delta only sizes the rectangles, which are
      // clipped by curvature: it decodes up to the store's limit (k_store_max_delta).
      if (field < 2) {
        ASSERT_FALSE(s.ok());
        EXPECT_TRUE(s.error().code == ErrorCode::out_of_range || s.error().code == ErrorCode::corrupt)
            << s.error().describe();
        continue;
      }
      if (!s) {
        EXPECT_GT(scale, k_store_max_delta) << s.error().describe();
        EXPECT_EQ(s.error().code, ErrorCode::non_finite) << s.error().describe();
        continue;
      }
      for (const DifferentialPoint& dp : out) ASSERT_TRUE(is_finite(dp));
    }
  }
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

// `best` orders a chunk as a chain only where sampling order estimates poorly:
// a shuffled patch (sampling order a random walk over the surface) must still
// get the chain, no larger than asking for it, and decode within the bounds.
TEST(Dpq, BestChoosesTheChainForAShuffledPatch) {
  Chunk c = sample_chunk(builtin_model("teapot").value(), 30, Codec::dpq);
  for (std::size_t i = c.dps.size() - 1; i > 0; --i) // a fixed permutation (LCG), no std::shuffle's unspecified order
    std::swap(c.dps[i], c.dps[(i * 2654435761u + 12345u) % (i + 1)]);
  std::vector<std::uint8_t> best, chain;
  ASSERT_TRUE(encode_dpq(c.dps, c.header.dpq, {DpqOrder::best}, best).ok());
  ASSERT_TRUE(encode_dpq(c.dps, c.header.dpq, {DpqOrder::chain}, chain).ok());
  EXPECT_EQ(best[1], std::uint8_t(DpqOrder::chain));
  EXPECT_EQ(best.size(), chain.size());
  std::vector<DifferentialPoint> out(c.dps.size());
  ASSERT_TRUE(decode_dpq(best, c.header.dpq, c.header.epsilon, c.header.delta, out).ok());
  CompareStats st;
  compare_dps(c.dps, out, 1e-3 / diagonal(c.header), st);
  expect_within_bounds(st, c.header);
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
  // A well-formed but wrong stride desynchronises the residuals (their contexts
  // change): measured, each is refused at the first DP whose codes turn invalid
  // (a quarter-turn count or a rotation code out of range).
  for (std::uint32_t stride : {2u, 11u, 13u, 70u}) {
    const Status s = with_stride(stride, payload[3]);
    ASSERT_FALSE(s.ok()) << "stride " << stride;
    EXPECT_TRUE(s.error().code == ErrorCode::truncated || s.error().code == ErrorCode::corrupt) << s.error().describe();
    EXPECT_NE(s.error().message.find("dpq"), std::string::npos) << s.error().describe();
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
  for (Codec codec : {Codec::dpq, Codec::dpq_fast}) {
  SCOPED_TRACE(codec_name(codec));
  EXPECT_EQ(parse_codec(codec_name(codec)).value(), codec);
  const StoreContents contents = build_store_contents(s, "teapot", codec).value();
  const std::vector<std::uint8_t> bytes = serialize_store(contents).value();
  const StoreView view = StoreView::parse(bytes, "mem").value();
  EXPECT_EQ(view.header().version_minor, k_clip_table_store_minor - 1); // no DP clipped: written as 1.3
  EXPECT_EQ(view.header().codec, codec);
  EXPECT_EQ(view.header().dpq, contents.header.dpq);
  // Every chunk decodes, and the decoded DPs are the sampled ones within dpq's bounds.
  std::vector<DifferentialPoint> dps, all;
  for (std::size_t i = 0; i < view.chunks().size(); ++i) {
    ASSERT_TRUE(dp::decode_chunk(view, i, dps).ok()) << "chunk " << i;
    all.insert(all.end(), dps.begin(), dps.end());
  }
  ASSERT_EQ(all.size(), s.dps.size());
  CompareStats st;
  compare_dps(s.dps, all, DpqErrorBounds{}.curvature_floor_fraction / diagonal(view.header()), st);
  expect_within_bounds(st, view.header());
  EXPECT_GT(st.max_position_error, 0.0) << "dpq is lossy: the comparison saw coded DPs";
  }
  const StoreContents contents = build_store_contents(s, "teapot", Codec::dpq).value();
  // dpq parameters on a raw store are refused when writing.
  StoreContents raw = build_store_contents(s, "teapot", Codec::raw).value();
  raw.header.dpq = contents.header.dpq;
  EXPECT_EQ(test::error_code(serialize_store(raw)), ErrorCode::invalid_argument);
}

} // namespace
} // namespace dp
