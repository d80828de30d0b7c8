// What a server allows each session and all of them together.
#pragma once

#include <chrono>
#include <cstddef>
#include <cstdint>

namespace dp::server {

struct Limits {
  std::uint32_t max_sessions = 256;
  std::uint32_t max_frame_bytes = 1u << 20;     // payload of any frame a client sends
  std::uint32_t max_piece_bytes = 256u << 10;   // chunk payload bytes in one Chunk frame
  std::size_t max_in_flight_bytes = 1u << 20;   // handed to the socket and not yet written, per session
  std::chrono::milliseconds idle_timeout{30000}; // no byte read or written for this long ends a session
  std::chrono::milliseconds close_grace{2000};   // time a closing session has to flush its last frames
  bool release_sent_pages = true;               // see CatalogEntry::release_pages
  // Bytes a second written to each session, everything counted (frames and
  // their headers); 0: no limit. See token_bucket.hpp.
  double rate_bytes_per_second = 0;
};

} // namespace dp::server
