// SPDX-License-Identifier: LGPL-2.1-or-later
// The face's random numbers: SplitMix64 (Steele, Lea & Flood 2014), written
// out here because the standard distributions (std::gamma_distribution and
// friends) are implementation-defined: the same seed must give the same face,
// and so the same frame bytes, with every standard library.
#pragma once

#include <cmath>
#include <cstdint>

namespace miketalk::face {

// One step of SplitMix64's output function: a good 64-bit mix of `x`.
inline uint64_t mix64(uint64_t x) {
  x = (x ^ (x >> 30)) * 0xBF58476D1CE4E5B9ull;
  x = (x ^ (x >> 27)) * 0x94D049BB133111EBull;
  return x ^ (x >> 31);
}

// A value for (a, b) that does not depend on anything else: the per-cue
// coins, so that whether a cue is taken does not depend on the order cues
// arrive in.
inline uint64_t hash2(uint64_t a, uint64_t b) { return mix64(mix64(a + 0x9E3779B97F4A7C15ull) ^ b); }

// A hash as a uniform number in [0, 1).
inline double unitFromHash(uint64_t h) { return static_cast<double>(h >> 11) * 0x1.0p-53; }

class Random {
 public:
  explicit Random(uint64_t seed) : state_(seed) {}

  uint64_t next() { return mix64(state_ += 0x9E3779B97F4A7C15ull); }
  double uniform() { return unitFromHash(next()); }  // [0, 1)
  double uniform(double lo, double hi) { return lo + (hi - lo) * uniform(); }
  double exponential(double mean) { return -mean * std::log1p(-uniform()); }
  // Gamma with shape 2 (the sum of two exponentials): intervals that are
  // rarely very short, unlike the exponential's.
  double gamma2(double mean) { return exponential(mean / 2) + exponential(mean / 2); }
  bool coin() { return (next() >> 63) != 0; }

 private:
  uint64_t state_;
};

}  // namespace miketalk::face
