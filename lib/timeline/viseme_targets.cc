// SPDX-License-Identifier: LGPL-2.1-or-later
#include "timeline/viseme_targets.h"

#include <string>

#include "common/error.h"
#include "timeline/integer_time.h"

namespace miketalk {
namespace {

std::string where(const UtteranceTimeline& u) { return "utterance " + std::to_string(u.id); }

std::string phoneName(const UtteranceTimeline& u, size_t i) {
  return "phone " + std::to_string(i) + " ('" + u.phones[i].name + "')";
}

}  // namespace

void checkTimeline(const UtteranceTimeline& u, const PhoneMap& map) {
  if (u.sample_rate <= 0) {
    throw Error(
        "the utterance's sample rate is " + std::to_string(u.sample_rate) + " Hz; it must be positive",
        where(u));
  }
  if (u.samples <= 0) {
    throw Error("the utterance has no audio (" + std::to_string(u.samples) +
                    " samples); a frame plan needs at least one sample",
                where(u));
  }
  if (!u.phone_set.empty() && u.phone_set != map.phoneSet()) {
    throw Error("the utterance uses phone set '" + u.phone_set + "' but the phone map is for '" +
                    map.phoneSet() + "'; use a map (or model) built for the voice's phone set",
                where(u));
  }
  if (u.phones.empty()) {
    throw Error("the utterance has no phones; its timeline must cover the audio with phones", where(u));
  }
  if (u.phones.front().start_ns != 0) {
    throw Error(phoneName(u, 0) + " starts at " + std::to_string(u.phones.front().start_ns) +
                    " ns; the first phone must start at 0",
                where(u));
  }
  for (size_t i = 0; i < u.phones.size(); ++i) {
    const TimedPhone& p = u.phones[i];
    if (p.end_ns < p.start_ns) {
      throw Error(phoneName(u, i) + " ends at " + std::to_string(p.end_ns) + " ns, before its start at " +
                      std::to_string(p.start_ns) + " ns",
                  where(u));
    }
    if (i > 0) {
      const TimedPhone& prev = u.phones[i - 1];
      if (p.start_ns != prev.end_ns) {
        const bool gap = p.start_ns > prev.end_ns;
        const int64_t amount = gap ? p.start_ns - prev.end_ns : prev.end_ns - p.start_ns;
        throw Error(phoneName(u, i) + " starts at " + std::to_string(p.start_ns) + " ns but " +
                        phoneName(u, i - 1) + " ends at " + std::to_string(prev.end_ns) +
                        " ns: " + (gap ? "a gap" : "an overlap") + " of " + std::to_string(amount) +
                        " ns; phones must be contiguous",
                    where(u));
      }
    }
    if (map.targets(p.name) == nullptr) {
      throw Error(phoneName(u, i) + " is not in the phone map for phone set '" + map.phoneSet() +
                      "'; add it to the map or check the voice's phone set",
                  where(u));
    }
  }
  // The end is compared in samples: a timeline whose last end rounds to the
  // last sample covers the audio (duration_ns() itself is rounded down).
  const TimedPhone& last = u.phones.back();
  const int64_t end_sample = nsToNearestSample(last.end_ns, u.sample_rate);
  if (end_sample != u.samples) {
    throw Error("the last phone ('" + last.name + "') ends at " + std::to_string(last.end_ns) +
                    " ns (sample " + std::to_string(end_sample) + ") but the audio has " +
                    std::to_string(u.samples) + " samples (" + std::to_string(u.duration_ns()) + " ns at " +
                    std::to_string(u.sample_rate) + " Hz); the phones must cover the audio exactly",
                where(u));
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
