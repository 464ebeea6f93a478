// Integer time arithmetic of the frame plan: every position is a sample or
// frame index, scaled through 128-bit products so nothing is rounded until the
// one division at the end (DESIGN.md: no floating-point time accumulates).
#pragma once

#include <cstdint>

namespace miketalk {

// floor(value * num / den) for value, num >= 0 and den > 0 (what
// gst_util_uint64_scale does, in signed 64-bit for our non-negative counts).
inline int64_t scaleFloor(int64_t value, int64_t num, int64_t den) {
  return static_cast<int64_t>((static_cast<__int128>(value) * num) / den);
}

// ceil(value * num / den) for value, num >= 0 and den > 0.
inline int64_t scaleCeil(int64_t value, int64_t num, int64_t den) {
  const __int128 p = static_cast<__int128>(value) * num;
  return static_cast<int64_t>((p + den - 1) / den);
}

// The sample nearest to a time in ns (halves round up), for ns >= 0.
inline int64_t nsToNearestSample(int64_t ns, int sample_rate) {
  return static_cast<int64_t>((static_cast<__int128>(ns) * sample_rate + 500000000) / 1000000000);
}

}  // namespace miketalk
