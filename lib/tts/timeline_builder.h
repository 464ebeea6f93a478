// SPDX-License-Identifier: LGPL-2.1-or-later
// Turns the times Festival reports for one utterance (segment ends in
// seconds, words as segment ranges) into a sample-exact UtteranceTimeline:
// phones contiguous from 0 to the end of the audio, every boundary on a sample.
// Pure arithmetic, kept apart from Festival so that it can be tested exactly.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "timeline/utterance.h"

namespace miketalk {

struct FestivalSegment {
  std::string name;
  double end_seconds = 0.0;  // Festival's "end" feature of the Segment item
};

struct FestivalWord {
  std::string text;
  int first_segment = -1;  // index into the segments; -1 when the word has none
  int last_segment = -1;
};

// A pitch accent on a syllable (Festival's Intonation relation: an IntEvent
// whose name is a ToBI accent, with a '*', or the Simple method's
// "Accented"), as the syllable's segment range.
struct FestivalAccent {
  std::string label;
  int word = -1;  // index into the words
  int first_segment = -1;
  int last_segment = -1;
};

// Sample index of each segment's end: rounded to the nearest sample, made
// non-decreasing, clamped to [0, samples], and the last one forced to
// `samples` so that the phones cover the audio exactly (Festival's diphone
// voices end their audio a few ms after the last segment; HTS voices on a
// 5 ms frame grid).
std::vector<int64_t> segmentEndSamples(const std::vector<FestivalSegment>& segments, int sample_rate,
                                       int64_t samples);

// ns from the utterance start of sample `index`, rounded down: the same
// integer scaling as UtteranceTimeline::duration_ns() and buffer timestamps.
int64_t sampleToNs(int64_t index, int sample_rate);

// The timeline of one utterance. Phones take the segments' names; a word
// spans its segments; a word without segments is an empty span at the end of
// the word before it (0 for the first). Throws miketalk::Error when
// sample_rate <= 0, samples < 0, samples > 0 with no segments, or a word's
// segment range is outside the segments. Accents take their syllable's span;
// an accent whose word or segments are outside the utterance's is left out
// (the accents are optional, the utterance is not).
UtteranceTimeline buildUtteranceTimeline(const std::vector<FestivalSegment>& segments,
                                         const std::vector<FestivalWord>& words, int sample_rate,
                                         int64_t samples, const std::vector<FestivalAccent>& accents = {});

// Whether the name of an IntEvent of Festival's Intonation relation is a
// pitch accent (not a boundary tone such as "L-L%" or a phrase accent "H-").
bool isPitchAccent(const std::string& intevent_name);

}  // namespace miketalk
