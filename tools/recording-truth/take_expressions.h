// SPDX-License-Identifier: LGPL-2.1-or-later
// The expressions of the synthetic recording (render --expressions): two
// blinks, a brow raise and a glance to each side at fixed times, each
// reaching full strength, so that from-video's expression layers can be
// checked against the subject's true renders of them (docs/recording.md,
// "Expressions"). The shapes are the living face's (lib/face/pulse.h): a
// blink closes in 100 ms, stays shut 40 ms and opens in 150 ms; brows rise
// over 150 ms, hold 700 ms and fall over 300 ms; a glance is a 60 ms saccade
// out, a 700 ms fixation and a 60 ms saccade back.
#pragma once

#include <cstdint>

#include "synth/synthetic_face.h"

namespace miketalk {

// The earliest take the schedule fits in (its last event ends before it).
constexpr double kExpressionTakeMinSeconds = 6.5;

// Sets a.blink, a.brow and a.gaze for time t_ns of the take.
void takeExpressions(int64_t t_ns, synth::Articulation& a);

}  // namespace miketalk
