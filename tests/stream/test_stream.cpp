// Server and receiver end to end on loopback: streamed equals stored, the
// view decides what comes first and what waits, concurrent clients all
// complete, and hostile clients are logged and dropped without harming anyone.
#include "stream_fixture.hpp"

#include <dp/bytes.hpp>
#include <dp/camera.hpp>
#include <dp/codec.hpp>
#include <dp/lod_select.hpp>
#include <dp/net/view_spec.hpp>
#include <dp/protocol/messages.hpp>

#include <gtest/gtest.h>

#include <algorithm>

#include <arpa/inet.h>
#include <netinet/in.h>
#include <netinet/tcp.h>
#include <sys/socket.h>
#include <sys/time.h>
#include <unistd.h>

#include <cstring>

namespace dp::stream_test {
namespace {

using namespace std::chrono_literals;
using protocol::View;

// A deliberately dumb client on a blocking socket: sends exactly what it is
// told, so a test can misbehave on purpose.
class RawClient {
public:
  explicit RawClient(std::uint16_t port) {
    fd_ = ::socket(AF_INET, SOCK_STREAM, 0);
    sockaddr_in addr{};
    addr.sin_family = AF_INET;
    addr.sin_port = htons(port);
    addr.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
    connected_ = ::connect(fd_, reinterpret_cast<sockaddr*>(&addr), sizeof addr) == 0;
    timeval tv{5, 0};
    ::setsockopt(fd_, SOL_SOCKET, SO_RCVTIMEO, &tv, sizeof tv);
  }
  ~RawClient() { close(); }
  bool connected() const { return connected_; }
  void send(std::span<const std::uint8_t> bytes) {
    if (fd_ >= 0) (void)!::send(fd_, bytes.data(), bytes.size(), MSG_NOSIGNAL);
  }
  void send(const protocol::Message& m) { send(protocol::encode(m)); }
  // Reads until one frame is complete, the peer closes, or 5 s pass.
  std::optional<protocol::Message> read_message() {
    for (;;) {
      Result<protocol::FrameScan> scan = protocol::scan_frame(buffer_, 64u << 20);
      if (!scan) return std::nullopt;
      if (scan.value().complete) {
        Result<protocol::Message> m = protocol::decode_message(scan.value().frame);
        std::optional<protocol::Message> out;
        if (m && !std::holds_alternative<protocol::Chunk>(m.value())) out = m.value();
        buffer_.erase(buffer_.begin(), buffer_.begin() + std::ptrdiff_t(scan.value().frame.frame_bytes));
        if (!out) return read_message(); // a chunk piece: skipped (it points into the buffer)
        return out;
      }
      if (read_some() <= 0) return std::nullopt;
    }
  }
  // Reads about n bytes (or until the peer closes).
  std::size_t read_bytes(std::size_t n) {
    std::size_t got = 0;
    while (got < n) {
      const long r = read_some();
      if (r <= 0) break;
      got += std::size_t(r);
    }
    return got;
  }
  // True when the server closed the connection (reads reach end of stream within 5 s).
  bool closed_by_peer() {
    std::uint8_t b[4096];
    for (;;) {
      const ssize_t r = ::recv(fd_, b, sizeof b, 0);
      if (r == 0) return true;
      if (r < 0) return errno == ECONNRESET;
    }
  }
  void close() {
    if (fd_ >= 0) ::close(fd_);
    fd_ = -1;
  }

private:
  long read_some() {
    std::uint8_t b[65536];
    const ssize_t r = ::recv(fd_, b, sizeof b, 0);
    if (r > 0) buffer_.insert(buffer_.end(), b, b + r);
    return long(r);
  }
  int fd_ = -1;
  bool connected_ = false;
  std::vector<std::uint8_t> buffer_;
};

protocol::Hello hello() { return protocol::Hello{protocol::k_protocol_major, 0, 1u << 20, "raw", "", {}}; }

View view_of(const std::string& spec, const StoreHeader& header, std::uint32_t sequence, bool prefetch) {
  View v = net::view_for_spec(spec, header, 800, 600).value();
  v.sequence = sequence;
  if (prefetch) v.flags |= protocol::k_view_prefetch;
  return v;
}

std::uint64_t store_payload_bytes(const StoreView& store) {
  std::uint64_t n = 0;
  for (const ChunkInfo& c : store.chunks()) n += c.payload_bytes;
  return n;
}

// Runs a receiver to completion with one prefetching view; returns its chunks by index.
std::vector<net::ReceivedChunk> fetch_all(std::uint16_t port, net::ReceiverOptions options = {}) {
  if (options.model.empty()) options = receiver_options(port);
  options.port = port;
  net::Receiver r(options);
  r.start();
  EXPECT_TRUE(wait_until([&] { return r.model_info().has_value() || r.state() == net::ReceiverState::failed; }))
      << r.error();
  std::vector<net::ReceivedChunk> chunks;
  if (!r.model_info()) return chunks;
  r.send_view(view_of("three-quarter", r.model_info()->header, 1, true));
  EXPECT_TRUE(wait_until([&] {
    for (net::ReceivedChunk& c : r.chunks().take()) chunks.push_back(std::move(c));
    return r.state() == net::ReceiverState::complete || r.state() == net::ReceiverState::failed;
  }));
  for (net::ReceivedChunk& c : r.chunks().take()) chunks.push_back(std::move(c));
  EXPECT_EQ(r.state(), net::ReceiverState::complete) << r.error();
  return chunks;
}

TEST(Stream, StreamedChunksEqualTheStoreByteForByte) {
  RunningServer server;
  net::ReceiverOptions options = receiver_options(server.port());
  options.keep_payloads = true;
  const std::vector<net::ReceivedChunk> chunks = fetch_all(server.port(), options);
  const StoreView& store = server.teapot().store.view();
  ASSERT_EQ(chunks.size(), store.chunks().size());
  std::vector<bool> seen(store.chunks().size(), false);
  std::vector<DifferentialPoint> local;
  for (const net::ReceivedChunk& c : chunks) {
    ASSERT_LT(c.chunk, seen.size());
    EXPECT_FALSE(seen[c.chunk]) << "chunk " << c.chunk << " arrived twice";
    seen[c.chunk] = true;
    const std::span<const std::uint8_t> stored = store.payload(c.chunk);
    ASSERT_TRUE(std::equal(c.payload.begin(), c.payload.end(), stored.begin(), stored.end())) << "chunk " << c.chunk;
    ASSERT_TRUE(dp::decode_chunk(store, c.chunk, local).ok());
    ASSERT_EQ(c.dps.size(), local.size());
    for (std::size_t i = 0; i < local.size(); ++i) ASSERT_TRUE(bitwise_equal(c.dps[i], local[i])) << c.chunk << "/" << i;
    EXPECT_EQ(c.info.checksum, store.chunks()[c.chunk].checksum);
  }
  // The session ends when the server has read the client's Bye.
  EXPECT_TRUE(wait_until([&] { return server.log.count_containing("ended:") == 1; })) << server.log.joined();
  EXPECT_EQ(server.log.count_containing("ended: client bye: complete"), 1u) << server.log.joined();
}

TEST(Stream, CloseUpSendsOnlyWhatItSeesThenALaterViewBringsTheRest) {
  RunningServer server;
  const StoreView& store = server.teapot().store.view();
  net::Receiver r(receiver_options(server.port()));
  r.start();
  ASSERT_TRUE(wait_until([&] { return r.model_info().has_value(); })) << r.error();
  const View close_up = view_of("front@0.2", r.model_info()->header, 1, false);
  r.send_view(close_up);
  ASSERT_TRUE(wait_until([&] { return !r.stats().views_done.empty(); })) << r.error();
  const net::ViewDoneRecord first = r.stats().views_done.front();
  std::vector<net::ReceivedChunk> chunks = r.chunks().take();
  ASSERT_EQ(chunks.size(), first.chunks_held);
  EXPECT_GT(first.chunks_held, 0u);
  EXPECT_LT(first.chunks_held, store.chunks().size());
  EXPECT_LT(first.bytes_received, store_payload_bytes(store));
  // Nothing that was sent lies outside the close-up's frustum or faces away from it.
  const Frustum frustum = make_frustum(close_up.camera);
  for (const net::ReceivedChunk& c : chunks) {
    const glm::dvec3 lo(c.info.bounds_min), hi(c.info.bounds_max);
    EXPECT_FALSE(box_outside_frustum(frustum, lo, hi)) << "chunk " << c.chunk;
    EXPECT_FALSE(cone_faces_away(lo, hi, glm::dvec3(c.info.cone_axis), c.info.cone_cos, close_up.camera.eye));
  }
  // Nothing more arrives while the view stays: the same view again is answered by its ViewDone
  // with no chunk before it (one ordered connection, so a chunk sent would come first). A sleep
  // here could pass on a server that was merely slow.
  r.send_view(view_of("front@0.2", r.model_info()->header, 2, false));
  ASSERT_TRUE(wait_until([&] { return r.stats().views_done.size() == 2; })) << r.error();
  EXPECT_EQ(r.stats().views_done[1].sequence, 2u);
  EXPECT_EQ(r.stats().views_done[1].chunks_held, first.chunks_held);
  EXPECT_TRUE(r.chunks().take().empty());
  EXPECT_EQ(r.state(), net::ReceiverState::streaming);

  // Turning to the back, prefetching the rest, completes the model, each chunk once.
  r.send_view(view_of("back", r.model_info()->header, 3, true));
  ASSERT_TRUE(wait_until([&] {
    for (net::ReceivedChunk& c : r.chunks().take()) chunks.push_back(std::move(c));
    return r.state() == net::ReceiverState::complete;
  })) << r.error();
  EXPECT_EQ(chunks.size(), store.chunks().size());
  std::vector<bool> seen(store.chunks().size(), false);
  for (const net::ReceivedChunk& c : chunks) {
    EXPECT_FALSE(seen[c.chunk]);
    seen[c.chunk] = true;
  }
}

TEST(Stream, ArrivesInTheSelectionsFetchOrder) {
  RunningServer server;
  net::Receiver r(receiver_options(server.port()));
  r.start();
  ASSERT_TRUE(wait_until([&] { return r.model_info().has_value(); })) << r.error();
  const View v = view_of("three-quarter", r.model_info()->header, 1, false);
  r.send_view(v);
  std::vector<net::ReceivedChunk> chunks;
  ASSERT_TRUE(wait_until([&] {
    for (net::ReceivedChunk& c : r.chunks().take()) chunks.push_back(std::move(c));
    return !r.stats().views_done.empty() && r.stats().chunks_held == chunks.size();
  }));
  ASSERT_GT(chunks.size(), 2u);
  // The server's order is the order of arrival; decoding on several threads
  // may queue them otherwise.
  std::sort(chunks.begin(), chunks.end(), [](const auto& a, const auto& b) { return a.arrival < b.arrival; });
  for (std::size_t i = 0; i < chunks.size(); ++i) ASSERT_EQ(chunks[i].arrival, i) << "arrivals count 0, 1, ...";
  // The server sends dp::select_nodes' fetch order for the view, and nothing else.
  const std::vector<ChunkInfo> table = r.model_info()->chunks;
  const Selection selection = select_nodes(table, v.camera, v.viewport_height, {v.error_budget_pixels});
  ASSERT_EQ(chunks.size(), selection.fetch.size());
  for (std::size_t i = 0; i < chunks.size(); ++i) EXPECT_EQ(chunks[i].chunk, selection.fetch[i]) << i;
}

TEST(Stream, SixteenConcurrentClientsAllComplete) {
  RunningServer server;
  const StoreView& store = server.teapot().store.view();
  std::vector<std::vector<net::ReceivedChunk>> results(16);
  std::vector<std::thread> threads;
  for (std::size_t i = 0; i < results.size(); ++i)
    threads.emplace_back([&, i] {
      net::ReceiverOptions options = receiver_options(server.port());
      options.keep_payloads = true;
      results[i] = fetch_all(server.port(), options);
    });
  for (std::thread& t : threads) t.join();
  for (const auto& chunks : results) {
    ASSERT_EQ(chunks.size(), store.chunks().size());
    for (const net::ReceivedChunk& c : chunks) EXPECT_EQ(checksum64(c.payload), store.chunks()[c.chunk].checksum);
  }
  EXPECT_TRUE(wait_until([&] { return server.log.count_containing("ended:") == 16; })) << server.log.joined();
  EXPECT_EQ(server.log.count_containing("ended: client bye: complete"), 16u) << server.log.joined();
}

TEST(Stream, HostileClientsAreLoggedAndDroppedWhileOthersComplete) {
  server::Limits limits;
  limits.idle_timeout = 400ms;
  limits.max_in_flight_bytes = 64 * 1024;
  limits.max_piece_bytes = 16 * 1024;
  RunningServer server(limits);

  RawClient garbage(server.port());
  RawClient huge(server.port());
  RawClient half(server.port());
  RawClient quitter(server.port());
  RawClient stalled(server.port()); // asks for everything, never reads
  ASSERT_TRUE(garbage.connected() && huge.connected() && half.connected() && quitter.connected() &&
              stalled.connected());

  const char junk[] = "GET / HTTP/1.1\r\nHost: x\r\n\r\n";
  garbage.send(std::span(reinterpret_cast<const std::uint8_t*>(junk), sizeof junk - 1));

  std::vector<std::uint8_t> header = protocol::encode(protocol::Bye{"x"});
  header.resize(protocol::k_frame_header_bytes);
  const std::uint32_t length = 0xfffffff0u;
  std::memcpy(header.data() + 8, &length, 4);
  huge.send(header);

  const std::vector<std::uint8_t> hello_frame = protocol::encode(hello());
  half.send(std::span(hello_frame).first(hello_frame.size() / 2));

  const StoreHeader& model = server.teapot().store.view().header();
  for (RawClient* c : {&quitter, &stalled}) {
    c->send(hello());
    c->send(protocol::OpenModel{"teapot", {}});
    c->send(view_of("three-quarter", model, 1, true));
  }
  // The quitter takes a little of the stream, then hangs up in the middle of a chunk.
  EXPECT_GT(quitter.read_bytes(20000), 0u);
  quitter.close();

  // Meanwhile honest clients stream the whole model.
  std::vector<std::vector<net::ReceivedChunk>> results(4);
  std::vector<std::thread> threads;
  for (auto& r : results) threads.emplace_back([&] { r = fetch_all(server.port()); });
  for (std::thread& t : threads) t.join();
  for (const auto& r : results) EXPECT_EQ(r.size(), server.teapot().chunks().size());

  // The bad ones were told why, then closed.
  const std::optional<protocol::Message> g = garbage.read_message();
  ASSERT_TRUE(g && std::holds_alternative<protocol::ErrorMessage>(*g));
  EXPECT_EQ(std::get<protocol::ErrorMessage>(*g).code, protocol::Refusal::bad_frame);
  EXPECT_TRUE(garbage.closed_by_peer());
  const std::optional<protocol::Message> h = huge.read_message();
  ASSERT_TRUE(h && std::holds_alternative<protocol::ErrorMessage>(*h));
  EXPECT_NE(std::get<protocol::ErrorMessage>(*h).text.find("too_large"), std::string::npos);
  EXPECT_TRUE(huge.closed_by_peer());
  EXPECT_TRUE(half.closed_by_peer()); // after the idle timeout
  ASSERT_TRUE(wait_until([&] { return server.log.count_containing("ended:") >= 9; }, 10000ms)) << server.log.joined();

  server.stop();
  EXPECT_EQ(server.log.count_containing("ended: bad_frame: bad_magic"), 1u) << server.log.joined();
  EXPECT_EQ(server.log.count_containing("ended: bad_frame: too_large"), 1u) << server.log.joined();
  EXPECT_EQ(server.log.count_containing("ended: idle timeout"), 2u) << server.log.joined(); // half, stalled
  EXPECT_EQ(server.log.count_containing("ended: client bye: complete"), 4u) << server.log.joined();
  // The quitter's end is logged whichever way the kernel reported it.
  EXPECT_EQ(server.log.count_containing("ended: client closed the connection") +
                server.log.count_containing("ended: write error") + server.log.count_containing("ended: read error"),
            1u)
      << server.log.joined();
}

// The next major version, and the previous one (1.x: ModelInfo without the origin).
TEST(Stream, AnotherMajorVersionGetsAnErrorItCanPrint) {
  RunningServer server;
  for (std::uint16_t major : {std::uint16_t(protocol::k_protocol_major + 1), std::uint16_t(protocol::k_protocol_major - 1)}) {
    RawClient c(server.port());
    c.send(protocol::Hello{major, 0, 1u << 20, "other", "", {}});
    const std::optional<protocol::Message> m = c.read_message();
    ASSERT_TRUE(m && std::holds_alternative<protocol::ErrorMessage>(*m)) << major;
    EXPECT_EQ(std::get<protocol::ErrorMessage>(*m).code, protocol::Refusal::unsupported_version);
    EXPECT_NE(std::get<protocol::ErrorMessage>(*m).text.find("protocol " + std::to_string(major) + ".0"),
              std::string::npos);
    EXPECT_TRUE(c.closed_by_peer());
  }
}

// A server with an access token answers a Hello without it, or with another,
// by an Error naming the refusal and nothing else: no Welcome, no model name,
// no ModelInfo, however much the client pipelined after its Hello.
TEST(Stream, WithoutTheRightTokenNothingOfTheCatalog) {
  RunningServer server({}, 0, 2, teapot_store_path(), "right-T0ken");
  for (const std::string& token : {std::string(), std::string("wrong-T0ken"), std::string("right-T0ke")}) {
    RawClient c(server.port());
    c.send(protocol::Hello{protocol::k_protocol_major, 0, 1u << 20, "raw", token, {}});
    c.send(protocol::ListModels{});
    c.send(protocol::OpenModel{"teapot", {}});
    const std::optional<protocol::Message> m = c.read_message();
    ASSERT_TRUE(m && std::holds_alternative<protocol::ErrorMessage>(*m)) << token;
    const protocol::ErrorMessage& e = std::get<protocol::ErrorMessage>(*m);
    EXPECT_EQ(e.code, protocol::Refusal::unauthorized);
    EXPECT_NE(e.text.find(token.empty() ? "needs an access token" : "wrong access token"), std::string::npos) << e.text;
    EXPECT_FALSE(c.read_message().has_value()) << "a frame after the refusal";
  }
  RawClient right(server.port());
  right.send(protocol::Hello{protocol::k_protocol_major, 0, 1u << 20, "raw", "right-T0ken", {}});
  right.send(protocol::ListModels{});
  ASSERT_TRUE(std::holds_alternative<protocol::Welcome>(*right.read_message()));
  const std::optional<protocol::Message> list = right.read_message();
  ASSERT_TRUE(list && std::holds_alternative<protocol::ModelList>(*list));
  right.close();

  net::ReceiverOptions with = receiver_options(server.port());
  with.token = "right-T0ken";
  EXPECT_EQ(fetch_all(server.port(), with).size(), 32u);
  net::ReceiverOptions without = receiver_options(server.port());
  net::Receiver r(without);
  r.start();
  ASSERT_TRUE(wait_until([&] { return r.state() == net::ReceiverState::failed; }));
  EXPECT_NE(r.error().find("unauthorized"), std::string::npos) << r.error();
  EXPECT_FALSE(r.model_info().has_value());
  const std::string log = server.log.joined();
  EXPECT_EQ(log.find("T0ken"), std::string::npos) << log;
  EXPECT_GE(server.log.count_containing("unauthorized"), 4u) << log;
}

TEST(Stream, MessagesOutOfOrderAreRefused) {
  RunningServer server;
  RawClient before_hello(server.port());
  before_hello.send(protocol::ListModels{});
  std::optional<protocol::Message> m = before_hello.read_message();
  ASSERT_TRUE(m && std::holds_alternative<protocol::ErrorMessage>(*m));
  EXPECT_EQ(std::get<protocol::ErrorMessage>(*m).code, protocol::Refusal::unexpected_message);

  RawClient view_before_open(server.port());
  view_before_open.send(hello());
  view_before_open.send(view_of("front", server.teapot().store.view().header(), 1, false));
  m = view_before_open.read_message();
  ASSERT_TRUE(m && std::holds_alternative<protocol::Welcome>(*m));
  m = view_before_open.read_message();
  ASSERT_TRUE(m && std::holds_alternative<protocol::ErrorMessage>(*m));
  EXPECT_EQ(std::get<protocol::ErrorMessage>(*m).code, protocol::Refusal::unexpected_message);
}

TEST(Stream, CatalogListsModelsAndUnknownNamesAreRefused) {
  RunningServer server;
  RawClient c(server.port());
  c.send(hello());
  c.send(protocol::ListModels{});
  c.send(protocol::OpenModel{"../teapot.dps", {}});
  ASSERT_TRUE(std::holds_alternative<protocol::Welcome>(*c.read_message()));
  const std::optional<protocol::Message> list = c.read_message();
  ASSERT_TRUE(list && std::holds_alternative<protocol::ModelList>(*list));
  const protocol::ModelList& models = std::get<protocol::ModelList>(*list);
  ASSERT_EQ(models.models.size(), 1u);
  EXPECT_EQ(models.models[0].name, "teapot");
  EXPECT_EQ(models.models[0].chunk_count, 32u);
  EXPECT_EQ(models.models[0].dp_count, 32u * 30 * 30);
  const std::optional<protocol::Message> refused = c.read_message();
  ASSERT_TRUE(refused && std::holds_alternative<protocol::ErrorMessage>(*refused));
  EXPECT_EQ(std::get<protocol::ErrorMessage>(*refused).code, protocol::Refusal::unknown_model);

  net::Receiver r(receiver_options(server.port(), "kettle"));
  r.start();
  ASSERT_TRUE(wait_until([&] { return r.state() == net::ReceiverState::failed; }));
  EXPECT_NE(r.error().find("unknown_model"), std::string::npos) << r.error();
}

TEST(Stream, SessionsOverTheLimitAreRefused) {
  server::Limits limits;
  limits.max_sessions = 2;
  RunningServer server(limits);
  RawClient a(server.port()), b(server.port());
  a.send(hello());
  b.send(hello());
  ASSERT_TRUE(std::holds_alternative<protocol::Welcome>(*a.read_message()));
  ASSERT_TRUE(std::holds_alternative<protocol::Welcome>(*b.read_message()));
  net::Receiver r(receiver_options(server.port()));
  r.start();
  ASSERT_TRUE(wait_until([&] { return r.state() == net::ReceiverState::failed; }));
  EXPECT_NE(r.error().find("too_many_sessions"), std::string::npos) << r.error();
}

TEST(Stream, ReconnectAsksOnlyForMissingChunks) {
  const StoreView* store = nullptr;
  std::uint16_t port = 0;
  auto first = std::make_unique<RunningServer>();
  port = first->port();
  store = &first->teapot().store.view();
  const std::size_t chunk_count = store->chunks().size();

  net::ReceiverOptions options = receiver_options(port);
  options.reconnect = true;
  options.backoff_initial = 50ms;
  net::Receiver r(options);
  r.start();
  ASSERT_TRUE(wait_until([&] { return r.model_info().has_value(); })) << r.error();
  const StoreHeader header = r.model_info()->header;
  r.send_view(view_of("front@0.2", header, 1, false));
  ASSERT_TRUE(wait_until([&] { return !r.stats().views_done.empty(); })) << r.error();
  const std::uint32_t held = r.stats().chunks_held;
  ASSERT_GT(held, 0u);
  ASSERT_LT(held, chunk_count);

  // The server goes away; another comes up on the same port.
  first.reset();
  RunningServer second(server::Limits{}, port);
  r.send_view(view_of("back", header, 2, true));
  ASSERT_TRUE(wait_until([&] { return r.state() == net::ReceiverState::complete; })) << r.error();
  const net::ReceiverStats stats = r.stats();
  EXPECT_EQ(stats.chunks_held, chunk_count);
  EXPECT_EQ(stats.connections, 2u);
  ASSERT_FALSE(stats.losses.empty());
  EXPECT_TRUE(wait_until([&] { return second.log.count_containing("ended:") == 1; })) << second.log.joined();
  // The second session sent exactly the chunks the first had not.
  EXPECT_EQ(second.log.count_containing("chunks " + std::to_string(chunk_count - held) + " "), 1u)
      << second.log.joined();
}

TEST(Stream, StopTellsConnectedClientsAndReturns) {
  auto server = std::make_unique<RunningServer>();
  RawClient c(server->port());
  c.send(hello());
  ASSERT_TRUE(std::holds_alternative<protocol::Welcome>(*c.read_message()));
  server->stop();
  const std::optional<protocol::Message> m = c.read_message();
  ASSERT_TRUE(m && std::holds_alternative<protocol::ErrorMessage>(*m));
  EXPECT_EQ(std::get<protocol::ErrorMessage>(*m).code, protocol::Refusal::shutting_down);
  EXPECT_EQ(server->log.count_containing("ended: shutting_down"), 1u) << server->log.joined();
}

} // namespace


// A chunk damaged on disk (one payload byte flipped in a copy of the store)
// is refused by the server with a logged error and never sent; every other
// chunk still arrives, and the server goes on serving later sessions.
TEST(Stream, DamagedChunkIsRefusedAndTheRestStreams) {
  Store original = Store::open(teapot_store_path()).value();
  std::vector<std::uint8_t> bytes(original.view().bytes().begin(), original.view().bytes().end());
  const std::uint32_t damaged = 5;
  const ChunkInfo& info = original.view().chunks()[damaged];
  bytes[info.payload_offset + info.payload_bytes / 2] ^= 0x40;
  const std::string path = teapot_store_path() + ".damaged.dps";
  ASSERT_TRUE(write_file_atomic(path, bytes).ok());
  {
    RunningServer server({}, 0, 2, path);
    for (int session = 1; session <= 2; ++session) {
      net::Receiver r(receiver_options(server.port()));
      r.start();
      ASSERT_TRUE(wait_until([&] { return r.model_info().has_value() || r.state() == net::ReceiverState::failed; }))
          << r.error();
      ASSERT_TRUE(r.model_info().has_value()) << r.error();
      const View view = view_of("three-quarter", r.model_info()->header, 1, true);
      // The view needs the damaged chunk (in the frustum, facing the eye), so ViewDone waits on its refusal.
      const glm::dvec3 lo(info.bounds_min), hi(info.bounds_max);
      ASSERT_FALSE(box_outside_frustum(make_frustum(view.camera), lo, hi));
      ASSERT_FALSE(cone_faces_away(lo, hi, glm::dvec3(info.cone_axis), info.cone_cos, view.camera.eye));
      r.send_view(view);
      std::vector<bool> seen(original.view().chunks().size(), false);
      // ViewDone still comes: the damaged chunk was handed out (and refused), not left waiting.
      EXPECT_TRUE(wait_until([&] {
        for (net::ReceivedChunk& c : r.chunks().take()) seen[c.chunk] = true;
        return r.stats().chunks_held + 1 == seen.size() &&
               server.log.count_containing("not sent") == std::size_t(session);
      })) << server.log.joined();
      for (net::ReceivedChunk& c : r.chunks().take()) seen[c.chunk] = true;
      ASSERT_TRUE(wait_until([&] { return !r.stats().views_done.empty(); })) << "no ViewDone: " << r.error();
      const net::ViewDoneRecord done = r.stats().views_done.front();
      EXPECT_EQ(done.sequence, 1u);
      EXPECT_GT(done.chunks_held, 0u); // the needed chunks (ViewDone comes before the prefetched rest)
      EXPECT_LE(done.chunks_held, seen.size() - 1);
      EXPECT_EQ(r.stats().views_done.size(), 1u);
      EXPECT_FALSE(seen[damaged]);
      EXPECT_EQ(std::count(seen.begin(), seen.end(), true), std::ptrdiff_t(seen.size() - 1));
      EXPECT_NE(r.state(), net::ReceiverState::failed) << r.error();
      r.stop();
    }
    EXPECT_EQ(server.log.count_containing("chunk 5 (patch 5): payload checksum mismatch, not sent"), 2u)
        << server.log.joined();
  }
  std::filesystem::remove(path);
}

} // namespace dp::stream_test
