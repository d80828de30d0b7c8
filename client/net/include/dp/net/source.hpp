// Where a client's chunks come from, as the render loop and dpfetch see it:
// a dpserve session (Receiver) or a store on a web server read by HTTP range
// requests (HttpSource). Each runs its own network thread; every method may
// be called from any thread.
#pragma once

#include <dp/net/chunk_queue.hpp>
#include <dp/protocol/messages.hpp>

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

namespace dp::net {

enum class ReceiverState {
  connecting, // also while waiting to reconnect
  streaming,  // the model is open
  complete,   // every chunk is held (HTTP: or was refused as damaged, see ReceiverStats::damaged)
  failed,     // see error()
  stopped,    // stop() was called first
};
const char* receiver_state_name(ReceiverState state);

// When every chunk a View needs was received (dpserve: the server's ViewDone).
struct ViewDoneRecord {
  std::uint32_t sequence = 0;
  std::uint64_t bytes_received = 0; // on the wire, all connections, at that moment
  std::uint32_t chunks_held = 0;
  double seconds = 0; // since start()
};

struct ReceiverStats {
  std::uint64_t bytes_received = 0; // on the wire, all frames, all connections (HTTP: response bodies)
  std::uint64_t payload_bytes = 0;  // of verified chunks
  std::uint32_t chunks_held = 0;
  std::uint64_t dps_held = 0;        // decoded, all of them (Receiver::forget does not subtract)
  std::uint64_t chunks_dropped = 0;  // forgotten (evicted by the caller; dpserve only)
  std::uint32_t connections = 0;    // HTTP: connections opened
  std::uint32_t requests = 0;       // HTTP requests sent (0 for dpserve)
  std::optional<double> seconds_to_model_info, seconds_to_first_chunk, seconds_to_complete;
  std::vector<ViewDoneRecord> views_done;
  std::vector<std::string> losses;  // connections lost and retried, and why
  std::vector<std::string> damaged; // HTTP: chunks refused (payload checksum) and skipped, and why
};

class Source {
public:
  virtual ~Source() = default;
  virtual void start() = 0;
  // The latest View wins; sent (dpserve) or planned (HTTP) as soon as the model is open.
  virtual void send_view(const protocol::View& view) = 0;
  // Ends the session and joins the network thread.
  virtual void stop() = 0;
  virtual ChunkQueue& chunks() = 0;
  virtual ReceiverState state() const = 0;
  virtual std::string error() const = 0;
  virtual std::optional<protocol::ModelInfo> model_info() const = 0;
  virtual ReceiverStats stats() const = 0;
};

} // namespace dp::net
