// dpserve --rate's token bucket: a full bucket lets the first write go at
// once, an overdrawn one makes the next wait exactly until it is refilled,
// and over a long run the bytes allowed stay within rate x time + capacity.
#include "token_bucket.hpp"

#include <gtest/gtest.h>

namespace dp::server {
namespace {

using namespace std::chrono_literals;
using Clock = TokenBucket::Clock;

TEST(TokenBucket, OverdrawnWaitsUntilRefilled) {
  const Clock::time_point t0{};
  TokenBucket b(1000.0, 100.0, t0); // 1000 B/s, 100 B
  EXPECT_EQ(b.wait(t0), Clock::duration::zero());
  b.take(600, t0); // one frame larger than the bucket: allowed, the level goes to -500
  EXPECT_DOUBLE_EQ(b.level(t0), -500.0);
  const Clock::duration w = b.wait(t0);
  EXPECT_GE(w, 500ms);
  EXPECT_LE(w, 501ms);
  EXPECT_EQ(b.wait(t0 + 500ms), Clock::duration::zero());
  // Refilling stops at the capacity.
  EXPECT_DOUBLE_EQ(b.level(t0 + 10s), 100.0);
}

TEST(TokenBucket, LongRunStaysWithinTheRate) {
  const double rate = 50'000.0, capacity = rate_bucket_bytes(rate);
  EXPECT_EQ(capacity, 4096.0); // 50 ms of 50 kB/s is under the 4 KiB floor
  EXPECT_EQ(rate_bucket_bytes(1e8), 5e6);
  Clock::time_point now{};
  TokenBucket b(rate, capacity, now);
  std::uint64_t written = 0;
  // A writer that writes 3,000-byte frames whenever it is allowed to, for 10 s.
  const Clock::time_point end = now + 10s;
  while (now < end) {
    const Clock::duration w = b.wait(now);
    if (w > Clock::duration::zero()) {
      now += w;
      continue;
    }
    b.take(3000, now);
    written += 3000;
  }
  EXPECT_LE(double(written), rate * 10.0 + capacity + 3000.0);
  EXPECT_GE(double(written), rate * 10.0 - 3000.0);
}

} // namespace
} // namespace dp::server
