// SPDX-License-Identifier: LGPL-2.1-or-later
// The stream's one frame grid (docs/lip-sync.md, "One frame grid"): frame n
// is at n * fps_d / fps_n s after the grid's origin (the segment start), its
// timestamp that time in ns rounded down (gst_util_uint64_scale), and it
// lasts until frame n + 1's. A run of output [start, end) in integer ns owns
// the frames whose exact time lies in it, so consecutive runs share no frame
// and miss none.
#pragma once

#include <cstdint>

namespace miketalk {

// Timestamp of grid frame n in ns from the origin: floor(n * fps_d * 1e9 / fps_n).
inline int64_t gridFrameNs(int64_t n, int fps_n, int fps_d) {
  return static_cast<int64_t>(static_cast<__int128>(n) * fps_d * 1000000000 / fps_n);
}

// The first grid frame whose exact time is at or after `ns` (>= 0): the run
// [a, b) owns frames gridFrameAtOrAfter(a) .. gridFrameAtOrAfter(b) - 1.
inline int64_t gridFrameAtOrAfter(int64_t ns, int fps_n, int fps_d) {
  const __int128 num = static_cast<__int128>(ns) * fps_n;
  const __int128 den = static_cast<__int128>(fps_d) * 1000000000;
  return static_cast<int64_t>((num + den - 1) / den);
}

}  // namespace miketalk
