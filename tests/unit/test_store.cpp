// The .dps store: bit-exact round trip, and damage (flipped bytes, truncation,
// bad headers) reported with an error that names the chunk, never a crash.
#include "../lib/error_code.hpp"
#include <dp/clip_table.hpp>
#include <dp/bytes.hpp>
#include <dp/codec.hpp>
#include <dp/codec_raw.hpp>
#include <dp/model_io.hpp>
#include <dp/sampling.hpp>
#include <dp/store.hpp>
#include <dp/store_builder.hpp>

#include <gtest/gtest.h>

#include <cmath>
#include <csignal>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>

#include <sys/resource.h>

namespace dp {
namespace {

struct Built {
  SampledModel sampled;
  std::vector<std::uint8_t> bytes;
};

Built build(const char* model, int grid) {
  SamplingParams params;
  params.grid = grid;
  Built b;
  b.sampled = sample_model(builtin_model(model).value(), params).value();
  StoreContents contents = build_store_contents(b.sampled, model, Codec::raw).value();
  b.bytes = serialize_store(contents).value();
  return b;
}

std::vector<DifferentialPoint> decode_all(const StoreView& view) {
  std::vector<DifferentialPoint> all, chunk;
  for (std::size_t i = 0; i < view.chunks().size(); ++i) {
    Status s = dp::decode_chunk(view, i, chunk);
    EXPECT_TRUE(s.ok()) << s.error().describe();
    all.insert(all.end(), chunk.begin(), chunk.end());
  }
  return all;
}

TEST(Store, RawRoundTripIsBitExact) {
  const Built b = build("teapot", 20);
  Result<StoreView> view = StoreView::parse(b.bytes, "mem");
  ASSERT_TRUE(view.ok()) << view.error().describe();
  EXPECT_EQ(view.value().header().dp_count, b.sampled.dps.size());
  EXPECT_EQ(view.value().chunks().size(), 32u);
  EXPECT_EQ(b.bytes.size(), k_store_header_bytes + 32 * k_store_chunk_entry_bytes + b.sampled.dps.size() * 62);
  const std::vector<DifferentialPoint> decoded = decode_all(view.value());
  ASSERT_EQ(decoded.size(), b.sampled.dps.size());
  for (std::size_t i = 0; i < decoded.size(); ++i)
    ASSERT_TRUE(bitwise_equal(decoded[i], b.sampled.dps[i])) << "DP " << i;
}

TEST(Store, FileRoundTripThroughMmap) {
  const Built b = build("sphere8", 16);
  const std::string path = (std::filesystem::temp_directory_path() / "dp_store_test.dps").string();
  ASSERT_TRUE(write_file_atomic(path, b.bytes).ok());
  {
    Result<Store> store = Store::open(path);
    ASSERT_TRUE(store.ok()) << store.error().describe();
    EXPECT_EQ(store.value().file_bytes(), b.bytes.size());
    EXPECT_EQ(store.value().view().header().model_name, "sphere8");
    const std::vector<DifferentialPoint> decoded = decode_all(store.value().view());
    ASSERT_EQ(decoded.size(), b.sampled.dps.size());
    for (std::size_t i = 0; i < decoded.size(); ++i) ASSERT_TRUE(bitwise_equal(decoded[i], b.sampled.dps[i]));
  }
  std::filesystem::remove(path);
}

TEST(Store, ChunkBoundsAndConesContainTheirDps) {
  const Built b = build("teapot", 12);
  const StoreView view = StoreView::parse(b.bytes, "mem").value();
  std::vector<DifferentialPoint> dps;
  for (std::size_t i = 0; i < view.chunks().size(); ++i) {
    ASSERT_TRUE(dp::decode_chunk(view, i, dps).ok());
    const ChunkInfo& c = view.chunks()[i];
    for (const DifferentialPoint& dp : dps) {
      for (int k = 0; k < 3; ++k) {
        ASSERT_GE(dp.position[k], c.bounds_min[k]);
        ASSERT_LE(dp.position[k], c.bounds_max[k]);
      }
      ASSERT_GE(dp.normal.x * c.cone_axis.x + dp.normal.y * c.cone_axis.y + dp.normal.z * c.cone_axis.z,
                c.cone_cos);
    }
  }
}

TEST(Store, FlippedPayloadByteNamesTheChunk) {
  const Built b = build("teapot", 6);
  const StoreView clean = StoreView::parse(b.bytes, "mem").value();
  std::vector<DifferentialPoint> dps;
  for (std::size_t i = 0; i < clean.chunks().size(); ++i) {
    std::vector<std::uint8_t> bytes = b.bytes;
    const ChunkInfo& c = clean.chunks()[i];
    bytes[c.payload_offset + (i * 37) % c.payload_bytes] ^= 0x10;
    Result<StoreView> view = StoreView::parse(bytes, "mem");
    ASSERT_TRUE(view.ok()) << "payload damage is found on decode, not on open";
    for (std::size_t k = 0; k < clean.chunks().size(); ++k) {
      Status s = dp::decode_chunk(view.value(), k, dps);
      if (k == i) {
        ASSERT_FALSE(s.ok());
        EXPECT_EQ(s.error().code, ErrorCode::checksum_mismatch);
        EXPECT_NE(s.error().message.find("chunk " + std::to_string(i) + " "), std::string::npos) << s.error().message;
      } else {
        EXPECT_TRUE(s.ok()) << "undamaged chunk " << k << " must still decode";
      }
    }
  }
}

TEST(Store, DamagedHeaderOrTableIsRefused) {
  const Built b = build("sphere8", 4);
  for (std::size_t offset = 0; offset < k_store_header_bytes + 8 * k_store_chunk_entry_bytes; ++offset) {
    std::vector<std::uint8_t> bytes = b.bytes;
    bytes[offset] ^= 0x01;
    Result<StoreView> view = StoreView::parse(bytes, "mem");
    // Every header and table byte is covered by a checksum (the reserved ones too): the
    // magic and version are checked before it, the checksums before any other field.
    ASSERT_FALSE(view.ok()) << "flip at " << offset;
    const ErrorCode code = view.error().code;
    EXPECT_TRUE(code == ErrorCode::checksum_mismatch || code == ErrorCode::bad_magic ||
                code == ErrorCode::unsupported_version)
        << "flip at " << offset << ": " << view.error().describe();
  }
}

TEST(Store, TruncatedFilesAreRefusedAtEveryLength) {
  const Built b = build("sphere8", 3);
  for (std::size_t len = 0; len < b.bytes.size(); ++len) {
    Result<StoreView> view = StoreView::parse(std::span(b.bytes.data(), len), "mem");
    ASSERT_FALSE(view.ok()) << "length " << len;
    EXPECT_TRUE(view.error().code == ErrorCode::truncated || view.error().code == ErrorCode::bad_magic)
        << view.error().describe();
  }
  std::vector<std::uint8_t> longer = b.bytes;
  longer.push_back(0);
  EXPECT_EQ(test::error_code(StoreView::parse(longer, "mem")), ErrorCode::corrupt) << "a trailing byte";
}

TEST(Store, NotAStoreAndWrongVersion) {
  std::vector<std::uint8_t> junk(1000, 'x');
  EXPECT_EQ(StoreView::parse(junk, "mem").error().code, ErrorCode::bad_magic);
  const Built b = build("sphere8", 3);
  std::vector<std::uint8_t> v2 = b.bytes;
  v2[8] = 2;
  EXPECT_EQ(StoreView::parse(v2, "mem").error().code, ErrorCode::unsupported_version);
}

// Reseals the header checksum over an edited header, so that the parse reaches the field
// check itself, and expects that check to refuse the store as out of range, naming `field`.
void expect_header_refused(std::vector<std::uint8_t> bytes, const std::string& field) {
  const std::uint64_t sum = checksum64(std::span(bytes.data(), k_store_header_bytes - 8));
  std::memcpy(bytes.data() + k_store_header_bytes - 8, &sum, 8);
  Result<StoreView> refused = StoreView::parse(bytes, "mem");
  ASSERT_FALSE(refused.ok());
  EXPECT_EQ(refused.error().code, ErrorCode::out_of_range);
  EXPECT_NE(refused.error().message.find(field), std::string::npos) << refused.error().message;
}

// The origin (format 1.2, header bytes 216..239) round trips exactly; a
// non-finite one is refused on write and, written by hand with a valid
// header checksum, on read with an error that names it.
TEST(Store, OriginRoundTripsAndMustBeFinite) {
  const Built b = build("sphere8", 3);
  StoreContents contents = build_store_contents(b.sampled, "sphere8", Codec::raw).value();
  EXPECT_EQ(contents.header.origin, glm::dvec3(0.0)) << "a model around the world origin keeps origin 0";
  contents.header.origin = {1e6 + 0.125, -2.5e-7, 3e12};
  const std::vector<std::uint8_t> bytes = serialize_store(contents).value();
  const StoreView view = StoreView::parse(bytes, "mem").value();
  EXPECT_EQ(view.header().origin, contents.header.origin);
  EXPECT_EQ(view.header().version_minor, k_clip_table_store_minor - 1); // no DP clipped: written as 1.3

  std::vector<std::uint8_t> nan_origin = bytes;
  const double nan = std::nan("");
  std::memcpy(nan_origin.data() + 224, &nan, 8);
  expect_header_refused(nan_origin, "origin is not finite");

  contents.header.origin.y = std::numeric_limits<double>::infinity();
  EXPECT_EQ(serialize_store(contents).error().code, ErrorCode::invalid_argument);
}

// delta sizes every decoded rectangle in float: a finite double beyond
// float's range decoded as an infinite half width (found by fuzz_store).
TEST(Store, DeltaBeyondFloatRangeIsRefused) {
  const Built b = build("sphere8", 3);
  StoreContents contents = build_store_contents(b.sampled, "sphere8", Codec::raw).value();
  const double delta = contents.header.delta;
  std::vector<std::uint8_t> bytes = serialize_store(contents).value();
  std::size_t at = 0;
  for (std::size_t i = 0; i + 8 <= k_store_header_bytes; ++i)
    if (std::memcmp(bytes.data() + i, &delta, 8) == 0) at = i;
  ASSERT_NE(at, 0u) << "delta not found in the header";
  const double huge = 1e300;
  std::memcpy(bytes.data() + at, &huge, 8);
  expect_header_refused(bytes, "delta");

  contents.header.delta = huge;
  EXPECT_EQ(serialize_store(contents).error().code, ErrorCode::out_of_range);
  contents.header.delta = k_store_max_delta;
  EXPECT_TRUE(serialize_store(contents).ok()) << "the limit itself is allowed";
}

// 1.0 and 1.1 files have no origin (their positions are world positions):
// they read as origin 0 whatever those reserved bytes hold, and are written
// back only with origin 0 (a streamed 1.1 store is rebuilt byte for byte).
// A minor version this build does not know is not written.
TEST(Store, Format11ReadsAsOriginZero) {
  const Built b = build("sphere8", 3);
  StoreContents contents = build_store_contents(b.sampled, "sphere8", Codec::raw).value();
  contents.header.version_minor = 1;
  const std::vector<std::uint8_t> bytes = serialize_store(contents).value();
  const StoreView view = StoreView::parse(bytes, "mem").value();
  EXPECT_EQ(view.header().version_minor, 1);
  EXPECT_EQ(view.header().origin, glm::dvec3(0.0));
  EXPECT_EQ(decode_all(view).size(), b.sampled.dps.size());
  // With origin 0 the 1.1 and 1.2 layouts differ only in the minor version and the header checksum.
  StoreContents c12 = build_store_contents(b.sampled, "sphere8", Codec::raw).value();
  c12.header.version_minor = 2;
  std::vector<std::uint8_t> v11 = bytes, v12 = serialize_store(c12).value();
  for (std::vector<std::uint8_t>* f : {&v11, &v12}) {
    std::fill(f->begin() + 10, f->begin() + 12, 0);
    std::fill(f->begin() + k_store_header_bytes - 8, f->begin() + k_store_header_bytes, 0);
  }
  EXPECT_EQ(v11, v12);
  contents.header.origin = {1.0, 0.0, 0.0};
  EXPECT_EQ(serialize_store(contents).error().code, ErrorCode::invalid_argument);
  contents.header.origin = glm::dvec3(0.0);
  contents.header.version_minor = k_store_version_minor + 1;
  EXPECT_EQ(serialize_store(contents).error().code, ErrorCode::unsupported_version);
}

TEST(Store, RawDecodeChecksLength) {
  std::vector<std::uint8_t> payload(62 * 3 - 1);
  std::vector<DifferentialPoint> out(3);
  EXPECT_EQ(decode_raw(payload, 0.1, 1.0, out).error().code, ErrorCode::truncated);
}

std::vector<std::uint8_t> file_bytes(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return std::vector<std::uint8_t>(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
}

// write_file_atomic with the process's file size limit at limit bytes (SIGXFSZ
// ignored, so write() fails with EFBIG, as on a full disk; works as root too).
Status write_with_size_limit(const std::string& path, std::span<const std::uint8_t> bytes, rlim_t limit) {
  rlimit saved{};
  EXPECT_EQ(::getrlimit(RLIMIT_FSIZE, &saved), 0);
  void (*old_handler)(int) = std::signal(SIGXFSZ, SIG_IGN);
  rlimit small = saved;
  small.rlim_cur = limit;
  EXPECT_EQ(::setrlimit(RLIMIT_FSIZE, &small), 0);
  const Status st = write_file_atomic(path, bytes);
  EXPECT_EQ(::setrlimit(RLIMIT_FSIZE, &saved), 0);
  std::signal(SIGXFSZ, old_handler);
  return st;
}

std::size_t temporaries_in(const std::filesystem::path& dir) {
  std::size_t n = 0;
  for (const auto& e : std::filesystem::directory_iterator(dir)) n += e.path().filename().string().find(".tmp.") != std::string::npos;
  return n;
}

// A write that fails over an existing file (the disk fills halfway through, or
// the target cannot be replaced) leaves that file's bytes as they were and no temporary.
TEST(Store, AtomicWriteKeepsThePreviousFileOnFailure) {
  namespace fs = std::filesystem;
  const fs::path dir = fs::temp_directory_path() / "dp_atomic_test";
  fs::remove_all(dir);
  fs::create_directories(dir);
  const std::string path = (dir / "a.dps").string();
  const std::vector<std::uint8_t> first(100, 1), second(200, 2);
  ASSERT_TRUE(write_file_atomic(path, first).ok());
  // The disk fills after 150 of the 200 bytes: the write fails, a.dps still holds the first bytes.
  const Status full = write_with_size_limit(path, second, 150);
  ASSERT_FALSE(full.ok());
  EXPECT_EQ(full.error().code, ErrorCode::io);
  EXPECT_NE(full.error().message.find("a.dps: write failed"), std::string::npos) << full.error().describe();
  EXPECT_EQ(file_bytes(path), first);
  EXPECT_EQ(temporaries_in(dir), 0u);
  // A target that cannot be replaced (a non-empty directory): the rename fails, the directory stays.
  const std::string dir_target = (dir / "sub").string();
  fs::create_directories(dir_target + "/x");
  const Status onto_dir = write_file_atomic(dir_target, second);
  ASSERT_FALSE(onto_dir.ok());
  EXPECT_NE(onto_dir.error().message.find("rename failed"), std::string::npos) << onto_dir.error().describe();
  EXPECT_TRUE(fs::is_directory(dir_target + "/x"));
  const Status no_dir = write_file_atomic((dir / "missing" / "b.dps").string(), second);
  ASSERT_FALSE(no_dir.ok());
  EXPECT_NE(no_dir.error().message.find("cannot create a temporary file"), std::string::npos) << no_dir.error().describe();
  EXPECT_EQ(file_bytes(path), first);
  // The same write without the limit replaces the file.
  ASSERT_TRUE(write_file_atomic(path, second).ok());
  EXPECT_EQ(file_bytes(path), second);
  EXPECT_EQ(temporaries_in(dir), 0u) << "no temporary files left";
  fs::remove_all(dir);
}

} // namespace
} // namespace dp
