// The wire protocol: every message survives encode -> decode unchanged, and
// every malformed input is refused with its named error, never a crash or a
// read past the bytes given.
#include <dp/bytes.hpp>
#include <dp/codec.hpp>
#include <dp/codec_raw.hpp>
#include <dp/protocol/access_token.hpp>
#include <dp/protocol/frame.hpp>
#include <dp/protocol/messages.hpp>

#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <limits>
#include <random>

namespace dp::protocol {
namespace {

constexpr std::uint32_t k_cap = 1u << 20;

std::vector<std::uint8_t> piece_bytes() {
  std::vector<std::uint8_t> bytes(300);
  for (std::size_t i = 0; i < bytes.size(); ++i) bytes[i] = std::uint8_t(i * 7 + 3);
  return bytes;
}

ModelInfo sample_model_info() {
  ModelInfo m;
  m.header.model_name = "teapot";
  m.header.codec = Codec::raw;
  m.header.patch_count = 2;
  m.header.epsilon = 0.1;
  m.header.delta = 0.05;
  m.header.bounds_min = {-3.0, -2.0, 0.0};
  m.header.bounds_max = {3.5, 2.0, 3.15};
  m.header.origin = {1e6, -2.5, 0.125};
  for (std::uint32_t i = 0; i < 2; ++i) {
    ChunkInfo c;
    c.chunk_id = i;
    c.patch_id = 10 + i;
    c.dp_count = 100 + i;
    c.bounds_min = {-1.0f, -1.0f - float(i), 0.0f};
    c.bounds_max = {1.0f, 1.0f, 2.0f + float(i)};
    c.cone_axis = {0.0f, 0.6f, 0.8f};
    c.cone_cos = 0.25f;
    c.payload_bytes = c.dp_count * k_raw_dp_bytes;
    c.checksum = 0x1234567890abcdefull + i;
    m.chunks.push_back(c);
  }
  m.header.chunk_count = 2;
  m.header.dp_count = 201;
  return m;
}

View sample_view() {
  View v;
  v.sequence = 7;
  v.flags = k_view_prefetch;
  v.camera.eye = {1.0, -9.0, 2.0};
  v.camera.target = {0.5, 0.0, 1.5};
  v.camera.fov_y_degrees = 35.0;
  v.camera.aspect = 1.5;
  v.camera.z_near = 0.5;
  v.camera.z_far = 50.0;
  v.viewport_width = 800;
  v.viewport_height = 600;
  v.error_budget_pixels = 0.75f;
  return v;
}

std::vector<Message> one_of_each(const std::vector<std::uint8_t>& piece) {
  return {
      Hello{1, 3, 1u << 24, "dpfetch/test", "", {}},
      Welcome{1, 0, 1u << 20, 256 * 1024, "dpserve"},
      ListModels{},
      ModelList{{{"teapot", 0, 156800, 32, 9721600}, {"sphere8", 0, 1000, 8, 62000}}},
      OpenModel{"teapot", {3, 1, 4, 1, 5}},
      sample_model_info(),
      sample_view(),
      Chunk{5, 0, 1000, 200, std::span<const std::uint8_t>(piece)},
      Cancel{{2, 7}},
      ErrorMessage{Refusal::unknown_model, "no model 'kettle'"},
      Bye{"done"},
      ViewDone{7, 31},
      Dropped{{9, 4, 12}},
      PackedModelInfo{sample_model_info()},
  };
}

Result<Message> decode_bytes(std::span<const std::uint8_t> bytes) {
  Result<FrameView> frame = decode_frame(bytes, k_cap);
  if (!frame) return frame.error();
  return decode_message(frame.value());
}

// A valid frame around an arbitrary payload, so payload-level errors are reached.
std::vector<std::uint8_t> frame_of(MessageType type, std::span<const std::uint8_t> payload) {
  std::vector<std::uint8_t> out;
  append_frame(type, payload, out);
  return out;
}

std::span<const std::uint8_t> payload_of(const std::vector<std::uint8_t>& frame) {
  return std::span(frame).subspan(k_frame_header_bytes, frame.size() - k_frame_overhead_bytes);
}

ErrorCode decode_error_code(std::span<const std::uint8_t> bytes) {
  Result<Message> m = decode_bytes(bytes);
  return m ? ErrorCode::ok : m.error().code;
}

ErrorCode view_error(void (*mutate)(View&)) {
  View v = sample_view();
  mutate(v);
  return decode_error_code(encode(v));
}

TEST(Protocol, EveryMessageRoundTrips) {
  const std::vector<std::uint8_t> piece = piece_bytes();
  const std::vector<Message> messages = one_of_each(piece);
  ASSERT_EQ(messages.size(), std::size_t(k_max_message_type));
  for (const Message& m : messages) {
    const std::vector<std::uint8_t> bytes = encode(m);
    Result<Message> back = decode_bytes(bytes);
    ASSERT_TRUE(back.ok()) << message_type_name(message_type(m)) << ": " << back.error().describe();
    EXPECT_EQ(back.value().index(), m.index());
    EXPECT_TRUE(back.value() == m) << message_type_name(message_type(m));
  }
}

TEST(Protocol, ChunkPieceIsNotCopiedOnDecode) {
  const std::vector<std::uint8_t> piece = piece_bytes();
  const std::vector<std::uint8_t> bytes = encode(Chunk{1, 0, 300, 0, piece});
  const Chunk c = std::get<Chunk>(decode_bytes(bytes).value());
  EXPECT_GE(c.piece.data(), bytes.data());
  EXPECT_LE(c.piece.data() + c.piece.size(), bytes.data() + bytes.size());
}

TEST(Protocol, EnvelopeAroundAPieceEqualsTheEncodedFrame) {
  // What a server writes as header + fields + (mapped) piece + trailer is the frame encode() makes.
  const std::vector<std::uint8_t> piece = piece_bytes();
  const Chunk chunk{9, 0, 5000, 4000, piece};
  const auto fields = encode_chunk_fields(chunk);
  const std::span<const std::uint8_t> parts[] = {fields, piece};
  const FrameEnvelope e = make_envelope(MessageType::chunk, parts);
  std::vector<std::uint8_t> gathered(e.header.begin(), e.header.end());
  gathered.insert(gathered.end(), fields.begin(), fields.end());
  gathered.insert(gathered.end(), piece.begin(), piece.end());
  gathered.insert(gathered.end(), e.trailer.begin(), e.trailer.end());
  EXPECT_EQ(gathered, encode(chunk));
}

TEST(Protocol, ChecksumOfPiecesEqualsChecksumOfConcatenation) {
  const std::vector<std::uint8_t> a = piece_bytes(), b(5000, 0x5a);
  std::vector<std::uint8_t> joined = a;
  joined.insert(joined.end(), b.begin(), b.end());
  const std::span<const std::uint8_t> pieces[] = {a, {}, b};
  EXPECT_EQ(checksum64_pieces(pieces), checksum64(joined));
  EXPECT_NE(checksum64_pieces(pieces), checksum64(a));
}

TEST(Protocol, FrameHeaderErrorsAreNamed) {
  const std::vector<std::uint8_t> good = encode(Bye{"x"});
  auto with_byte = [&](std::size_t at, std::uint8_t value) {
    std::vector<std::uint8_t> b = good;
    b[at] = value;
    return b;
  };
  EXPECT_EQ(decode_error_code(with_byte(0, 'X')), ErrorCode::bad_magic);
  EXPECT_EQ(decode_error_code(with_byte(4, 2)), ErrorCode::unsupported_version);
  EXPECT_EQ(decode_error_code(with_byte(5, 0)), ErrorCode::unknown_type);
  EXPECT_EQ(decode_error_code(with_byte(5, k_max_message_type + 1)), ErrorCode::unknown_type);
  EXPECT_EQ(decode_error_code(with_byte(6, 1)), ErrorCode::out_of_range);
  EXPECT_EQ(decode_error_code(with_byte(k_frame_header_bytes, 0x7f)), ErrorCode::checksum_mismatch);
  EXPECT_EQ(decode_error_code(with_byte(good.size() - 1, good.back() ^ 1)), ErrorCode::checksum_mismatch);
  std::vector<std::uint8_t> longer = good;
  longer.push_back(0);
  EXPECT_EQ(decode_error_code(longer), ErrorCode::corrupt);
}

TEST(Protocol, LengthOverTheCapIsRefusedBeforeThePayloadArrives) {
  std::vector<std::uint8_t> header = encode(Bye{"x"});
  header.resize(k_frame_header_bytes);
  const std::uint32_t huge = 0xfffffff0u;
  std::memcpy(header.data() + 8, &huge, 4);
  Result<FrameScan> scan = scan_frame(header, k_cap);
  ASSERT_FALSE(scan.ok());
  EXPECT_EQ(scan.error().code, ErrorCode::too_large);
  // Exactly at the cap is allowed (and merely incomplete here).
  std::memcpy(header.data() + 8, &k_cap, 4);
  scan = scan_frame(header, k_cap);
  ASSERT_TRUE(scan.ok());
  EXPECT_FALSE(scan.value().complete);
  EXPECT_EQ(scan.value().bytes_needed, k_frame_overhead_bytes + k_cap);
}

TEST(Protocol, GarbageIsRefusedFromItsFirstBytes) {
  const std::uint8_t two[] = {'D', 'X'};
  Result<FrameScan> scan = scan_frame(two, k_cap);
  ASSERT_FALSE(scan.ok());
  EXPECT_EQ(scan.error().code, ErrorCode::bad_magic);
  const std::uint8_t prefix[] = {'D', 'P'};
  scan = scan_frame(prefix, k_cap);
  ASSERT_TRUE(scan.ok());
  EXPECT_FALSE(scan.value().complete);
  EXPECT_EQ(scan.value().bytes_needed, k_frame_header_bytes);
}

TEST(Protocol, EveryTruncationOfEveryMessageIsNamedTruncated) {
  const std::vector<std::uint8_t> piece = piece_bytes();
  for (const Message& m : one_of_each(piece)) {
    const std::vector<std::uint8_t> bytes = encode(m);
    for (std::size_t n = 0; n < bytes.size(); ++n)
      ASSERT_EQ(decode_error_code(std::span(bytes).first(n)), ErrorCode::truncated)
          << message_type_name(message_type(m)) << " cut at " << n;
  }
}

TEST(Protocol, EveryPayloadCutShortIsNamedTruncated) {
  // The frame is whole and valid, but the payload inside ends early.
  const std::vector<std::uint8_t> piece = piece_bytes();
  for (const Message& m : one_of_each(piece)) {
    if (std::holds_alternative<ListModels>(m) || std::holds_alternative<Chunk>(m)) continue; // no fixed end
    const std::vector<std::uint8_t> full = encode(m);
    const std::span<const std::uint8_t> payload = payload_of(full);
    for (std::size_t n = 0; n < payload.size(); ++n) {
      const ErrorCode code = decode_error_code(frame_of(message_type(m), payload.first(n)));
      // A cut can land where a count or a range check sees it first.
      ASSERT_TRUE(code == ErrorCode::truncated || code == ErrorCode::out_of_range || code == ErrorCode::corrupt)
          << message_type_name(message_type(m)) << " payload cut at " << n << ": " << error_code_name(code);
      ASSERT_NE(code, ErrorCode::ok);
    }
  }
  // A chunk's fixed fields cut short.
  const std::vector<std::uint8_t> chunk = encode(Chunk{1, 0, 10, 0, {}});
  EXPECT_EQ(decode_error_code(frame_of(MessageType::chunk, payload_of(chunk).first(k_chunk_fields_bytes - 1))),
            ErrorCode::truncated);
}

TEST(Protocol, TrailingPayloadBytesAreCorrupt) {
  const std::vector<std::uint8_t> bye = encode(Bye{"ok"});
  std::vector<std::uint8_t> payload(payload_of(bye).begin(), payload_of(bye).end());
  payload.push_back(0);
  EXPECT_EQ(decode_error_code(frame_of(MessageType::bye, payload)), ErrorCode::corrupt);
  const std::uint8_t one = 0;
  EXPECT_EQ(decode_error_code(frame_of(MessageType::list_models, std::span(&one, 1))), ErrorCode::corrupt);
}

TEST(Protocol, OverlongStringIsTooLarge) {
  std::vector<std::uint8_t> payload;
  ByteWriter w(payload);
  w.put(std::uint16_t(k_max_text_bytes + 1));
  w.put_zeros(k_max_text_bytes + 1);
  EXPECT_EQ(decode_error_code(frame_of(MessageType::bye, payload)), ErrorCode::too_large);
  std::vector<std::uint8_t> open;
  ByteWriter o(open);
  o.put(std::uint16_t(64)); // model names are at most 63 bytes, as in the store
  o.put_zeros(64);
  o.put(std::uint32_t(0));
  EXPECT_EQ(decode_error_code(frame_of(MessageType::open_model, open)), ErrorCode::too_large);
}

TEST(Protocol, DroppedListsNodesAndRefusesLeftovers) {
  // Protocol 4.1's Dropped: a u32 count and the node ids, nothing after them.
  const std::vector<std::uint8_t> frame = encode(Dropped{{3, 1}});
  const std::span<const std::uint8_t> payload = payload_of(frame);
  ASSERT_EQ(payload.size(), 4u + 2 * 4);
  Result<Message> m = decode_bytes(frame);
  ASSERT_TRUE(m) << m.error().describe();
  EXPECT_EQ(std::get<Dropped>(m.value()).chunks, (std::vector<std::uint32_t>{3, 1}));
  std::vector<std::uint8_t> longer(payload.begin(), payload.end());
  longer.push_back(0);
  EXPECT_EQ(decode_error_code(frame_of(MessageType::dropped, longer)), ErrorCode::corrupt);
  std::vector<std::uint8_t> shorter(payload.begin(), payload.end() - 1);
  EXPECT_EQ(decode_error_code(frame_of(MessageType::dropped, shorter)), ErrorCode::truncated);
  EXPECT_STREQ(message_type_name(MessageType::dropped), "dropped");
  EXPECT_GE(k_protocol_minor, k_dropped_minor);
}

TEST(Protocol, HugeListCountIsTruncatedWithoutAllocating) {
  for (MessageType type : {MessageType::cancel, MessageType::dropped, MessageType::model_list}) {
    std::vector<std::uint8_t> payload;
    ByteWriter w(payload);
    w.put(std::uint32_t(0xffffffffu));
    EXPECT_EQ(decode_error_code(frame_of(type, payload)), ErrorCode::truncated) << message_type_name(type);
  }
  std::vector<std::uint8_t> info = encode(sample_model_info());
  std::vector<std::uint8_t> payload(payload_of(info).begin(), payload_of(info).end());
  // The chunk count sits just before the two table entries (100 bytes each
  // since protocol 3.0: 68 before, then the hierarchy fields).
  const std::size_t count_at = payload.size() - 2 * 100 - 4;
  std::uint32_t n = 0;
  std::memcpy(&n, payload.data() + count_at, 4);
  ASSERT_EQ(n, 2u);
  n = 0x7fffffffu;
  std::memcpy(payload.data() + count_at, &n, 4);
  EXPECT_EQ(decode_error_code(frame_of(MessageType::model_info, payload)), ErrorCode::truncated);
}

// A table of many nodes, as a hierarchy's: ids counting up, a few levels.
ModelInfo many_node_model_info(std::uint32_t n) {
  ModelInfo m = sample_model_info();
  m.chunks.clear();
  m.header.dp_count = 0;
  std::mt19937 rng(5);
  std::uniform_real_distribution<float> u(-1.0f, 1.0f);
  for (std::uint32_t i = 0; i < n; ++i) {
    ChunkInfo c;
    c.chunk_id = i;
    c.patch_id = i % 32;
    c.dp_count = 4000 + rng() % 4000;
    c.bounds_min = {u(rng) - 2.0f, u(rng) - 2.0f, u(rng) - 2.0f};
    c.bounds_max = c.bounds_min + glm::vec3(1.0f);
    c.cone_axis = {0.0f, 0.6f, 0.8f};
    c.cone_cos = u(rng) * 0.5f;
    c.payload_bytes = c.dp_count * k_raw_dp_bytes;
    c.checksum = (std::uint64_t(rng()) << 32) | rng();
    m.header.dp_count += c.dp_count;
    m.chunks.push_back(c);
  }
  m.header.chunk_count = n;
  return m;
}

TEST(Protocol, PackedModelInfoDecodesToTheSameTableInFewerBytes) {
  const ModelInfo info = many_node_model_info(300);
  const std::vector<std::uint8_t> plain = encode(info), packed = encode(PackedModelInfo{info});
  Result<Message> back = decode_bytes(packed);
  ASSERT_TRUE(back.ok()) << back.error().describe();
  EXPECT_TRUE(std::get<PackedModelInfo>(back.value()).info == info);
  // Random bounds and checksums keep most of their bytes; ids, counts and
  // the per-level fields do not.
  EXPECT_LT(packed.size(), plain.size() * 3 / 4) << packed.size() << " of " << plain.size();
}

TEST(Protocol, PackedModelInfoDamageIsNamed) {
  const std::vector<std::uint8_t> frame = encode(PackedModelInfo{many_node_model_info(40)});
  const std::span<const std::uint8_t> payload = payload_of(frame);
  auto with = [&](std::size_t at, std::uint32_t value) {
    std::vector<std::uint8_t> p(payload.begin(), payload.end());
    std::memcpy(p.data() + at, &value, 4);
    return decode_error_code(frame_of(MessageType::model_info_packed, p));
  };
  EXPECT_EQ(decode_error_code(frame_of(MessageType::model_info_packed, payload.first(7))), ErrorCode::truncated);
  EXPECT_EQ(with(0, 0xffffffffu), ErrorCode::too_large); // refused before allocating 4 GB
  EXPECT_EQ(with(4, k_store_max_chunks + 1), ErrorCode::too_large);
  std::uint32_t raw = 0;
  std::memcpy(&raw, payload.data(), 4);
  EXPECT_EQ(with(0, raw + 1), ErrorCode::corrupt); // the zstd frame says otherwise
  EXPECT_EQ(with(4, 400), ErrorCode::corrupt);     // more entries than the bytes hold
  EXPECT_NE(with(4, 41), ErrorCode::ok);           // entries misaligned: some field is out of range
  std::vector<std::uint8_t> cut(payload.begin(), payload.end() - 5);
  EXPECT_EQ(decode_error_code(frame_of(MessageType::model_info_packed, cut)), ErrorCode::corrupt);
  std::vector<std::uint8_t> flipped(payload.begin(), payload.end());
  flipped[flipped.size() / 2] ^= 0x40;
  EXPECT_EQ(decode_error_code(frame_of(MessageType::model_info_packed, flipped)), ErrorCode::corrupt);
}

TEST(Protocol, ViewFieldsOutOfRangeAreNamed) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  EXPECT_EQ(view_error([](View&) {}), ErrorCode::ok);
  EXPECT_EQ(view_error([](View& v) { v.flags = 2; }), ErrorCode::out_of_range);
  static double s_nan;
  s_nan = nan;
  EXPECT_EQ(view_error([](View& v) { v.camera.eye.x = s_nan; }), ErrorCode::out_of_range);
  EXPECT_EQ(view_error([](View& v) { v.camera.up.z = std::numeric_limits<double>::infinity(); }),
            ErrorCode::out_of_range);
  EXPECT_EQ(view_error([](View& v) { v.camera.fov_y_degrees = 0.0; }), ErrorCode::out_of_range);
  EXPECT_EQ(view_error([](View& v) { v.camera.fov_y_degrees = 180.0; }), ErrorCode::out_of_range);
  EXPECT_EQ(view_error([](View& v) { v.camera.aspect = 0.0; }), ErrorCode::out_of_range);
  EXPECT_EQ(view_error([](View& v) { v.camera.z_near = 0.0; }), ErrorCode::out_of_range);
  EXPECT_EQ(view_error([](View& v) { v.camera.z_far = v.camera.z_near; }), ErrorCode::out_of_range);
  EXPECT_EQ(view_error([](View& v) { v.camera.target = v.camera.eye; }), ErrorCode::out_of_range);
  EXPECT_EQ(view_error([](View& v) { v.camera.up = v.camera.target - v.camera.eye; }), ErrorCode::out_of_range);
  EXPECT_EQ(view_error([](View& v) { v.viewport_width = 0; }), ErrorCode::out_of_range);
  EXPECT_EQ(view_error([](View& v) { v.viewport_height = k_max_viewport_pixels + 1; }), ErrorCode::out_of_range);
  EXPECT_EQ(view_error([](View& v) { v.error_budget_pixels = 0.0f; }), ErrorCode::out_of_range);
  EXPECT_EQ(view_error([](View& v) { v.error_budget_pixels = std::numeric_limits<float>::quiet_NaN(); }),
            ErrorCode::out_of_range);
}

TEST(Protocol, HandshakeFieldsOutOfRangeAreNamed) {
  EXPECT_EQ(decode_error_code(encode(Hello{1, 0, k_min_frame_cap - 1, "x", "", {}})), ErrorCode::out_of_range);
  EXPECT_EQ(decode_error_code(encode(Welcome{1, 0, k_min_frame_cap, 0, "x"})), ErrorCode::out_of_range);
  // Another major version still decodes: refusing it is the peer's decision, with an Error it can print.
  Result<Message> hello = decode_bytes(encode(Hello{k_protocol_major + 1, 0, k_min_frame_cap, "future", "", {}}));
  ASSERT_TRUE(hello.ok());
  EXPECT_EQ(std::get<Hello>(hello.value()).version_major, k_protocol_major + 1);
}

TEST(Protocol, HelloCarriesTheTokenOnlyInThisMajorVersion) {
  Hello with_token{k_protocol_major, 0, k_min_frame_cap, "x", "tok", {}};
  Result<Message> m = decode_bytes(encode(with_token));
  ASSERT_TRUE(m.ok());
  EXPECT_EQ(std::get<Hello>(m.value()).token, "tok");
  // A token over the limit is refused by name, not cut (an encoder cuts; a hand-made payload).
  const std::vector<std::uint8_t> no_token = encode(Hello{k_protocol_major, 0, k_min_frame_cap, "x", "", {}});
  std::vector<std::uint8_t> payload(payload_of(no_token).begin(), payload_of(no_token).end());
  payload.resize(payload.size() - 2);
  const std::uint16_t long_n = std::uint16_t(k_max_token_bytes + 1);
  payload.push_back(std::uint8_t(long_n & 0xff));
  payload.push_back(std::uint8_t(long_n >> 8));
  payload.insert(payload.end(), long_n, 'a');
  EXPECT_EQ(decode_error_code(frame_of(MessageType::hello, payload)), ErrorCode::too_large);
  // A 4.0 Hello without its token field (a 3.0 client's layout) is truncated...
  std::vector<std::uint8_t> old(payload_of(no_token).begin(), payload_of(no_token).end());
  old.resize(old.size() - 2);
  EXPECT_EQ(decode_error_code(frame_of(MessageType::hello, old)), ErrorCode::truncated);
  // ...while a 3.0 Hello decodes, so the server can refuse it by its version.
  Result<Message> v3 = decode_bytes(encode(Hello{3, 0, k_min_frame_cap, "old", "", {}}));
  ASSERT_TRUE(v3.ok());
  EXPECT_EQ(std::get<Hello>(v3.value()).version_major, 3);
  // A later major's fields after the agent are kept as they came, whatever they are.
  Hello future{k_protocol_major + 1, 0, k_min_frame_cap, "future", "", {1, 2, 3, 4, 5}};
  Result<Message> f = decode_bytes(encode(future));
  ASSERT_TRUE(f.ok());
  EXPECT_EQ(std::get<Hello>(f.value()), future);
}

TEST(Protocol, TokensCompareWholly) {
  EXPECT_TRUE(token_matches("abc123", "abc123"));
  EXPECT_FALSE(token_matches("abc123", "abc124"));
  EXPECT_FALSE(token_matches("abc123", "Abc123"));
  EXPECT_FALSE(token_matches("abc123", "abc12"));
  EXPECT_FALSE(token_matches("abc123", "abc1234"));
  EXPECT_FALSE(token_matches("abc123", ""));
  EXPECT_FALSE(token_matches("abc", std::string_view("abc\0", 4)));
}

TEST(Protocol, TokenFilesAreCheckedAndNeverQuoted) {
  const std::string dir = ::testing::TempDir();
  auto token_of = [&](const std::string& name, const std::string& content) {
    const std::string path = dir + "/" + name;
    FILE* f = std::fopen(path.c_str(), "wb");
    std::fwrite(content.data(), 1, content.size(), f);
    std::fclose(f);
    return read_token_file(path);
  };
  Result<std::string> plain = token_of("t1", "Zm9vYmFy-secret\n");
  ASSERT_TRUE(plain.ok());
  EXPECT_EQ(plain.value(), "Zm9vYmFy-secret");
  Result<std::string> crlf = token_of("t2", "Zm9vYmFy-secret\r\nsecond line");
  ASSERT_TRUE(crlf.ok());
  EXPECT_EQ(crlf.value(), "Zm9vYmFy-secret");
  for (const std::string& bad : {std::string("\n"), std::string(""), std::string("has space-secret"),
                                 std::string(k_max_token_bytes + 1, 'k')}) {
    Result<std::string> r = token_of("t3", bad);
    ASSERT_FALSE(r.ok());
    EXPECT_EQ(r.error().code, ErrorCode::invalid_argument);
    EXPECT_EQ(r.error().message.find("secret"), std::string::npos) << r.error().message;
    EXPECT_EQ(r.error().message.find("kkkk"), std::string::npos) << r.error().message;
  }
  EXPECT_TRUE(token_of("t4", std::string(k_max_token_bytes, 'k')).ok());
  Result<std::string> missing = read_token_file(dir + "/no-such-token");
  ASSERT_FALSE(missing.ok());
  EXPECT_EQ(missing.error().code, ErrorCode::io);
}

TEST(Protocol, ModelInfoFieldsOutOfRangeAreNamed) {
  auto error_of = [](void (*mutate)(ModelInfo&)) {
    ModelInfo m = sample_model_info();
    mutate(m);
    return decode_error_code(encode(m));
  };
  EXPECT_EQ(error_of([](ModelInfo&) {}), ErrorCode::ok);
  EXPECT_EQ(error_of([](ModelInfo& m) { m.header.epsilon = 0.0; }), ErrorCode::out_of_range);
  EXPECT_EQ(error_of([](ModelInfo& m) { m.header.epsilon = 1.5; }), ErrorCode::out_of_range);
  EXPECT_EQ(error_of([](ModelInfo& m) { m.header.delta = -1.0; }), ErrorCode::out_of_range);
  EXPECT_EQ(error_of([](ModelInfo& m) { m.header.bounds_max.y = std::nan(""); }), ErrorCode::out_of_range);
  EXPECT_EQ(error_of([](ModelInfo& m) { m.header.origin.z = std::numeric_limits<double>::infinity(); }),
            ErrorCode::out_of_range);
  EXPECT_EQ(error_of([](ModelInfo& m) { m.chunks[1].cone_cos = 1.5f; }), ErrorCode::out_of_range);
  EXPECT_EQ(error_of([](ModelInfo& m) { m.chunks[0].bounds_min.x = 5.0f; }), ErrorCode::out_of_range);
  EXPECT_EQ(error_of([](ModelInfo& m) { m.chunks[0].cone_axis.z = std::nanf(""); }), ErrorCode::out_of_range);
  EXPECT_EQ(error_of([](ModelInfo& m) { m.header.dp_count += 1; }), ErrorCode::corrupt);
}

TEST(Protocol, ChunkFieldsOutOfRangeAreNamed) {
  const std::vector<std::uint8_t> piece = piece_bytes();
  // A piece running past the chunk's total, or an offset beyond it.
  EXPECT_EQ(decode_error_code(encode(Chunk{0, 0, 100, 0, piece})), ErrorCode::out_of_range);
  EXPECT_EQ(decode_error_code(encode(Chunk{0, 0, 100, 101, {}})), ErrorCode::out_of_range);
  EXPECT_EQ(decode_error_code(encode(Chunk{0, 0, 300, 1, piece})), ErrorCode::out_of_range);
  EXPECT_EQ(decode_error_code(encode(Chunk{0, 0, 301, 1, piece})), ErrorCode::ok);
  std::vector<std::uint8_t> bytes = encode(Chunk{0, 0, 300, 0, piece});
  std::vector<std::uint8_t> payload(payload_of(bytes).begin(), payload_of(bytes).end());
  payload[5] = 1; // a reserved byte
  EXPECT_EQ(decode_error_code(frame_of(MessageType::chunk, payload)), ErrorCode::out_of_range);
}

TEST(Protocol, AssemblerCutsAnyByteSplitIntoTheSameFrames) {
  const std::vector<std::uint8_t> piece = piece_bytes();
  const std::vector<Message> messages = one_of_each(piece);
  std::vector<std::uint8_t> stream;
  for (const Message& m : messages) {
    const std::vector<std::uint8_t> f = encode(m);
    stream.insert(stream.end(), f.begin(), f.end());
  }
  std::mt19937 rng(42);
  for (int round = 0; round < 20; ++round) {
    FrameAssembler assembler(k_cap, 16);
    std::size_t pos = 0, decoded = 0;
    while (pos < stream.size()) {
      const std::span<std::uint8_t> space = assembler.writable();
      ASSERT_GE(space.size(), 16u);
      const std::size_t n = std::min<std::size_t>({space.size(), stream.size() - pos, 1 + rng() % 40});
      std::memcpy(space.data(), stream.data() + pos, n);
      assembler.commit(n);
      pos += n;
      for (;;) {
        Result<FrameScan> scan = assembler.next();
        ASSERT_TRUE(scan.ok()) << scan.error().describe();
        if (!scan.value().complete) break;
        Result<Message> m = decode_message(scan.value().frame);
        ASSERT_TRUE(m.ok()) << m.error().describe();
        ASSERT_LT(decoded, messages.size());
        EXPECT_TRUE(m.value() == messages[decoded]);
        ++decoded;
      }
    }
    EXPECT_EQ(decoded, messages.size());
    EXPECT_EQ(assembler.buffered(), 0u);
  }
}

TEST(Protocol, AssemblerRefusesGarbageAfterGoodFrames) {
  FrameAssembler assembler(k_cap);
  std::vector<std::uint8_t> stream = encode(ListModels{});
  const char garbage[] = "GET / HTTP/1.1\r\n";
  stream.insert(stream.end(), garbage, garbage + sizeof garbage);
  const std::span<std::uint8_t> space = assembler.writable();
  std::memcpy(space.data(), stream.data(), stream.size());
  assembler.commit(stream.size());
  Result<FrameScan> first = assembler.next();
  ASSERT_TRUE(first.ok());
  EXPECT_TRUE(first.value().complete);
  Result<FrameScan> second = assembler.next();
  ASSERT_FALSE(second.ok());
  EXPECT_EQ(second.error().code, ErrorCode::bad_magic);
}

TEST(Protocol, RefusalsHaveNames) {
  for (std::uint16_t c = 1; c <= 10; ++c) EXPECT_STRNE(refusal_name(Refusal(c)), "unknown") << c;
  EXPECT_STREQ(refusal_name(Refusal(999)), "unknown");
  for (std::uint8_t t = 1; t <= k_max_message_type; ++t) EXPECT_STRNE(message_type_name(MessageType(t)), "unknown");
}

TEST(Protocol, ChunkPayloadDecodesOutsideAStore) {
  std::vector<DifferentialPoint> dps(3);
  for (int i = 0; i < 3; ++i) dps[i].position = glm::vec3(float(i), 1.0f, 2.0f);
  std::vector<std::uint8_t> payload;
  encode_raw(dps, payload);
  StoreHeader header;
  header.version_minor = 3; // raw bytes alone: a 1.3 payload (1.4 appends the clip table)
  header.epsilon = 0.1;
  header.delta = 0.05;
  ChunkInfo info;
  info.dp_count = 3;
  std::vector<DifferentialPoint> out;
  ASSERT_TRUE(decode_chunk_payload(header, info, payload, out).ok());
  ASSERT_EQ(out.size(), 3u);
  EXPECT_EQ(out[2].position, dps[2].position);
  // A DP count the payload cannot hold is refused before anything is allocated for it.
  info.dp_count = 0xffffffffu;
  Status s = decode_chunk_payload(header, info, payload, out);
  EXPECT_EQ(s.error().code, ErrorCode::out_of_range);
  info.dp_count = 4;
  EXPECT_EQ(decode_chunk_payload(header, info, payload, out).error().code, ErrorCode::corrupt);
  info.dp_count = 3;
  header.codec = Codec(77);
  EXPECT_EQ(decode_chunk_payload(header, info, payload, out).error().code, ErrorCode::unknown_codec);
}

} // namespace
} // namespace dp::protocol
