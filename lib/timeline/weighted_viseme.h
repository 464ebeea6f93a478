// SPDX-License-Identifier: LGPL-2.1-or-later
// A frame's viseme weights: the convex blend that coarticulation
// (coarticulation.h) gives and the multi-way morph (lib/morph/multi_morph.h)
// renders. Phone map viseme indices.
#pragma once

#include <cstddef>
#include <vector>

namespace miketalk {

struct WeightedViseme {
  int viseme = 0;
  double weight = 0;
};

// Adds `weight` to viseme's entry (a new entry when it has none).
void addToBlend(std::vector<WeightedViseme>& blend, int viseme, double weight);

// Heaviest first (ties: lower viseme index first), entries of weight <= 0
// dropped, at most `limit` kept, renormalised to sum 1.
std::vector<WeightedViseme> normaliseBlend(std::vector<WeightedViseme> blend, size_t limit);

}  // namespace miketalk
