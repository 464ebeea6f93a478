// SPDX-License-Identifier: LGPL-2.1-or-later
// miketalk-plan's coarticulation figures (docs/lip-sync.md, "Coarticulation
// in vismorph"): the mouth's path length per second and its largest motion
// from one frame to the next, in px (blendDistance, the flows' bound), for
// the pairwise plan and the coarticulated one; and how many closures and lip
// tucks a frame shows alone, in each.
#pragma once

#include "timeline/coarticulation.h"
#include "timeline/frame_plan.h"

namespace miketalk {

void printCoarticulationReport(const FramePlan& pairwise, const FramePlan& blended, const Coarticulation& c,
                               const PhoneMap& map, const MaxDisplacementFn& displacement);

}  // namespace miketalk
