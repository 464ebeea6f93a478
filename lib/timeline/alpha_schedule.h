// SPDX-License-Identifier: LGPL-2.1-or-later
// How alpha runs through each transition of a frame plan (docs/lip-sync.md,
// "Schedule"): the paper's linear eq. 10, or a monotone cubic through the
// cumulative mouth path at the targets so that pixel speed is continuous.
#pragma once

#include <vector>

#include "timeline/frame_plan.h"

namespace miketalk {

// Sets every segment's path_start, slope_start and slope_end from its
// out_start, out_samples and max_displacement. The linear schedule keeps
// slopes 1 (alpha = s exactly). The monotone cubic takes PCHIP tangents
// (Fritsch-Carlson's monotone cubic with Fritsch-Butland's weighted harmonic
// mean) of the path P(t) through the knots at the segment joins: 0 at the
// utterance's ends and next to a hold, so the mouth starts and stops at
// rest. Without the model's displacements (`have_displacement` false) every
// transition weighs 1 px; a transition of 0 px stays linear.
void applySchedule(AlphaSchedule schedule, bool have_displacement, std::vector<PlanSegment>& segments);

// The cubic Hermite alpha of a transition at the time fraction s in [0, 1]
// with end slopes m0, m1 (d(alpha)/ds): exactly 0 at s = 0 and exactly s when
// m0 = m1 = 1. Monotone for m0, m1 in [0, 3].
double hermiteAlpha(double s, double m0, double m1);
double hermiteSlope(double s, double m0, double m1);

}  // namespace miketalk
