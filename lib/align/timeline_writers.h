// SPDX-License-Identifier: LGPL-2.1-or-later
// Timelines out, for 2D rigs, game engines and subtitles (miketalk-timeline):
// the project's own JSON, WebVTT and SRT word cues, Rhubarb Lip Sync TSV and
// JSON mouth cues. Times are integer ns in; each format's rounding is its own
// (docs/speechalign.md, "miketalk-timeline").
#pragma once

#include <string>

#include "align/label_track.h"

namespace miketalk {

// A whole recording's timeline: phones sorted and non-overlapping (gaps are
// pauses), words, and the audio's duration (an open-ended last label ends there).
struct WrittenTimeline {
  LabelTrack track;
  int64_t duration_ns = 0;
};

std::string writeTimelineJson(const WrittenTimeline& t);
std::string writeWebVtt(const WrittenTimeline& t);
std::string writeSrt(const WrittenTimeline& t);
std::string writeRhubarbTsv(const WrittenTimeline& t);
std::string writeRhubarbJson(const WrittenTimeline& t);

// The Rhubarb mouth shape (A-H, X) of a radio phone; radioPhoneForRhubarbShape
// of the result has the same shape.
char rhubarbShapeForPhone(const std::string& phone);

}  // namespace miketalk
