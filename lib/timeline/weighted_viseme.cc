// SPDX-License-Identifier: LGPL-2.1-or-later
#include "timeline/weighted_viseme.h"

#include <algorithm>

namespace miketalk {

void addToBlend(std::vector<WeightedViseme>& blend, int viseme, double weight) {
  for (WeightedViseme& e : blend)
    if (e.viseme == viseme) {
      e.weight += weight;
      return;
    }
  blend.push_back({viseme, weight});
}

std::vector<WeightedViseme> normaliseBlend(std::vector<WeightedViseme> w, size_t limit) {
  std::sort(w.begin(), w.end(), [](const WeightedViseme& a, const WeightedViseme& b) {
    return a.weight != b.weight ? a.weight > b.weight : a.viseme < b.viseme;
  });
  while (!w.empty() && !(w.back().weight > 0)) w.pop_back();
  if (w.size() > limit) w.resize(limit);
  double sum = 0;
  for (const WeightedViseme& e : w) sum += e.weight;
  for (WeightedViseme& e : w) e.weight /= sum;
  return w;
}

}  // namespace miketalk
