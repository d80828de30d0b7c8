// Encodes a ModelInfo frame and decodes it again with dp::protocol alone
// (the store's types, no codec). Exits 0 when the round trip is equal.
#include <dp/protocol/frame.hpp>
#include <dp/protocol/messages.hpp>

#include <cstdio>
#include <variant>

int main() {
  dp::protocol::ModelInfo info;
  info.header.model_name = "consumer";
  info.header.chunk_count = 1;
  info.header.dp_count = 3;
  info.header.epsilon = 0.1;
  info.header.delta = 0.05;
  info.header.bounds_max = glm::dvec3(1.0);
  dp::ChunkInfo chunk;
  chunk.dp_count = 3;
  chunk.payload_bytes = 3 * dp::k_raw_dp_bytes;
  info.chunks.push_back(chunk);
  const std::vector<std::uint8_t> frame = dp::protocol::encode(info);
  dp::Result<dp::protocol::FrameView> view = dp::protocol::decode_frame(frame, 1u << 20);
  if (!view) return std::fprintf(stderr, "%s\n", view.error().message.c_str()), 1;
  dp::Result<dp::protocol::Message> message = dp::protocol::decode_message(view.value());
  if (!message) return std::fprintf(stderr, "%s\n", message.error().message.c_str()), 1;
  const auto* back = std::get_if<dp::protocol::ModelInfo>(&message.value());
  if (!back || !(*back == info)) return std::fprintf(stderr, "ModelInfo changed on the round trip\n"), 1;
  std::printf("ok %zu bytes\n", frame.size());
  return 0;
}
