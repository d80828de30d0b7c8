// Wire framing (frame format 1). Pure functions over bytes: no sockets here.
//
// Every frame, little-endian:
//   magic      4 bytes  "DPSW"
//   format     u8       frame format version, 1
//   type       u8       MessageType
//   flags      u16      reserved, must be 0
//   length     u32      payload bytes, at most the receiver's cap
//   payload    length bytes (layout per message type, see messages.hpp)
//   checksum   u64      checksum64 (XXH3) of header and payload
// The header layout is frozen: a peer of any protocol version can read an
// Error frame telling it that versions do not match.
#pragma once

#include <dp/error.hpp>

#include <array>
#include <cstddef>
#include <cstdint>
#include <span>
#include <vector>

namespace dp::protocol {

inline constexpr std::array<std::uint8_t, 4> k_frame_magic = {'D', 'P', 'S', 'W'};
inline constexpr std::uint8_t k_frame_format = 1;
inline constexpr std::size_t k_frame_header_bytes = 12;
inline constexpr std::size_t k_frame_trailer_bytes = 8;
inline constexpr std::size_t k_frame_overhead_bytes = k_frame_header_bytes + k_frame_trailer_bytes;

enum class MessageType : std::uint8_t {
  hello = 1,
  welcome = 2,
  list_models = 3,
  model_list = 4,
  open_model = 5,
  model_info = 6,
  view = 7,
  chunk = 8,
  cancel = 9,
  error = 10,
  bye = 11,
  view_done = 12,
  dropped = 13, // protocol 3.1
  model_info_packed = 14, // protocol 4.2
};
inline constexpr std::uint8_t k_max_message_type = 14;

// "chunk", "view", ...; "unknown" for a value outside the enum.
const char* message_type_name(MessageType type);

// One complete, checksum-verified frame inside a byte buffer (not owned).
struct FrameView {
  MessageType type{};
  std::uint16_t flags = 0;
  std::span<const std::uint8_t> payload;
  std::size_t frame_bytes = 0; // header + payload + trailer
};

// The outcome of looking for a frame at the start of a buffer.
struct FrameScan {
  bool complete = false;       // frame is valid when true
  FrameView frame;
  std::size_t bytes_needed = 0; // when incomplete: the least total buffer size that can make progress
};

// Looks for one frame at the start of `bytes`. Header fields are checked as
// soon as they have arrived, so garbage or a length over `max_payload_bytes`
// is refused without waiting for the rest. Errors: bad_magic,
// unsupported_version (frame format), unknown_type, out_of_range (flags),
// too_large (length over the cap), checksum_mismatch. Never reads past `bytes`.
Result<FrameScan> scan_frame(std::span<const std::uint8_t> bytes, std::uint32_t max_payload_bytes);

// Exactly one frame filling `bytes`: as scan_frame, plus truncated when the
// frame is longer than what is there and corrupt when bytes follow it.
Result<FrameView> decode_frame(std::span<const std::uint8_t> bytes, std::uint32_t max_payload_bytes);

// Appends a whole frame around `payload` to out.
void append_frame(MessageType type, std::span<const std::uint8_t> payload, std::vector<std::uint8_t>& out);

// The header of a frame whose payload is the concatenation of `payload_pieces`,
// and its trailer: lets a sender write a payload slice straight from a memory
// map between the two, without copying it.
struct FrameEnvelope {
  std::array<std::uint8_t, k_frame_header_bytes> header{};
  std::array<std::uint8_t, k_frame_trailer_bytes> trailer{};
};
FrameEnvelope make_envelope(MessageType type, std::span<const std::span<const std::uint8_t>> payload_pieces);

// Accumulates bytes from a stream and cuts them into frames. Knows nothing of
// where the bytes come from. The buffer holds at most one partial frame (whose
// length was checked against the cap) plus one read.
class FrameAssembler {
public:
  explicit FrameAssembler(std::uint32_t max_payload_bytes, std::size_t read_size = 64 * 1024);

  // Space to read into (at least read_size bytes); then commit what was read.
  std::span<std::uint8_t> writable();
  void commit(std::size_t bytes);

  // The next complete frame, valid until the next call to writable() or
  // next(); an empty scan when more bytes are needed; an Error when the
  // stream is malformed (it stays unusable after that).
  Result<FrameScan> next();

  std::size_t buffered() const { return end_ - begin_; }
  std::uint32_t max_payload_bytes() const { return max_payload_; }

private:
  std::uint32_t max_payload_;
  std::size_t read_size_;
  std::vector<std::uint8_t> buffer_;
  std::size_t begin_ = 0, end_ = 0;
};

} // namespace dp::protocol
