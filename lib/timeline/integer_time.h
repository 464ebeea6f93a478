// SPDX-License-Identifier: LGPL-2.1-or-later
// The one integer-time helper of the project: samples -> ns, frame times and
// the timestamps of a buffer of samples or of a frame. Every position is a
// sample or frame index, scaled through 128-bit products so nothing is
// rounded until the one division at the end (DESIGN.md: no floating-point
// time accumulates). The floor formulas are gst_util_uint64_scale's.
#pragma once

#include <cstdint>

namespace miketalk {

constexpr int64_t kNsPerSecond = 1000000000;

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

// Samples -> ns, rounded down (the elements' buffer timestamp formula); 0 for
// no samples or no rate.
inline int64_t samplesToNs(int64_t samples, int rate) {
  if (rate <= 0 || samples <= 0) return 0;
  return scaleFloor(samples, kNsPerSecond, rate);
}

// ns -> whole samples, rounded down, for ns >= 0.
inline int64_t nsToSamplesFloor(int64_t ns, int rate) {
  if (rate <= 0 || ns <= 0) return 0;
  return scaleFloor(ns, rate, kNsPerSecond);
}

// The sample nearest to a time in ns (halves round up), for ns >= 0.
inline int64_t nsToNearestSample(int64_t ns, int sample_rate) {
  return static_cast<int64_t>((static_cast<__int128>(ns) * sample_rate + 500000000) / 1000000000);
}

// Start of frame k in ns at fps_n/fps_d frames per second, rounded down.
inline int64_t frameStartNs(int64_t k, int fps_n, int fps_d) {
  if (fps_n <= 0 || k <= 0) return 0;
  return scaleFloor(k, static_cast<int64_t>(fps_d) * kNsPerSecond, fps_n);
}

// How many frames start before `duration_ns` (frames k >= 0 with start < duration).
int64_t framesStartingBefore(int64_t duration_ns, int fps_n, int fps_d);

// Where a buffer lands: its PTS and duration in ns.
struct TimeSpan {
  int64_t pts = 0;
  int64_t duration = 0;
};

// Samples [first, first + count) of a run that starts at `origin_ns`: each
// end is stamped on its own (origin + samplesToNs(index)), so consecutive
// buffers tile the time line with no gap or overlap and no drift.
inline TimeSpan sampleSpan(int64_t origin_ns, int64_t first, int64_t count, int rate) {
  const int64_t start = samplesToNs(first, rate);
  return {origin_ns + start, samplesToNs(first + count, rate) - start};
}

// Frame k of a run that starts at `origin_ns`, cut at `end_ns` of the run
// when that comes before the next frame's start (end_ns < 0: no cut).
inline TimeSpan frameSpan(int64_t origin_ns, int64_t k, int fps_n, int fps_d, int64_t end_ns = -1) {
  const int64_t start = frameStartNs(k, fps_n, fps_d);
  int64_t next = frameStartNs(k + 1, fps_n, fps_d);
  if (end_ns >= 0 && next > end_ns) next = end_ns;
  return {origin_ns + start, next - start};
}

}  // namespace miketalk
