// libFuzzer target for the wire decoder: any bytes, cut into frames by the
// assembler at input-chosen read sizes and decoded, must give a named error
// or messages that encode back to exactly the bytes they came from. Crashes,
// sanitizer reports and a failed round trip are findings. Random bytes rarely
// carry a valid frame checksum, so the input is also decoded as a bare
// payload (first byte: the message type) to reach every message decoder.
// A PackedModelInfo's zstd frame is not canonical (another encoder's frame
// may hold the same table), so for it the decoded message must survive
// encode -> decode instead.
#include <dp/protocol/frame.hpp>
#include <dp/protocol/messages.hpp>

#include <algorithm>
#include <cstdint>
#include <cstring>
#include <span>
#include <variant>

namespace {

constexpr std::uint32_t k_cap = 1u << 16;

// Whether a decoded message is a PackedModelInfo that decodes again, from its
// own encoding, to itself (a failure traps).
bool packed_round_trip(const dp::protocol::Message& message) {
  if (!std::holds_alternative<dp::protocol::PackedModelInfo>(message)) return false;
  const std::vector<std::uint8_t> again = dp::protocol::encode(message);
  dp::Result<dp::protocol::FrameView> frame = dp::protocol::decode_frame(again, dp::protocol::k_min_frame_cap << 12);
  if (!frame) __builtin_trap();
  dp::Result<dp::protocol::Message> back = dp::protocol::decode_message(frame.value());
  if (!back || !(back.value() == message)) __builtin_trap();
  return true;
}

void check_round_trip(const dp::protocol::FrameView& frame, std::span<const std::uint8_t> frame_bytes) {
  dp::Result<dp::protocol::Message> message = dp::protocol::decode_message(frame);
  if (!message || packed_round_trip(message.value())) return;
  const std::vector<std::uint8_t> again = dp::protocol::encode(message.value());
  if (again.size() != frame_bytes.size() || !std::equal(again.begin(), again.end(), frame_bytes.begin()))
    __builtin_trap();
}

} // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::span<const std::uint8_t> input(data, size);
  if (size > 0) {
    dp::protocol::FrameView bare;
    bare.type = dp::protocol::MessageType(data[0] % (dp::protocol::k_max_message_type + 1));
    bare.payload = input.subspan(1);
    dp::Result<dp::protocol::Message> message = dp::protocol::decode_message(bare);
    if (message && !packed_round_trip(message.value())) {
      const std::vector<std::uint8_t> again = dp::protocol::encode(message.value());
      const std::span<const std::uint8_t> payload =
          std::span(again).subspan(dp::protocol::k_frame_header_bytes, again.size() - dp::protocol::k_frame_overhead_bytes);
      if (!std::equal(payload.begin(), payload.end(), bare.payload.begin(), bare.payload.end())) __builtin_trap();
    }
  }
  // The whole input as exactly one frame.
  if (dp::Result<dp::protocol::FrameView> frame = dp::protocol::decode_frame(input, k_cap))
    check_round_trip(frame.value(), input);

  // The input as a stream, read in pieces whose sizes come from its first byte.
  if (size == 0) return 0;
  const std::size_t step = 1 + data[0] % 64;
  dp::protocol::FrameAssembler assembler(k_cap, 16);
  std::size_t pos = 1;
  while (pos < size) {
    const std::span<std::uint8_t> space = assembler.writable();
    const std::size_t n = std::min({space.size(), step, size - pos});
    std::memcpy(space.data(), data + pos, n);
    assembler.commit(n);
    pos += n;
    for (;;) {
      dp::Result<dp::protocol::FrameScan> scan = assembler.next();
      if (!scan) return 0; // a named error ends the stream
      if (!scan.value().complete) break;
      const dp::protocol::FrameView& f = scan.value().frame;
      const std::span<const std::uint8_t> bytes(f.payload.data() - dp::protocol::k_frame_header_bytes, f.frame_bytes);
      check_round_trip(f, bytes);
    }
  }
  return 0;
}
