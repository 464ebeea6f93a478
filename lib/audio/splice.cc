// SPDX-License-Identifier: LGPL-2.1-or-later
#include "audio/splice.h"

#include <cmath>

namespace miketalk {

int64_t bestAlignment(const std::vector<float>& fixed, int64_t fixed_at, const std::vector<float>& moving,
                      int64_t lo, int64_t hi, int64_t preferred, int64_t length) {
  const int64_t n_fixed = static_cast<int64_t>(fixed.size());
  const int64_t n_moving = static_cast<int64_t>(moving.size());
  if (length <= 0 || fixed_at < 0 || fixed_at + length > n_fixed) return preferred;
  double fixed_energy = 0.0;
  for (int64_t i = 0; i < length; ++i)
    fixed_energy += static_cast<double>(fixed[fixed_at + i]) * fixed[fixed_at + i];

  const double span = static_cast<double>(std::max<int64_t>(1, hi - lo));
  int64_t best = preferred;
  double best_score = -1e300;
  for (int64_t offset = lo; offset <= hi; ++offset) {
    if (offset < 0 || offset + length > n_moving) continue;
    double cross = 0.0, energy = 0.0;
    for (int64_t i = 0; i < length; ++i) {
      const double m = moving[offset + i];
      cross += m * fixed[fixed_at + i];
      energy += m * m;
    }
    const double denom = std::sqrt(energy * fixed_energy);
    const double ncc = denom > 1e-12 ? cross / denom : 0.0;
    // A pull of at most 0.05 towards the preferred offset: between equally
    // good matches (a periodic signal has one per pitch period) take the
    // nearest, and in silence stay where expected.
    const double score = ncc - 0.05 * std::abs(static_cast<double>(offset - preferred)) / span;
    if (score > best_score) {
      best_score = score;
      best = offset;
    }
  }
  return best;
}

float crossfadeWeight(int64_t i, int64_t length) {
  if (length <= 1) return 1.0f;
  const double phase = static_cast<double>(i) / static_cast<double>(length - 1);
  return static_cast<float>(0.5 - 0.5 * std::cos(M_PI * phase));
}

}  // namespace miketalk
