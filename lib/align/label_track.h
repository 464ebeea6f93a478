// SPDX-License-Identifier: LGPL-2.1-or-later
// What a label file says about a recording: radio phones (or the radio phone
// standing for a viseme) and words, in integer nanoseconds from the audio's
// first sample. Every reader in label_formats.h produces one.
#pragma once

#include <cstdint>
#include <limits>
#include <string>
#include <vector>

#include "timeline/utterance.h"

namespace miketalk {

// A label with no end of its own (the last mark of a start-only format such
// as Polly's or Azure's) lasts until the audio ends.
constexpr int64_t kOpenEnd = std::numeric_limits<int64_t>::max();

struct LabelPhone {
  std::string phone;  // a phone of Festival's radio set (PhoneMap::radioPhones())
  int64_t start_ns = 0;
  int64_t end_ns = 0;  // > start_ns, or kOpenEnd
  int line = 0;        // line of the file it came from (1-based), for messages
};

struct LabelTrack {
  std::string source;  // the file (or "<string>"), for messages
  std::string format;  // labelFormatName() of the format it was read as
  // Sorted, non-overlapping; gaps between them are silence.
  std::vector<LabelPhone> phones;
  // Sorted by start; may be empty (formats without words).
  std::vector<TimedWord> words;
};

}  // namespace miketalk
