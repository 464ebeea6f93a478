// SPDX-License-Identifier: LGPL-2.1-or-later
// What a timeline may ask of its consumer, bounded by the audio it covers. A
// timeline arrives from outside (any element may send miketalk/utterance),
// and its counts decide how much vismorph holds and renders: an event that
// claims 3e9 samples, or 1e5 phones over one second (each transition gets at
// least a frame, so the output would be an hour long), must be refused with a
// message before anything is allocated for it.
#pragma once

#include <cstdint>
#include <string>

#include "timeline/frame_plan.h"
#include "timeline/utterance.h"

namespace miketalk {

// The longest utterance a consumer holds: ten minutes of audio (a sentence
// is seconds; Festival never makes more than a paragraph at once).
constexpr int64_t kMaxUtteranceSeconds = 600;
// Phones per second of audio: fast speech has about 15; the slack covers
// zero-length phones and very short utterances.
constexpr int64_t kMaxPhonesPerSecond = 50;
constexpr int64_t kPhoneSlack = 16;
// Output per input: oversampling lengthens an utterance's audio where the
// mouth moves far; more than this is a hostile or broken timeline.
constexpr int64_t kMaxOutputPerInput = 20;

// Empty when `u` asks for no more than the bounds above allow, else a
// sentence saying what it asks and what the bound is. `u`'s sample rate must
// be positive.
std::string timelineDemandProblem(const UtteranceTimeline& u);

// Empty when `plan` (made for `u`) stays within kMaxOutputPerInput times the
// input plus one second, else the problem.
std::string planDemandProblem(const FramePlan& plan, const UtteranceTimeline& u);

}  // namespace miketalk
