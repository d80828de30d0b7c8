// Progress of a long operation, for a caller that shows it (a progress bar).
#pragma once

#include <functional>

namespace dp {

// Called on the working thread with the fraction done of the current
// operation, in [0, 1], non-decreasing, at most a few thousand times per
// operation (per patch, per chunk, per 1/1000th of a loop): a caller that
// draws must rate-limit itself. An empty function reports nothing.
using ProgressFn = std::function<void(double fraction)>;

// Reports fraction (clamped to [0, 1]) when fn is set.
inline void report(const ProgressFn& fn, double fraction) {
  if (fn) fn(fraction < 0.0 ? 0.0 : fraction > 1.0 ? 1.0 : fraction);
}

} // namespace dp
