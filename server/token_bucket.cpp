#include "token_bucket.hpp"

#include <algorithm>
#include <cmath>

namespace dp::server {

TokenBucket::TokenBucket(double rate, double capacity, Clock::time_point now)
    : rate_(rate), capacity_(capacity), level_(capacity), last_(now) {}

void TokenBucket::refill(Clock::time_point now) {
  if (now <= last_) return;
  level_ = std::min(capacity_, level_ + rate_ * std::chrono::duration<double>(now - last_).count());
  last_ = now;
}

TokenBucket::Clock::duration TokenBucket::wait(Clock::time_point now) {
  refill(now);
  if (level_ >= 0.0) return Clock::duration::zero();
  // Rounded up, so that the wait is never a little short and spins.
  const double seconds = -level_ / rate_;
  return std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(seconds)) + Clock::duration(1);
}

void TokenBucket::take(std::uint64_t bytes, Clock::time_point now) {
  refill(now);
  level_ -= double(bytes);
}

double TokenBucket::level(Clock::time_point now) {
  refill(now);
  return level_;
}

double rate_bucket_bytes(double rate) { return std::max(4096.0, std::ceil(0.05 * rate)); }

} // namespace dp::server
