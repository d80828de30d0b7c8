// A token bucket for a session's rate limit (dpserve --rate): tokens are
// bytes, refilled at `rate` bytes a second up to `capacity`. A write may take
// more than the bucket holds (a frame is never split for the limit): the
// level goes negative and the next write waits until it is back at zero, so
// over any long run the bytes written stay within rate x time + capacity.
// Time comes in as an argument: no clocks or timers here.
#pragma once

#include <chrono>
#include <cstdint>

namespace dp::server {

class TokenBucket {
public:
  using Clock = std::chrono::steady_clock;

  // rate > 0 bytes/s; capacity > 0 bytes. Starts full at `now`.
  TokenBucket(double rate, double capacity, Clock::time_point now);

  // How long from `now` until a write may start (zero: now).
  Clock::duration wait(Clock::time_point now);
  // A write of `bytes` started at `now` (after wait() said zero).
  void take(std::uint64_t bytes, Clock::time_point now);
  double level(Clock::time_point now); // bytes, may be negative

private:
  void refill(Clock::time_point now);
  double rate_, capacity_, level_;
  Clock::time_point last_;
};

// The bucket capacity dpserve uses for a rate: 50 ms of it, at least 4 KiB,
// so a slow link's bursts stay short and a fast one still writes large batches.
double rate_bucket_bytes(double rate);

} // namespace dp::server
