#include <dp/bytes.hpp>
#include <dp/protocol/frame.hpp>

#include <algorithm>
#include <cstring>
#include <string>

namespace dp::protocol {

const char* message_type_name(MessageType type) {
  switch (type) {
  case MessageType::hello: return "hello";
  case MessageType::welcome: return "welcome";
  case MessageType::list_models: return "list_models";
  case MessageType::model_list: return "model_list";
  case MessageType::open_model: return "open_model";
  case MessageType::model_info: return "model_info";
  case MessageType::view: return "view";
  case MessageType::chunk: return "chunk";
  case MessageType::cancel: return "cancel";
  case MessageType::error: return "error";
  case MessageType::bye: return "bye";
  case MessageType::view_done: return "view_done";
  case MessageType::dropped: return "dropped";
  case MessageType::model_info_packed: return "model_info_packed";
  }
  return "unknown";
}

Result<FrameScan> scan_frame(std::span<const std::uint8_t> bytes, std::uint32_t max_payload_bytes) {
  // Check the magic as far as it has arrived, so garbage is refused at once.
  const std::size_t magic_seen = std::min(bytes.size(), k_frame_magic.size());
  if (magic_seen > 0 && std::memcmp(bytes.data(), k_frame_magic.data(), magic_seen) != 0)
    return make_error(ErrorCode::bad_magic, "not a dpstream frame (bad magic)");
  FrameScan scan;
  if (bytes.size() < k_frame_header_bytes) {
    scan.bytes_needed = k_frame_header_bytes;
    return scan;
  }
  ByteReader r(bytes.subspan(4, k_frame_header_bytes - 4));
  std::uint8_t format = 0, type = 0;
  std::uint16_t flags = 0;
  std::uint32_t length = 0;
  r.get(format);
  r.get(type);
  r.get(flags);
  r.get(length);
  if (format != k_frame_format)
    return make_error(ErrorCode::unsupported_version,
                      "frame format " + std::to_string(format) + ", this build reads " + std::to_string(k_frame_format));
  if (type == 0 || type > k_max_message_type)
    return make_error(ErrorCode::unknown_type, "unknown message type " + std::to_string(type));
  if (flags != 0) return make_error(ErrorCode::out_of_range, "unknown frame flags " + std::to_string(flags));
  if (length > max_payload_bytes)
    return make_error(ErrorCode::too_large, std::string(message_type_name(MessageType(type))) + " frame of " +
                                                std::to_string(length) + " payload bytes exceeds the cap of " +
                                                std::to_string(max_payload_bytes));
  const std::size_t total = k_frame_overhead_bytes + std::size_t(length);
  if (bytes.size() < total) {
    scan.bytes_needed = total;
    return scan;
  }
  std::uint64_t stored = 0;
  std::memcpy(&stored, bytes.data() + k_frame_header_bytes + length, sizeof stored);
  if (checksum64(bytes.subspan(0, k_frame_header_bytes + length)) != stored)
    return make_error(ErrorCode::checksum_mismatch,
                      std::string(message_type_name(MessageType(type))) + " frame checksum mismatch");
  scan.complete = true;
  scan.frame = FrameView{MessageType(type), flags, bytes.subspan(k_frame_header_bytes, length), total};
  return scan;
}

Result<FrameView> decode_frame(std::span<const std::uint8_t> bytes, std::uint32_t max_payload_bytes) {
  Result<FrameScan> scan = scan_frame(bytes, max_payload_bytes);
  if (!scan) return scan.error();
  if (!scan.value().complete)
    return make_error(ErrorCode::truncated, "frame needs " + std::to_string(scan.value().bytes_needed) +
                                                " bytes, " + std::to_string(bytes.size()) + " arrived");
  if (scan.value().frame.frame_bytes != bytes.size())
    return make_error(ErrorCode::corrupt, std::to_string(bytes.size() - scan.value().frame.frame_bytes) +
                                              " bytes after the frame");
  return scan.value().frame;
}

FrameEnvelope make_envelope(MessageType type, std::span<const std::span<const std::uint8_t>> payload_pieces) {
  std::uint64_t length = 0;
  for (std::span<const std::uint8_t> piece : payload_pieces) length += piece.size();
  FrameEnvelope envelope;
  std::vector<std::uint8_t> header;
  header.reserve(k_frame_header_bytes);
  ByteWriter w(header);
  w.put_bytes(k_frame_magic);
  w.put(k_frame_format);
  w.put(std::uint8_t(type));
  w.put(std::uint16_t(0));
  w.put(std::uint32_t(length));
  std::copy(header.begin(), header.end(), envelope.header.begin());

  std::vector<std::span<const std::uint8_t>> all;
  all.reserve(payload_pieces.size() + 1);
  all.push_back(envelope.header);
  all.insert(all.end(), payload_pieces.begin(), payload_pieces.end());
  const std::uint64_t checksum = checksum64_pieces(all);
  std::memcpy(envelope.trailer.data(), &checksum, sizeof checksum);
  return envelope;
}

void append_frame(MessageType type, std::span<const std::uint8_t> payload, std::vector<std::uint8_t>& out) {
  const std::span<const std::uint8_t> pieces[] = {payload};
  const FrameEnvelope envelope = make_envelope(type, pieces);
  out.insert(out.end(), envelope.header.begin(), envelope.header.end());
  out.insert(out.end(), payload.begin(), payload.end());
  out.insert(out.end(), envelope.trailer.begin(), envelope.trailer.end());
}

FrameAssembler::FrameAssembler(std::uint32_t max_payload_bytes, std::size_t read_size)
    : max_payload_(max_payload_bytes), read_size_(std::max<std::size_t>(read_size, k_frame_header_bytes)) {}

std::span<std::uint8_t> FrameAssembler::writable() {
  if (begin_ == end_) begin_ = end_ = 0;
  if (buffer_.size() - end_ < read_size_) {
    if (begin_ > 0) {
      std::memmove(buffer_.data(), buffer_.data() + begin_, end_ - begin_);
      end_ -= begin_;
      begin_ = 0;
    }
    if (buffer_.size() - end_ < read_size_) buffer_.resize(end_ + read_size_);
  }
  return std::span(buffer_).subspan(end_);
}

void FrameAssembler::commit(std::size_t bytes) { end_ = std::min(end_ + bytes, buffer_.size()); }

Result<FrameScan> FrameAssembler::next() {
  if (begin_ == end_) return FrameScan{};
  Result<FrameScan> scan = scan_frame(std::span(buffer_).subspan(begin_, end_ - begin_), max_payload_);
  if (scan && scan.value().complete) begin_ += scan.value().frame.frame_bytes;
  return scan;
}

} // namespace dp::protocol
