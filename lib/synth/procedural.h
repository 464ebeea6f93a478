// SPDX-License-Identifier: LGPL-2.1-or-later
// Deterministic procedural building blocks of the synthetic subject: integer hash
// value noise and smooth polynomial bumps.
//
// Written by hand (no std:: distributions, no libm transcendental functions) so
// that every build on every machine produces the same bytes: only + - * / and
// sqrt, which IEEE 754 rounds exactly, are used, and the pragma below keeps the
// compiler from fusing a multiply and an add into one rounding. Include this
// header after the others: the GCC pragma applies to what follows it.
#pragma once

// No fused multiply-add: a*b+c must round twice on every target (x86-64 with
// FMA, aarch64), or the renders would differ between machines.
#if defined(__clang__)
#pragma clang fp contract(off)
#elif defined(__GNUC__)
#pragma GCC optimize("fp-contract=off")
#endif

#include <cmath>
#include <cstdint>

namespace miketalk::synth {

inline double clamp01(double v) { return v < 0 ? 0 : (v > 1 ? 1 : v); }

// 0 at e0, 1 at e1 (either order), C1 cubic in between.
inline double smoothstep(double e0, double e1, double x) {
  double t = clamp01((x - e0) / (e1 - e0));
  return t * t * (3 - 2 * t);
}

// 1 for |a| <= inner, C1 falloff to 0 at |a| >= outer.
inline double plateau(double a, double inner, double outer) {
  double m = a < 0 ? -a : a;
  if (m <= inner) return 1;
  if (m >= outer) return 0;
  double t = (m - inner) / (outer - inner);
  double s = 1 - t * t;
  return s * s;
}

// Compact round bump: (1 - r^2)^2 inside r < 1 (r in units of the radius).
inline double bump2(double dx, double dy, double rx, double ry) {
  double r2 = (dx / rx) * (dx / rx) + (dy / ry) * (dy / ry);
  if (r2 >= 1) return 0;
  double s = 1 - r2;
  return s * s;
}

inline double mix(double a, double b, double t) { return a + (b - a) * t; }

// A 32-bit integer hash (a murmur3-style finaliser over the mixed inputs).
inline std::uint32_t hash2(std::int32_t x, std::int32_t y, std::uint32_t seed) {
  std::uint32_t h = seed * 0x9E3779B9u;
  h ^= static_cast<std::uint32_t>(x) * 0x85EBCA6Bu;
  h = (h << 13) | (h >> 19);
  h ^= static_cast<std::uint32_t>(y) * 0xC2B2AE35u;
  h ^= h >> 16;
  h *= 0x7FEB352Du;
  h ^= h >> 15;
  h *= 0x846CA68Bu;
  h ^= h >> 16;
  return h;
}

// Hash to [-1, 1] (24 bits, exact in double).
inline double hashUnit(std::int32_t x, std::int32_t y, std::uint32_t seed) {
  return static_cast<double>(hash2(x, y, seed) & 0xFFFFFFu) * (2.0 / 16777215.0) - 1.0;
}

// Value noise in [-1, 1] with lattice spacing 1, quintic (C2) interpolation.
inline std::int32_t floorInt(double v) {
  // std::floor is a libm call on baseline x86-64; this is the same for |v| < 2^31.
  auto i = static_cast<std::int32_t>(v);
  return v < i ? i - 1 : i;
}

inline double valueNoise(double x, double y, std::uint32_t seed) {
  const std::int32_t ix = floorInt(x), iy = floorInt(y);
  const double fx = ix, fy = iy;
  double tx = x - fx, ty = y - fy;
  double sx = tx * tx * tx * (tx * (tx * 6 - 15) + 10);
  double sy = ty * ty * ty * (ty * (ty * 6 - 15) + 10);
  double a = hashUnit(ix, iy, seed), b = hashUnit(ix + 1, iy, seed);
  double c = hashUnit(ix, iy + 1, seed), d = hashUnit(ix + 1, iy + 1, seed);
  return mix(mix(a, b, sx), mix(c, d, sx), sy);
}

// Sum of `octaves` value noises, the first with lattice spacing `period`, each
// next one twice as fine and half as strong; roughly in [-1, 1].
inline double fbm(double x, double y, double period, int octaves, std::uint32_t seed) {
  double sum = 0, amp = 1, norm = 0, f = 1.0 / period;
  for (int i = 0; i < octaves; ++i) {
    sum += amp * valueNoise(x * f, y * f, seed + 7919u * static_cast<std::uint32_t>(i));
    norm += amp;
    amp *= 0.5;
    f *= 2.0;
  }
  return sum / norm;
}

}  // namespace miketalk::synth
