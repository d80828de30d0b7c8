// libFuzzer target for the server's session state machine
// (server/session_machine.hpp): the bytes a client sends, against a catalog
// of one small store with one damaged chunk. The session must never crash,
// answer only with frames that decode, stop answering once a reply ends it,
// send each chunk at most once (again only after the client said it dropped
// it) in contiguous pieces no larger than it
// negotiated, and buffer no more than one frame under the cap plus one read.
//
// Input: byte 0 picks the read sizes (1 + its low 6 bits, times 61) and the
// mode. Bit 7 clear: the rest is a list of messages, each one type byte, a
// 16-bit little-endian length and that many payload bytes, framed with a
// valid checksum so they reach the message decoders and the handler. Bit 7
// set: the rest is the raw byte stream.
#include "session_machine.hpp"

#include <dp/model_io.hpp>
#include <dp/protocol/frame.hpp>
#include <dp/protocol/messages.hpp>
#include <dp/sampling.hpp>
#include <dp/store_builder.hpp>

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <unistd.h>
#include <vector>

namespace {

using namespace dp;
using namespace dp::server;

constexpr std::uint32_t k_fuzz_frame_cap = 1u << 16;

[[noreturn]] void fail(const char* what) {
  std::fprintf(stderr, "fuzz_session: %s\n", what);
  std::abort();
}

// The catalog every input runs against: sphere8, raw codec, chunks of 8,928
// bytes (so they go out in several pieces), one payload byte flipped after
// the store was sealed (the server must skip that chunk, never send it).
struct Fixture {
  Catalog catalog;
  Limits limits;
  RequestHandler handler;
  Fixture(Catalog c, Limits l) : catalog(std::move(c)), limits(l), handler(catalog, limits) {}
};

Fixture make_fixture() {
  SamplingParams params;
  params.grid = 12;
  Result<SampledModel> sampled = sample_model(builtin_model("sphere8").value(), params);
  if (!sampled) fail("sampling failed");
  Result<StoreContents> contents = build_store_contents(sampled.value(), "sphere8", Codec::raw);
  if (!contents) fail("store contents failed");
  Result<std::vector<std::uint8_t>> bytes = serialize_store(contents.value());
  if (!bytes) fail("serialize failed");
  std::vector<std::uint8_t>& file = bytes.value();
  const std::size_t damaged = k_store_header_bytes + contents.value().chunks.size() * k_store_chunk_entry_bytes +
                              contents.value().payloads[0].size() + 5;
  file.at(damaged) ^= 0x40;
  char path[] = "/tmp/fuzz_session_XXXXXX";
  const int fd = mkstemp(path);
  if (fd < 0 || write(fd, file.data(), file.size()) != ssize_t(file.size())) fail("cannot write the store");
  close(fd);
  Result<Store> store = Store::open(path);
  unlink(path); // the mapping outlives the name
  if (!store) fail("cannot open the store");
  std::vector<std::pair<std::string, Store>> stores;
  stores.emplace_back(path, std::move(store.value()));
  Result<Catalog> catalog = Catalog::from_stores(std::move(stores), [](const std::string&) {});
  if (!catalog) fail("no catalog");
  Limits limits;
  limits.max_frame_bytes = k_fuzz_frame_cap;
  limits.max_piece_bytes = 4096;
  return Fixture(std::move(catalog.value()), limits);
}

void check_frame(std::span<const std::uint8_t> bytes) {
  Result<protocol::FrameView> frame = protocol::decode_frame(bytes, 1u << 30);
  if (!frame) fail("the server sent a frame that does not decode");
  if (!protocol::decode_message(frame.value())) fail("the server sent a message that does not decode");
}

} // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static Fixture fixture = make_fixture();
  if (size == 0) return 0;
  const std::size_t step = (1 + (data[0] & 0x3F)) * 61;
  std::vector<std::uint8_t> stream;
  if (data[0] & 0x80) {
    stream.assign(data + 1, data + size);
  } else {
    for (std::size_t pos = 1; pos + 3 <= size;) {
      const std::size_t n = std::min<std::size_t>(data[pos + 1] | data[pos + 2] << 8, size - pos - 3);
      protocol::append_frame(protocol::MessageType(data[pos]), std::span(data + pos + 3, n), stream);
      pos += 3 + n;
    }
  }

  SessionMachine machine(fixture.handler, fixture.limits);
  const std::size_t chunk_count = fixture.catalog.find("sphere8")->chunks().size();
  std::vector<std::uint64_t> sent_bytes(chunk_count, 0); // per chunk, of pieces sent so far
  std::vector<bool> done(chunk_count, false);
  for (std::size_t pos = 0; pos < stream.size() && !machine.ended();) {
    const std::span<std::uint8_t> space = machine.writable();
    if (space.size() > k_fuzz_frame_cap + 2 * protocol::k_frame_overhead_bytes + 64 * 1024)
      fail("the read buffer grew past one frame and one read");
    const std::size_t n = std::min({space.size(), step, stream.size() - pos});
    std::memcpy(space.data(), stream.data() + pos, n);
    pos += n;
    Reply reply;
    machine.received(n, reply);
    for (const SharedFrame& f : reply.frames) check_frame(*f);
    if (reply.end && !machine.ended()) fail("a reply ended the session but the machine goes on");
    // A chunk the client said it dropped (protocol 4.1) may be sent again, from its start.
    if (const auto& scheduler = machine.session().scheduler)
      for (std::uint32_t c = 0; c < chunk_count; ++c)
        if (done[c] && !scheduler->sent(c)) done[c] = false, sent_bytes[c] = 0;
    for (;;) {
      Output out = machine.next_output();
      if (std::holds_alternative<std::monostate>(out)) break;
      if (const SharedFrame* f = std::get_if<SharedFrame>(&out)) {
        check_frame(**f);
      } else if (const ChunkPiece* p = std::get_if<ChunkPiece>(&out)) {
        if (p->chunk >= chunk_count || done[p->chunk]) fail("a chunk was sent twice");
        if (p->offset != sent_bytes[p->chunk] || p->bytes.size() > machine.session().piece_bytes)
          fail("chunk pieces out of order or over the negotiated size");
        sent_bytes[p->chunk] += p->bytes.size();
        if (p->last != (sent_bytes[p->chunk] == p->total_bytes)) fail("last piece flag wrong");
        done[p->chunk] = p->last;
        if (p->chunk == 1) fail("the damaged chunk was sent");
      }
    }
  }
  if (machine.ended() && !std::holds_alternative<std::monostate>(machine.next_output()))
    fail("an ended session still sends");
  return 0;
}
