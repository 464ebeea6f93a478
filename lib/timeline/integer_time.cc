// SPDX-License-Identifier: LGPL-2.1-or-later
#include "timeline/integer_time.h"

namespace miketalk {

int64_t framesStartingBefore(int64_t duration_ns, int fps_n, int fps_d) {
  if (duration_ns <= 0 || fps_n <= 0 || fps_d <= 0) return 0;
  // Smallest k with frameStartNs(k) >= duration, i.e. ceil(duration * n / (d * 1e9)),
  // checked against the floor formula so the two can never disagree.
  __int128 den = static_cast<__int128>(fps_d) * 1000000000;
  int64_t k = static_cast<int64_t>((static_cast<__int128>(duration_ns) * fps_n + den - 1) / den);
  while (k > 0 && frameStartNs(k - 1, fps_n, fps_d) >= duration_ns) --k;
  while (frameStartNs(k, fps_n, fps_d) < duration_ns) ++k;
  return k;
}

}  // namespace miketalk
