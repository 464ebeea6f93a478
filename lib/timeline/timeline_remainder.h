// SPDX-License-Identifier: LGPL-2.1-or-later
// The part of an utterance's timeline from one of its samples on: what a
// consumer plans after a flushing seek into the utterance (festivalsrc sends
// the whole utterance's timeline again, then its audio from the seek point),
// so that the speech left is shown where it plays, not from the utterance's
// first phone (issue 14, section 6.5; docs/vismorph.md, "Seeking").
#pragma once

#include <cstdint>

#include "timeline/utterance.h"

namespace miketalk {

// `u` from sample `from` (0 < from < u.samples) on, as an utterance of its
// own: samples - from samples; the phones and words that end after `from`'s
// time, the one it falls in cut to start there, every time moved back by it,
// the last phone ending at the new duration_ns() and no time past it. Id,
// voice, phone set and rate are kept. `u` must be a valid timeline
// (timelineShapeProblem() empty); throws miketalk::Error when `from` is not
// inside the audio.
UtteranceTimeline remainingTimeline(const UtteranceTimeline& u, int64_t from);

}  // namespace miketalk
