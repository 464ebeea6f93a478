// SPDX-License-Identifier: LGPL-2.1-or-later
#include "timeline/timeline_remainder.h"

#include <algorithm>
#include <string>

#include "common/error.h"
#include "timeline/integer_time.h"

namespace miketalk {

UtteranceTimeline remainingTimeline(const UtteranceTimeline& u, int64_t from) {
  if (from <= 0 || from >= u.samples) {
    throw Error("sample " + std::to_string(from) + " is not inside the utterance's " +
                    std::to_string(u.samples) + " samples",
                "utterance " + std::to_string(u.id));
  }
  UtteranceTimeline out;
  out.id = u.id;
  out.voice = u.voice;
  out.phone_set = u.phone_set;
  out.sample_rate = u.sample_rate;
  out.samples = u.samples - from;
  const int64_t cut = samplesToNs(from, u.sample_rate);
  const int64_t end = out.duration_ns();
  // Times moved back by the cut, inside [0, end]: the cut's floor and the
  // new duration's floor may differ by a nanosecond.
  auto moved = [&](int64_t t) { return std::clamp<int64_t>(t - cut, 0, end); };
  for (const TimedPhone& p : u.phones) {
    if (p.end_ns <= cut) continue;
    out.phones.push_back({p.name, moved(p.start_ns), moved(p.end_ns)});
  }
  // The phones were contiguous up to the original end: so are these, and the
  // last ends exactly at the new end.
  if (!out.phones.empty()) out.phones.back().end_ns = end;
  for (const TimedWord& w : u.words) {
    if (w.end_ns <= cut) continue;
    out.words.push_back({w.text, moved(w.start_ns), moved(w.end_ns)});
  }
  return out;
}

}  // namespace miketalk
