// The dpstream wire messages (protocol 4.2) and their payload encodings.
// 2.0 added the store origin to ModelInfo (a 1.x peer would misread it, hence
// the major bump) and says the View camera is in the model's frame; 3.0 the
// node hierarchy's fields in ModelInfo; 4.0 the access token in Hello (a 3.x
// server refuses a 4.0 Hello as a bad frame, its decoder taking the token for
// bytes after the last field; from 4.0 on a Hello of another major version is
// read up to its agent, so later versions get unsupported_version); 4.1 the
// Dropped message (a client sends it only to a server whose Welcome says
// minor >= 1); 4.2 PackedModelInfo, the ModelInfo compressed (a server sends
// it instead of ModelInfo only to a client whose Hello says minor >= 2).
// Pure functions: encode() builds a whole frame, decode_message() checks every
// field of a frame's payload and names what is wrong.
//
// A session, client to server:
//   Hello            -> Welcome, or Error(unsupported_version or unauthorized) and close;
//                       a server with an access token answers nothing else
//                       (no model name, no ModelInfo) until a Hello carries it
//   ListModels       -> ModelList
//   OpenModel        -> ModelInfo (the chunk table, no payloads), or PackedModelInfo
//                       (4.2, the same compressed), or Error(unknown_model)
//   View             -> Chunk pieces in dp::select_nodes' fetch order (coarse to
//                       fine) at the View's error budget; ViewDone when every node
//                       of that fetch set has been sent (or was held already)
//   Cancel           drops queued chunks (a chunk already started is finished)
//   Dropped          (3.1) nodes the client no longer holds: sent again when a
//                       later View needs them
//   Bye              ends the session (either side may send it)
// Chunk payloads travel in pieces of at most Welcome::max_piece_bytes, the
// pieces of one chunk consecutive and in order; `chunk` is the chunk's index in
// the ModelInfo table. Strings are u16 length + bytes; lists u32 count + items.
// The frame header, Welcome and Error layouts, and Hello's fields up to its
// agent, are frozen across protocol versions, so any two peers can tell each
// other that versions do not match.
#pragma once

#include <dp/camera.hpp>
#include <dp/error.hpp>
#include <dp/protocol/frame.hpp>
#include <dp/store.hpp>

#include <cstdint>
#include <span>
#include <string>
#include <variant>
#include <vector>

namespace dp::protocol {

inline constexpr std::uint16_t k_protocol_major = 4;
inline constexpr std::uint16_t k_protocol_minor = 2;
inline constexpr std::uint16_t k_dropped_minor = 1; // the first minor version with Dropped
inline constexpr std::uint16_t k_packed_model_info_minor = 2; // the first with PackedModelInfo
inline constexpr std::size_t k_max_text_bytes = 1024;       // agent names, error texts, reasons
inline constexpr std::uint32_t k_min_frame_cap = 4096;      // the least max_frame_bytes a peer may announce
inline constexpr std::uint32_t k_max_viewport_pixels = 65536; // per side
inline constexpr std::size_t k_max_token_bytes = 256;       // Hello's access token

struct Hello {
  std::uint16_t version_major = k_protocol_major;
  std::uint16_t version_minor = k_protocol_minor;
  std::uint32_t max_frame_bytes = 0; // largest payload the client accepts (>= k_min_frame_cap)
  std::string agent;
  // The access token (empty: none), compared by the server in constant time;
  // carried only in a Hello of this major version. Never logged.
  std::string token;
  // What follows the agent in a Hello of another major version, kept as it
  // came (the server only refuses that Hello, by its version).
  std::vector<std::uint8_t> other_version_fields;
  friend bool operator==(const Hello&, const Hello&) = default;
};

struct Welcome {
  std::uint16_t version_major = k_protocol_major;
  std::uint16_t version_minor = k_protocol_minor; // the negotiated minor version
  std::uint32_t max_frame_bytes = 0;             // largest payload the server accepts
  std::uint32_t max_piece_bytes = 0;             // largest chunk piece the server will send
  std::string agent;
  friend bool operator==(const Welcome&, const Welcome&) = default;
};

struct ListModels {
  friend bool operator==(const ListModels&, const ListModels&) = default;
};

struct ModelSummary {
  std::string name;
  std::uint32_t codec = 0;
  std::uint64_t dp_count = 0;
  std::uint32_t chunk_count = 0;
  std::uint64_t payload_bytes = 0; // all chunk payloads together
  friend bool operator==(const ModelSummary&, const ModelSummary&) = default;
};

struct ModelList {
  std::vector<ModelSummary> models;
  friend bool operator==(const ModelList&, const ModelList&) = default;
};

struct OpenModel {
  std::string name;
  std::vector<std::uint32_t> held_chunks; // chunks the client already has (after a reconnect)
  friend bool operator==(const OpenModel&, const OpenModel&) = default;
};

// Every StoreHeader field and the chunk table without payload offsets (chunk
// payload_offset is 0 on the wire). A field added to StoreHeader or ChunkInfo
// must be carried here too: a streamed store is rebuilt from it byte for byte.
struct ModelInfo {
  StoreHeader header;
  std::vector<ChunkInfo> chunks;
};
bool operator==(const ModelInfo& a, const ModelInfo& b);

// A ModelInfo in about a third of the bytes (protocol 4.2; the node table is
// most of a far view's bytes). Lossless: it decodes to the same ModelInfo.
// Payload: u32 raw_bytes (the ModelInfo payload's length), u32 chunk count n,
// then one zstd frame of the ModelInfo payload with its n chunk entries
// stored field byte by field byte (all entries' first bytes, then all their
// second bytes, ...), which puts alike bytes together (ids that count up,
// float exponents, per-level epsilon and delta) for zstd to find. The
// decoder refuses raw_bytes over 1024 x the frame's bytes + 64 KiB before it
// allocates, and then checks the ModelInfo as ModelInfo's own decoder does.
struct PackedModelInfo {
  ModelInfo info;
  friend bool operator==(const PackedModelInfo&, const PackedModelInfo&) = default;
};

enum ViewFlags : std::uint32_t {
  // After the chunks the view needs, send the rest (culled ones), nearest first.
  k_view_prefetch = 1u << 0,
};
inline constexpr std::uint32_t k_view_known_flags = k_view_prefetch;

struct View {
  std::uint32_t sequence = 0; // echoed by ViewDone
  std::uint32_t flags = 0;
  // In the model's frame (world minus ModelInfo's header.origin), the frame of
  // the chunk bounds the server culls with.
  Camera camera;
  std::uint32_t viewport_width = 0, viewport_height = 0;
  // Largest screen-space error, in pixels, the client accepts: the
  // sse_pixels of the dp::select_nodes the server runs for this view.
  float error_budget_pixels = 1.0f;
};
bool operator==(const View& a, const View& b);

struct Chunk {
  std::uint32_t chunk = 0; // index in the ModelInfo table
  std::uint8_t level = 0;
  std::uint64_t total_bytes = 0;     // the whole payload
  std::uint64_t offset = 0;          // of this piece within it
  std::span<const std::uint8_t> piece; // not owned: points into the frame
};
inline constexpr std::size_t k_chunk_fields_bytes = 4 + 1 + 3 + 8 + 8;
bool operator==(const Chunk& a, const Chunk& b);

struct Cancel {
  std::vector<std::uint32_t> chunks; // empty: everything still queued
  friend bool operator==(const Cancel&, const Cancel&) = default;
};

// Why a peer refuses or ends a session. Values are stable; a receiver keeps
// a code it does not know (a newer peer's) and prints it as a number.
enum class Refusal : std::uint16_t {
  bad_frame = 1,           // a frame failed to decode
  unsupported_version = 2, // protocol major versions differ
  unexpected_message = 3,  // a valid message out of order (View before OpenModel, ...)
  unknown_model = 4,
  too_many_sessions = 5,
  idle_timeout = 6,
  shutting_down = 7,
  internal = 8,
  unauthorized = 9, // the server wants an access token: none, or not the right one
  tls_required = 10, // a plain client on a TLS port (sent in the clear, before any TLS)
};
const char* refusal_name(Refusal code);

struct ErrorMessage {
  Refusal code = Refusal::internal;
  std::string text;
  friend bool operator==(const ErrorMessage&, const ErrorMessage&) = default;
};

struct Bye {
  std::string reason;
  friend bool operator==(const Bye&, const Bye&) = default;
};

struct ViewDone {
  std::uint32_t sequence = 0;    // of the View whose needed chunks are all sent
  std::uint32_t chunks_sent = 0; // chunks sent in this session so far
  friend bool operator==(const ViewDone&, const ViewDone&) = default;
};

// Nodes the client has evicted (protocol 3.1): the server counts them as not
// sent, so a later View that needs them queues them again.
struct Dropped {
  std::vector<std::uint32_t> chunks;
  friend bool operator==(const Dropped&, const Dropped&) = default;
};

using Message = std::variant<Hello, Welcome, ListModels, ModelList, OpenModel, ModelInfo, View, Chunk, Cancel,
                             ErrorMessage, Bye, ViewDone, Dropped, PackedModelInfo>;

MessageType message_type(const Message& message);

// The whole frame: header, payload, checksum.
std::vector<std::uint8_t> encode(const Message& message);

// The fixed fields of a Chunk frame's payload (the piece follows them); with
// make_envelope() a sender writes the piece from where it lies.
std::array<std::uint8_t, k_chunk_fields_bytes> encode_chunk_fields(const Chunk& chunk);

// Decodes and validates a frame's payload. Errors: truncated (a field runs
// past the payload), corrupt (bytes left over, counts that disagree),
// out_of_range (a field outside its documented range), too_large (a string or
// list longer than its limit). A decoded Chunk points into the frame's bytes.
Result<Message> decode_message(const FrameView& frame);

} // namespace dp::protocol
