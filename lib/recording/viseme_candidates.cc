// SPDX-License-Identifier: LGPL-2.1-or-later
#include "recording/viseme_candidates.h"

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
      const int64_t time = p.start_ns + (p.end_ns - p.start_ns) * (2 * t + 1) / (2 * n);
      out.push_back({(*targets)[size_t(t)], time, k});
    }
  }
  return out;
}

}  // namespace miketalk
