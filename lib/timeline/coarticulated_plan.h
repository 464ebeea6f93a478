// SPDX-License-Identifier: LGPL-2.1-or-later
// Coarticulation in the frame plan (docs/lip-sync.md, "Coarticulation in the
// frame plan"): every frame of a pairwise plan (frame_plan.h) gets the
// viseme weights of the dominance model (coarticulation.h) at its time,
// mixed with the pairwise plan's own (from, to, alpha) by `amount`. The plan
// stays integer-timed: a frame's time is its grid time in ns, mapped back to
// the input through the segments' in/out samples. Closures and lip tucks stay
// exact: the frame whose span holds a must-reach centre shows that viseme
// alone, and so does every frame the pairwise plan gave a closure to.
#pragma once

#include <cstdint>
#include <vector>

#include "timeline/coarticulation.h"
#include "timeline/exposure.h"
#include "timeline/frame_plan.h"

namespace miketalk {

// Throws miketalk::Error unless 0 <= amount <= 1.
void checkCoarticulationAmount(double amount);

// Input time (ns from the utterance's start) of output time out_ns (ns from
// its output start), through the piecewise-linear map of the segments; the
// identity where nothing is stretched. Rounded down.
int64_t inputTimeNs(const FramePlan& plan, int64_t out_ns);

// The inverse: output time (ns from the output start) of input time in_ns.
int64_t outputTimeNs(const FramePlan& plan, int64_t in_ns);

// The pairwise plan's frame as a blend: {(from, 1 - alpha), (to, alpha)},
// one entry for a hold or an alpha of 0 or 1.
std::vector<WeightedViseme> pairwiseBlend(const PlannedFrame& frame);

// Sets every frame's blend (0 < amount <= 1; 1: the dominance model alone).
// amount = 0 is the pairwise plan itself: callers leave the plan alone.
void coarticulateFrames(FramePlan& plan, const Coarticulation& coarticulation, double amount);

// The blend at output position x (samples, as FramePlan::frameAt), without
// the must-reach snapping of frames: for sub-frame samples of an exposure.
std::vector<WeightedViseme> blendAt(const FramePlan& plan, const Coarticulation& coarticulation,
                                    double amount, double x);

// An upper bound in px of how far any pixel moves between the morphs of two
// blends: min over the blends' visemes r of sum_m |a_m - b_m| * D(r, m), D
// the maximal displacement of the flow r -> m. (The blend's geometry is the
// weighted sum of a reference's flows, so the weight change times each flow
// bounds the move; any viseme may serve as the reference.)
double blendDistance(const std::vector<WeightedViseme>& a, const std::vector<WeightedViseme>& b,
                     const MaxDisplacementFn& max_displacement);

// The shutter on a coarticulated frame (exposure.h's rule): equal-weight
// blends at the middles of equal time steps of frame k's exposure, so many
// that no two neighbours are more than spacing_px apart (blendDistance); the
// frame's own blend alone when its exposure moves less, and always for a
// must-reach or closed-lip frame.
std::vector<std::vector<WeightedViseme>> blendedExposureSamples(const FramePlan& plan,
                                                                const Coarticulation& coarticulation,
                                                                double amount, int64_t k,
                                                                const ExposureSettings& settings,
                                                                const MaxDisplacementFn& max_displacement);

}  // namespace miketalk
