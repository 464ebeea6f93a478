// SPDX-License-Identifier: LGPL-2.1-or-later
// The picture of a coarticulated plan's weights (docs/lip-sync.md,
// "Coarticulation in vismorph"): the phones on the time axis, and under them
// each frame's viseme weights as a stacked bar, for the coarticulated plan
// and for the pairwise plan (coarticulation 0) of the same utterance.
#pragma once

#include <string>

#include "phones/phone_map.h"
#include "timeline/frame_plan.h"
#include "timeline/utterance.h"

namespace miketalk {

// `blended`: frames with blends (coarticulateFrames); `pairwise`: the same
// plan without. Throws miketalk::Error when the PNG cannot be written.
void drawWeightsPicture(const UtteranceTimeline& utterance, const PhoneMap& map, const FramePlan& blended,
                        const FramePlan& pairwise, double amount, const std::string& title,
                        const std::string& path);

}  // namespace miketalk
