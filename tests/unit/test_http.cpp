// The pieces of the HTTP source that need no server: reading a response's
// headers and judging it against the range asked for (http_response.hpp),
// grouping nodes into ranges (range_plan.hpp), and the store index read from
// a file's first bytes (parse_store_index), which must agree with
// StoreView::parse and refuse what it refuses. Against a real nginx:
// tests/stream/test_http.sh.
#include "../lib/error_code.hpp"
#include <dp/model_io.hpp>
#include <dp/net/http_response.hpp>
#include <dp/net/range_plan.hpp>
#include <dp/sampling.hpp>
#include <dp/store.hpp>
#include <dp/store_builder.hpp>

#include <gtest/gtest.h>

namespace dp::net {
namespace {

TEST(HttpResponse, ParsesStatusRangeAndValidators) {
  const Result<HttpResponse> r = parse_http_response("HTTP/1.1 206 Partial Content\r\nContent-Length: 256\r\n"
                                                     "etag: \"6b2-10a2c\"\r\nLast-Modified: Thu, 17 Dec 2026 14:13:07 GMT\r\n"
                                                     "Content-Range: bytes 0-255/68140\r\n\r\n");
  ASSERT_TRUE(r.ok()) << r.error().describe();
  EXPECT_EQ(r.value().status, 206);
  ASSERT_TRUE(r.value().content_range);
  EXPECT_EQ(r.value().content_range->first, 0u);
  EXPECT_EQ(r.value().content_range->last, 255u);
  EXPECT_EQ(r.value().content_range->total, 68140u);
  EXPECT_EQ(r.value().etag, "\"6b2-10a2c\"");
  EXPECT_EQ(r.value().last_modified, "Thu, 17 Dec 2026 14:13:07 GMT");
  EXPECT_EQ(check_range_response(r.value(), 0, 255, std::nullopt).verdict, RangeVerdict::ok);
  EXPECT_EQ(check_range_response(r.value(), 0, 255, 68140).verdict, RangeVerdict::ok);
}

TEST(HttpResponse, TheLastOfSeveralBlocksCounts) {
  const Result<HttpResponse> r = parse_http_response("HTTP/1.1 100 Continue\r\n\r\nHTTP/2 503\r\n\r\n");
  ASSERT_TRUE(r.ok());
  EXPECT_EQ(r.value().status, 503);
  const RangeCheck c = check_range_response(r.value(), 0, 9, std::nullopt);
  EXPECT_EQ(c.verdict, RangeVerdict::retry);
  EXPECT_NE(c.message.find("503 Service Unavailable"), std::string::npos);
}

TEST(HttpResponse, RefusesMalformedHeaders) {
  for (const char* text : {"", "hello\r\n", "HTTP/1.1 20 OK\r\n", "HTTP/1.1 206\r\nContent-Range: bytes 5-4/10\r\n",
                           "HTTP/1.1 206\r\nContent-Range: bytes 0-9/*\r\n", "HTTP/1.1 206\r\nContent-Range: bytes 0-10/10\r\n",
                           "HTTP/1.1 200\r\nContent-Length: -1\r\n", "HTTP/1.1 200\r\nno colon\r\n",
                           "HTTP/1.1 206\r\nContent-Range: bytes 0-1/99999999999999999999\r\n"})
    EXPECT_FALSE(parse_http_response(text).ok()) << text;
  EXPECT_EQ(test::error_code(parse_http_response(std::string(k_max_http_header_bytes + 1, 'x'))), ErrorCode::too_large);
}

TEST(HttpResponse, JudgesAnswersToARange) {
  HttpResponse r;
  r.status = 200;
  r.content_length = 68140;
  RangeCheck c = check_range_response(r, 0, 16383, std::nullopt);
  EXPECT_EQ(c.verdict, RangeVerdict::range_ignored);
  EXPECT_NE(c.message.find("ignores Range"), std::string::npos);
  r.status = 401;
  c = check_range_response(r, 0, 9, std::nullopt);
  EXPECT_EQ(c.verdict, RangeVerdict::refused);
  EXPECT_NE(c.message.find("401 Unauthorized"), std::string::npos);
  r.status = 403;
  EXPECT_NE(check_range_response(r, 0, 9, std::nullopt).message.find("403 Forbidden"), std::string::npos);
  r.status = 206;
  EXPECT_EQ(check_range_response(r, 0, 9, std::nullopt).verdict, RangeVerdict::refused); // no Content-Range
  r.content_range = ContentRange{0, 9, 100};
  r.content_length = 10;
  EXPECT_EQ(check_range_response(r, 0, 9, 100).verdict, RangeVerdict::ok);
  EXPECT_EQ(check_range_response(r, 0, 19, 100).verdict, RangeVerdict::refused); // other bytes than asked
  EXPECT_EQ(check_range_response(r, 0, 9, 101).verdict, RangeVerdict::refused);  // the file's size changed
  // Asked past the end: cut at the end of the file.
  r.content_range = ContentRange{0, 99, 100};
  r.content_length = 100;
  EXPECT_EQ(check_range_response(r, 0, 16383, std::nullopt).verdict, RangeVerdict::ok);
  r.content_length = 99;
  EXPECT_EQ(check_range_response(r, 0, 16383, std::nullopt).verdict, RangeVerdict::refused);
}

TEST(HttpResponse, NamesAChangedFile) {
  HttpResponse a, b;
  a.etag = b.etag = "\"1\"";
  a.last_modified = b.last_modified = "Mon";
  EXPECT_FALSE(file_changed(a, b));
  b.etag = "\"2\"";
  EXPECT_NE(file_changed(a, b).value_or("").find("ETag \"2\", was \"1\""), std::string::npos);
  b.etag.clear(); // not sent: not compared
  EXPECT_FALSE(file_changed(a, b));
  b.last_modified = "Tue";
  EXPECT_TRUE(file_changed(a, b));
}

std::vector<ChunkInfo> table(std::initializer_list<std::uint64_t> sizes) {
  std::vector<ChunkInfo> t;
  std::uint64_t offset = 1000;
  for (std::uint64_t s : sizes) {
    ChunkInfo c;
    c.payload_offset = offset;
    c.payload_bytes = s;
    offset += s;
    t.push_back(c);
  }
  return t;
}

TEST(RangePlan, CoalescesWantedNeighboursInOrder) {
  const std::vector<ChunkInfo> t = table({10, 20, 30, 40, 50});
  std::vector<std::uint8_t> wanted = {1, 1, 0, 1, 1};
  const std::vector<std::uint32_t> order = {3, 0, 1, 4};
  std::size_t cursor = 0;
  std::optional<ChunkRange> r = next_range(t, order, wanted, cursor, 1000);
  ASSERT_TRUE(r);
  EXPECT_EQ(r->first, 3u); // the most wanted first, with its wanted neighbour after it
  EXPECT_EQ(r->end, 5u);
  EXPECT_EQ(r->offset, t[3].payload_offset);
  EXPECT_EQ(r->bytes, 90u);
  wanted[3] = wanted[4] = 0;
  r = next_range(t, order, wanted, cursor, 1000);
  ASSERT_TRUE(r);
  EXPECT_EQ(r->first, 0u);
  EXPECT_EQ(r->end, 2u);
  wanted[0] = wanted[1] = 0;
  EXPECT_FALSE(next_range(t, order, wanted, cursor, 1000));
}

TEST(RangePlan, StaysWithinTheCapButTakesABigNodeWhole) {
  const std::vector<ChunkInfo> t = table({10, 20, 500, 40});
  const std::vector<std::uint8_t> wanted = {1, 1, 1, 1};
  const std::vector<std::uint32_t> order = {1, 2};
  std::size_t cursor = 0;
  std::optional<ChunkRange> r = next_range(t, order, wanted, cursor, 35);
  ASSERT_TRUE(r);
  EXPECT_EQ(r->first, 0u); // 20, then backwards 10: 30 <= 35; 500 would not fit
  EXPECT_EQ(r->end, 2u);
  r = next_range(t, order, wanted, cursor, 35);
  ASSERT_TRUE(r);
  EXPECT_EQ(r->first, 2u);
  EXPECT_EQ(r->end, 3u);
  EXPECT_EQ(r->bytes, 500u);
}

TEST(StoreIndex, AgreesWithTheWholeFileParse) {
  SamplingParams sp;
  sp.grid = 8;
  const SampledModel s = sample_model(builtin_model("teapot").value(), sp).value();
  const std::vector<std::uint8_t> bytes = serialize_store(build_store_contents(s, "teapot", Codec::raw).value()).value();
  const StoreView view = StoreView::parse(bytes, "t").value();
  const Result<std::uint64_t> need = store_index_bytes(std::span(bytes).first(k_store_header_bytes), "t");
  ASSERT_TRUE(need.ok());
  EXPECT_EQ(need.value(), k_store_header_bytes + view.chunks().size() * k_store_chunk_entry_bytes);
  const Result<StoreIndex> index = parse_store_index(std::span(bytes).first(need.value()), bytes.size(), "t");
  ASSERT_TRUE(index.ok()) << index.error().describe();
  EXPECT_EQ(index.value().chunks.size(), view.chunks().size());
  EXPECT_EQ(index.value().payloads_end, bytes.size());
  EXPECT_EQ(index.value().header.dp_count, view.header().dp_count);
  for (std::size_t i = 0; i < view.chunks().size(); ++i) {
    EXPECT_EQ(index.value().chunks[i].payload_offset, view.chunks()[i].payload_offset);
    EXPECT_EQ(index.value().chunks[i].checksum, view.chunks()[i].checksum);
  }
  // Too few bytes for the table, a file too short for the payloads, a damaged header: named errors.
  EXPECT_EQ(test::error_code(parse_store_index(std::span(bytes).first(need.value() - 1), bytes.size(), "t")),
            ErrorCode::truncated);
  EXPECT_EQ(test::error_code(parse_store_index(std::span(bytes).first(need.value()), bytes.size() - 1, "t")),
            ErrorCode::truncated);
  std::vector<std::uint8_t> damaged(bytes.begin(), bytes.begin() + std::ptrdiff_t(need.value()));
  damaged[20] ^= 1;
  EXPECT_EQ(test::error_code(store_index_bytes(damaged, "t")), ErrorCode::checksum_mismatch);
  EXPECT_EQ(test::error_code(store_index_bytes(std::span(bytes).first(100), "t")), ErrorCode::truncated);
}

} // namespace
} // namespace dp::net
