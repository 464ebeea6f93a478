// SPDX-License-Identifier: LGPL-2.1-or-later
// Shortening an utterance's leading pause. Festival starts every utterance
// with a pause phone of 175-220 ms; a live stream is already silent when it
// starts speaking, so that pause is only delay between `speak` and the voice
// (docs/live.md, "Leading pause").
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "timeline/utterance.h"

namespace miketalk {

// When the first phone of `timeline` is `pause_phone` and lasts more than
// `keep_samples`, drops the start of it from `samples` so that it lasts
// `keep_samples`, and moves every later phone and word boundary earlier by the
// same time, so the phones still cover [0, duration_ns()] exactly. Returns the
// samples dropped (0: nothing changed).
int64_t shortenLeadingPause(UtteranceTimeline& timeline, std::vector<int16_t>& samples,
                            const std::string& pause_phone, int64_t keep_samples);

}  // namespace miketalk
