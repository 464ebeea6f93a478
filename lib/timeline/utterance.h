// SPDX-License-Identifier: LGPL-2.1-or-later
// One utterance's timeline as the text-to-speech side reports it and the
// face side consumes it (the payload of the `miketalk/utterance` event).
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "timeline/integer_time.h"

namespace miketalk {

struct TimedPhone {
  std::string name;      // phone of `phone_set`, e.g. "hh"
  int64_t start_ns = 0;  // relative to the utterance start
  int64_t end_ns = 0;
};

struct TimedWord {
  std::string text;
  int64_t start_ns = 0;  // relative to the utterance start
  int64_t end_ns = 0;
};

// A pitch accent (Festival's Intonation relation): the accented syllable's
// span and the word it belongs to.
struct TimedAccent {
  std::string label;     // e.g. "H*", "L+H*" (ToBI), "Accented" (Festival's Simple intonation)
  int word = 0;          // index into UtteranceTimeline::words
  int64_t start_ns = 0;  // the syllable, relative to the utterance start
  int64_t end_ns = 0;
};

struct UtteranceTimeline {
  uint64_t id = 0;
  std::string voice;      // Festival voice name, e.g. "kal_diphone"
  std::string phone_set;  // e.g. "radio"
  int sample_rate = 0;    // of the utterance's audio
  int64_t samples = 0;    // length of the utterance's audio in samples
  // Phones are contiguous and cover [0, duration_ns()] exactly.
  std::vector<TimedPhone> phones;
  std::vector<TimedWord> words;
  // Optional (a producer may know none): in order of start.
  std::vector<TimedAccent> accents;

  // samples / sample_rate in ns, rounded down (the same integer scaling the
  // elements use for buffer timestamps).
  int64_t duration_ns() const { return samplesToNs(samples, sample_rate); }
};

}  // namespace miketalk
