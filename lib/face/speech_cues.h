// SPDX-License-Identifier: LGPL-2.1-or-later
// What the living face takes from one utterance: when it is spoken, where
// its pauses and its end are (blinks gather there) and which words and
// syllables carry a pitch accent (brow raises, nods), in output time.
#pragma once

#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "timeline/frame_plan.h"
#include "timeline/utterance.h"

namespace miketalk::face {

struct AccentCue {
  int64_t word_start_ns = 0;  // the accented word
  int64_t word_end_ns = 0;
  int64_t syllable_ns = 0;  // start of its first accented syllable
};

struct SpeechCues {
  int64_t start_ns = 0;  // the utterance's output
  int64_t end_ns = 0;
  std::vector<int64_t> pauses_ns;  // starts of pauses inside it
  int64_t sentence_end_ns = 0;     // end of its last word (its end when it has none)
  std::vector<AccentCue> accents;  // one per accented word, in order
};

// A silence phone inside an utterance at least this long is a pause.
constexpr int64_t kMinPauseNs = 100000000;

// Maps a time of the utterance's input (ns from its first sample) to its
// output (ns from the stream's origin).
using OutputTimeFn = std::function<int64_t(int64_t input_ns)>;

// Cues of `utterance`; `is_silence` tells the phones that are silence
// (the phone map's '#' phones).
SpeechCues speechCues(const UtteranceTimeline& utterance,
                      const std::function<bool(const std::string&)>& is_silence,
                      const OutputTimeFn& to_output);

// The output time of input time `input_ns` of a planned utterance whose
// output starts at `out_start_ns`: through the plan's stretch, segment by
// segment (linear inside each), rounded down.
int64_t planOutputNs(const FramePlan& plan, int64_t out_start_ns, int64_t input_ns);

}  // namespace miketalk::face
