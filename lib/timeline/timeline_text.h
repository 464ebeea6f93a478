// SPDX-License-Identifier: LGPL-2.1-or-later
// Utterance timelines as text, for tools and tests (docs/lip-sync.md, "Input
// files"): the project's own small format, and Festival's segment label
// files (utt.save.segs, xlabel format).
#pragma once

#include <cstdint>
#include <string>

#include "timeline/utterance.h"

namespace miketalk {

// The timeline format: '#' starts a comment, blank lines are ignored;
//   rate <Hz>
//   samples <count>
//   [phone-set <name>]
//   <phone> <start_ns> <end_ns>     (one per phone, in order)
// Throws miketalk::Error naming `source` and the line at fault. The result is
// not checked for gaps or coverage: planFrames() does that.
UtteranceTimeline parseTimelineText(const std::string& text, const std::string& source);

// A Festival segment label file: header lines up to a line '#', then
// '<end seconds> <colour> <phone>' per phone, each starting where the last
// ended. Times are read as exact decimals (no float). `samples` < 0 takes
// the audio's length from the last end; a longer `samples` extends the last
// phone to cover it (Festival's waves run past their last label).
UtteranceTimeline parseFestivalLabels(const std::string& text, const std::string& source, int sample_rate,
                                      int64_t samples);

// Writes `timeline` in the timeline format (parseTimelineText reads it back).
std::string formatTimelineText(const UtteranceTimeline& timeline);

}  // namespace miketalk
