// Decoded chunks on their way from the network thread to whoever draws them.
// push() and take() hold the lock only to move a vector, so a render loop
// calling take() every frame never waits on the network.
#pragma once

#include <dp/differential_point.hpp>
#include <dp/store.hpp>

#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <mutex>
#include <vector>

namespace dp::net {

struct ReceivedChunk {
  std::uint32_t chunk = 0; // index in the model's chunk table
  std::uint8_t level = 0;
  ChunkInfo info;
  std::vector<DifferentialPoint> dps;
  std::vector<std::uint8_t> payload; // as encoded in the store; kept only when asked for
  // Which chunk of the session this was to arrive whole (0, 1, ...): the
  // server's order. Chunks decode on several threads, so the queue may hand
  // them out in another order.
  std::uint32_t arrival = 0;
};

class ChunkQueue {
public:
  void push(ReceivedChunk chunk) {
    {
      std::lock_guard lock(mutex_);
      chunks_.push_back(std::move(chunk));
    }
    changed_.notify_all();
  }
  // Everything that arrived since the last call; empty when nothing did.
  std::vector<ReceivedChunk> take() {
    std::vector<ReceivedChunk> out;
    std::lock_guard lock(mutex_);
    out.swap(chunks_);
    return out;
  }
  // Wakes whoever waits in wait() (the receiver calls it on every state change).
  void notify() {
    { std::lock_guard lock(mutex_); ++events_; }
    changed_.notify_all();
  }
  // For tools without a render loop: waits until a chunk or an event arrives, or the timeout.
  void wait(std::chrono::milliseconds timeout) {
    std::unique_lock lock(mutex_);
    const std::uint64_t seen = events_;
    changed_.wait_for(lock, timeout, [&] { return !chunks_.empty() || events_ != seen; });
  }

private:
  std::mutex mutex_;
  std::condition_variable changed_;
  std::vector<ReceivedChunk> chunks_;
  std::uint64_t events_ = 0;
};

} // namespace dp::net
