// SPDX-License-Identifier: LGPL-2.1-or-later
#include "timeline/viseme_targets.h"

#include <string>

#include "common/error.h"
#include "timeline/integer_time.h"
#include "timeline/timeline_rules.h"

namespace miketalk {
namespace {

std::string where(const UtteranceTimeline& u) { return "utterance " + std::to_string(u.id); }

std::string phoneName(const UtteranceTimeline& u, size_t i) {
  return "phone " + std::to_string(i) + " ('" + u.phones[i].name + "')";
}

}  // namespace

void checkTimeline(const UtteranceTimeline& u, const PhoneMap& map) {
  if (u.samples <= 0) {
    throw Error("the utterance has no audio (" + std::to_string(u.samples) +
                    " samples); a frame plan needs at least one sample",
                where(u));
  }
  // The shape of the timeline: the one rule the event parser applies too.
  const std::string problem = timelineShapeProblem(u);
  if (!problem.empty()) throw Error(problem, where(u));
  if (!u.phone_set.empty() && u.phone_set != map.phoneSet()) {
    throw Error("the utterance uses phone set '" + u.phone_set + "' but the phone map is for '" +
                    map.phoneSet() + "'; use a map (or model) built for the voice's phone set",
                where(u));
  }
  for (size_t i = 0; i < u.phones.size(); ++i) {
    if (map.targets(u.phones[i].name) == nullptr) {
      throw Error(phoneName(u, i) + " is not in the phone map for phone set '" + map.phoneSet() +
                      "'; add it to the map or check the voice's phone set",
                  where(u));
    }
  }
}

std::vector<VisemeTarget> visemeTargets(const UtteranceTimeline& u, const PhoneMap& map) {
  std::vector<VisemeTarget> targets;
  targets.reserve(u.phones.size() + 4);
  for (size_t i = 0; i < u.phones.size(); ++i) {
    const int64_t a = nsToNearestSample(u.phones[i].start_ns, u.sample_rate);
    const int64_t b = nsToNearestSample(u.phones[i].end_ns, u.sample_rate);
    const std::vector<int>& visemes = *map.targets(u.phones[i].name);
    VisemeTarget t;
    t.phone = static_cast<int>(i);
    if (visemes.size() == 1) {
      t.viseme = visemes[0];
      t.in_sample = a + (b - a) / 2;
      targets.push_back(t);
    } else {
      // A diphthong: each nucleus is the target of its half of the phone.
      t.viseme = visemes[0];
      t.in_sample = a + (b - a) / 4;
      targets.push_back(t);
      t.viseme = visemes[1];
      t.in_sample = a + (3 * (b - a)) / 4;
      targets.push_back(t);
    }
  }
  return targets;
}

}  // namespace miketalk
