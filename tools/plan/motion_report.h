// SPDX-License-Identifier: LGPL-2.1-or-later
// miketalk-plan's motion figures (docs/lip-sync.md, "Schedule" and "Shutter"):
// the speed jump at each target and the motion no exposure covers.
#pragma once

#include "timeline/frame_plan.h"

namespace miketalk {

// Prints, for the plan: the largest and mean jump of pixel speed (px/frame)
// at the targets where the mouth keeps moving, from the schedule itself and
// from the frames' motion on either side of each target's frame; and the
// distribution of the uncovered motion per frame at `shutter`.
void printMotionReport(const FramePlan& plan, double shutter);

}  // namespace miketalk
