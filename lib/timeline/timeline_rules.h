// SPDX-License-Identifier: LGPL-2.1-or-later
// The one rule of what makes an utterance timeline well formed
// (docs/timeline-event.md, "Invariants"), for every reader: the
// miketalk/utterance event's parser (gst/timeline-event.cc) and the frame
// planner's checkTimeline() apply this function and nothing else, so an
// event the parser takes is one the planner takes, to the nanosecond.
#pragma once

#include <cstdint>
#include <string>

#include "timeline/utterance.h"

namespace miketalk {

constexpr int kMaxTimelineSampleRate = 1000000;

// Empty when `u` keeps every invariant, else the first it breaks, as a
// sentence naming the phone, word or field and the values:
// - 1 <= sample_rate <= kMaxTimelineSampleRate; 0 <= samples, and samples
//   short of 2^63 ns of audio;
// - audio (samples > 0) has phones; every phone has a name;
// - the first phone starts at 0, each starts exactly where the one before
//   ends, none ends before it starts;
// - ends are compared with the audio in samples, a time lying at the sample
//   nearest it (halves round up): no phone or word ends past sample
//   `samples`, and the last phone ends at it. So a last end anywhere in
//   [duration_ns() - half a sample, duration_ns() + half a sample) covers the
//   audio; festivalsrc writes exactly duration_ns() (floor(samples * 1e9 /
//   rate), the buffer timestamps' rule);
// - every word starts no earlier than 0 and than the word before it, and
//   ends no earlier than it starts.
std::string timelineShapeProblem(const UtteranceTimeline& u);

}  // namespace miketalk
