// SPDX-License-Identifier: LGPL-2.1-or-later
#include "recording/viseme_candidates.h"

#include <cmath>

#include "common/error.h"

namespace miketalk {

std::vector<VisemeCandidate> visemeCandidates(const UtteranceTimeline& timeline, const PhoneMap& map) {
  std::vector<VisemeCandidate> out;
  for (size_t k = 0; k < timeline.phones.size(); ++k) {
    const TimedPhone& p = timeline.phones[k];
    const std::vector<int>* targets = map.targets(p.name);
    if (targets == nullptr)
      throw Error(
          "the phone '" + p.name + "' is not in the phone map; give a map that covers the aligner's phones",
          p.name);
    const int64_t n = int64_t(targets->size());
    for (int64_t t = 0; t < n; ++t) {
      // Centre of part t of n: start + (2t + 1) / (2n) of the duration.
      const int64_t d = p.end_ns - p.start_ns;
      const int64_t time = p.start_ns + d * (2 * t + 1) / (2 * n);
      out.push_back({(*targets)[size_t(t)], time, k, p.start_ns + d * t / n, p.start_ns + d * (t + 1) / n});
    }
  }
  return out;
}

int frameAt(int64_t t_ns, double fps) { return int(std::lround(double(t_ns) * 1e-9 * fps)); }

std::vector<int> spanFrames(const VisemeCandidate& c, double fps, int reach) {
  const int centre = frameAt(c.time_ns, fps);
  std::vector<int> out;
  for (int k = centre - reach; k <= centre + reach; ++k) {
    const double t = double(k) / fps * 1e9;
    if (k == centre || (k >= 0 && t >= double(c.start_ns) && t <= double(c.end_ns))) out.push_back(k);
  }
  return out;
}

}  // namespace miketalk
