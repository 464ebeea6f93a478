// SPDX-License-Identifier: LGPL-2.1-or-later
#include "timeline/timeline_rules.h"

#include <string>

#include "timeline/integer_time.h"

namespace miketalk {
namespace {

std::string phoneName(const UtteranceTimeline& u, size_t i) {
  return "phone " + std::to_string(i) + " ('" + u.phones[i].name + "')";
}

std::string ns(int64_t t) { return std::to_string(t) + " ns"; }

// A time lies at the sample nearest it (halves round up): the planner places
// targets so, and a producer rounding its own times to the nanosecond stays
// within half a sample of the buffer timestamps' floor.
int64_t sampleOf(const UtteranceTimeline& u, int64_t t) {
  return t < 0 ? -1 : nsToNearestSample(t, u.sample_rate);
}

std::string after(const UtteranceTimeline& u) {
  return ", after the audio's end at " + std::to_string(u.duration_ns()) + " ns (sample " +
         std::to_string(u.samples) + ")";
}

}  // namespace

std::string timelineShapeProblem(const UtteranceTimeline& u) {
  if (u.sample_rate <= 0 || u.sample_rate > kMaxTimelineSampleRate) {
    return "the utterance's sample rate is " + std::to_string(u.sample_rate) + " Hz; it must be 1 to " +
           std::to_string(kMaxTimelineSampleRate) + " Hz";
  }
  if (u.samples < 0)
    return "the utterance has " + std::to_string(u.samples) + " samples; it cannot be negative";
  // Beyond ~292 years of audio the ns arithmetic would overflow.
  if (u.samples > static_cast<int64_t>(u.sample_rate) * 1000000000LL) {
    return "the utterance claims " + std::to_string(u.samples) + " samples at " +
           std::to_string(u.sample_rate) + " Hz, more time than nanoseconds can count";
  }
  const int64_t end = u.duration_ns();
  if (u.samples > 0 && u.phones.empty())
    return "the utterance has no phones; its timeline must cover the audio with phones";
  for (size_t i = 0; i < u.phones.size(); ++i) {
    const TimedPhone& p = u.phones[i];
    if (p.name.empty()) return "phone " + std::to_string(i) + " has an empty name";
    if (i == 0 && p.start_ns != 0)
      return phoneName(u, 0) + " starts at " + ns(p.start_ns) + "; the first phone must start at 0";
    if (i > 0) {
      const TimedPhone& prev = u.phones[i - 1];
      if (p.start_ns != prev.end_ns) {
        const bool gap = p.start_ns > prev.end_ns;
        const int64_t amount = gap ? p.start_ns - prev.end_ns : prev.end_ns - p.start_ns;
        return phoneName(u, i) + " starts at " + ns(p.start_ns) + " but " + phoneName(u, i - 1) +
               " ends at " + ns(prev.end_ns) + ": " + (gap ? "a gap" : "an overlap") + " of " + ns(amount) +
               "; phones must be contiguous";
      }
    }
    if (p.end_ns < p.start_ns)
      return phoneName(u, i) + " ends at " + ns(p.end_ns) + ", before its start at " + ns(p.start_ns);
    if (sampleOf(u, p.end_ns) > u.samples) return phoneName(u, i) + " ends at " + ns(p.end_ns) + after(u);
  }
  if (!u.phones.empty() && sampleOf(u, u.phones.back().end_ns) != u.samples) {
    const TimedPhone& last = u.phones.back();
    return "the last phone ('" + last.name + "') ends at " + ns(last.end_ns) + " (sample " +
           std::to_string(sampleOf(u, last.end_ns)) + ") but the audio has " + std::to_string(u.samples) +
           " samples (" + ns(end) + " at " + std::to_string(u.sample_rate) +
           " Hz); the phones must cover the audio exactly";
  }
  int64_t previous_start = 0;
  for (size_t i = 0; i < u.words.size(); ++i) {
    const TimedWord& w = u.words[i];
    const std::string where = "word " + std::to_string(i) + " ('" + w.text + "')";
    if (w.start_ns < previous_start) {
      return where + " starts at " + ns(w.start_ns) + ", before " +
             (i == 0 ? std::string("the utterance") : "the word before it (" + ns(previous_start) + ")");
    }
    if (w.end_ns < w.start_ns)
      return where + " ends at " + ns(w.end_ns) + ", before its start at " + ns(w.start_ns);
    if (sampleOf(u, w.end_ns) > u.samples) return where + " ends at " + ns(w.end_ns) + after(u);
    previous_start = w.start_ns;
  }
  return {};
}

}  // namespace miketalk
