// SPDX-License-Identifier: LGPL-2.1-or-later
// The integer arithmetic of the morph (paper 5.3-5.4), shared by the fast
// region-restricted path and the full-frame reference so that both compute
// the same bytes on every platform. Integers rather than floats because a
// compiler may fuse a*dx+i into one FMA in one path and not in the other,
// which would move a pixel by one place at a rounding boundary.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstdint>

#include <opencv2/core/fast_math.hpp>

namespace miketalk::morph::arith {

// Flows are held in 1/64 px (int16: +-511 px, far beyond any face motion).
constexpr int kFlowFracBits = 6;
constexpr int kFlowMax = 32767;
// alpha is held in 1/32768: alpha*flow then fits an int32 with room for the
// rounding term.
constexpr int kAlphaBits = 15;
constexpr int kAlphaOne = 1 << kAlphaBits;

// Nearest 1/64 px, clamped; the caller rejects non-finite values first.
// cvRound: inline, rounds to nearest even on every platform OpenCV supports.
inline int16_t quantizeFlow(float d) {
  const float s = std::clamp(d * float(1 << kFlowFracBits), -float(kFlowMax), float(kFlowMax));
  return static_cast<int16_t>(cvRound(s));
}

// Below this |d| (px) a flow component rounds to no motion at any alpha:
// quantized |q| <= 32 only moves from q = 32 up (landingOffset(32, one) = 1).
constexpr float kSurelyStill = 0.49f;

inline int quantizeAlpha(double alpha) {
  return static_cast<int>(std::lround(std::clamp(alpha, 0.0, 1.0) * kAlphaOne));
}

// Figure 6: RND(alpha * d) with d in 1/64 px and alpha in 1/32768, rounding
// halves up: floor(alpha*d + 1/2). Monotonic in a for a fixed d, and 0 at
// a = 0, so the landing of a pixel for any alpha lies between its own place
// and its landing at alpha = 1 (the region bound relies on this).
inline int landingOffset(int dq, int a) {
  constexpr int shift = kFlowFracBits + kAlphaBits;
  return (dq * a + (1 << (shift - 1))) >> shift;  // arithmetic shift = floor
}

// (1 - alpha) * v0 + alpha * v1, rounded; exact v0 at a = 0 and v1 at a = one.
inline uint8_t blend(int v0, int v1, int a) {
  return static_cast<uint8_t>((v0 * (kAlphaOne - a) + v1 * a + (kAlphaOne >> 1)) >> kAlphaBits);
}

// Collision priority of a source pixel for the largest-motion rule: its flow
// length in quarter pixels, 1..255 (0 marks a hole in the packed buffers).
inline uint8_t motionPriority(int dxq, int dyq) {
  // float sqrt is correctly rounded (IEEE 754), so this is the same everywhere.
  const float len = std::sqrt(float(dxq) * float(dxq) + float(dyq) * float(dyq));
  return static_cast<uint8_t>(1 + std::min(254, static_cast<int>(len * (4.0f / float(1 << kFlowFracBits)))));
}

// Linear interpolation across a hole run: position m (1..n-1) between a left
// end at 0 and a right end at n, rounded to nearest.
inline uint8_t interpolate(int left, int right, int m, int n) {
  return static_cast<uint8_t>((left * (n - m) + right * m + n / 2) / n);
}

}  // namespace miketalk::morph::arith
