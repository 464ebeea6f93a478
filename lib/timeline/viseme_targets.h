// SPDX-License-Identifier: LGPL-2.1-or-later
// First step of the frame plan: check an utterance timeline and turn its phones
// into viseme targets at integer sample positions (paper section 7: a diphone
// runs from the middle of one phone to the middle of the next).
#pragma once

#include <cstdint>
#include <vector>

#include "phones/phone_map.h"
#include "timeline/frame_plan.h"
#include "timeline/utterance.h"

namespace miketalk {

// Throws miketalk::Error when the timeline is unusable for a frame plan:
// malformed (timelineShapeProblem(), the rule the event parser applies too),
// no audio, another phone set than the map's, or a phone the map lacks.
void checkTimeline(const UtteranceTimeline& utterance, const PhoneMap& map);

// The targets of a checked timeline in time order: one per phone at its
// middle, two for a diphthong at the middles of its halves. Positions are
// input samples; out_sample and frame are left for the planner.
std::vector<VisemeTarget> visemeTargets(const UtteranceTimeline& utterance, const PhoneMap& map);

}  // namespace miketalk
