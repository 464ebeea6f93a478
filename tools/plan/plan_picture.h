// SPDX-License-Identifier: LGPL-2.1-or-later
// The picture of a frame plan (docs/lip-sync.md): phones and viseme targets
// on the input time axis, the segments on the output axis with the stretch
// between them, alpha per frame, closed-lip frames and the frames that
// oversampling added.
#pragma once

#include <string>

#include "phones/phone_map.h"
#include "timeline/frame_plan.h"
#include "timeline/utterance.h"

namespace miketalk {

// `plain` is the same utterance planned with oversampling off (it shows
// where frames were added). Throws miketalk::Error when the PNG cannot be written.
void drawPlanPicture(const UtteranceTimeline& utterance, const PhoneMap& map, const FramePlan& plan,
                     const FramePlan& plain, const std::string& title, const std::string& path);

}  // namespace miketalk
