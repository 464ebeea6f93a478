// SPDX-License-Identifier: LGPL-2.1-or-later
// The shutter (docs/lip-sync.md, "Shutter"): a frame's image is the mean of the
// morph over its exposure, an interval of `shutter` frame periods centred on
// the frame's time on the plan's time axis (across segment joins). It is
// approximated by sub-frame morphs at equal time steps, so many that no pixel
// moves more than `spacing_px` between two of them; a frame whose mouth does
// not move that far during its exposure is one sharp morph, as without a
// shutter.
#pragma once

#include <cstdint>
#include <vector>

#include "timeline/frame_plan.h"

namespace miketalk {

struct ExposureSettings {
  double shutter = 0.0;     // exposure / frame period, in [0, 1]; 0: sharp frames
  double spacing_px = 1.0;  // largest move between two sub-frame morphs
  int max_samples = 64;     // most sub-frame morphs of one frame
};

// Throws miketalk::Error for a shutter outside [0, 1], a spacing <= 0 or a
// sample count < 1.
void checkExposureSettings(const ExposureSettings& settings);

// The exposure of frame k in output samples: [begin, end), clipped to the
// utterance's output.
struct ExposureInterval {
  double begin = 0.0;
  double end = 0.0;
};
ExposureInterval exposureOf(const FramePlan& plan, int64_t k, double shutter);

// What frame k is the mean of: equal-weight (from, to, alpha) samples at the
// middles of equal time steps of its exposure, or plan.frames[k] alone (a
// sharp frame) when the exposure moves the mouth no more than spacing_px, and
// always for a frame that shows a closed-lip target (closures stay exact).
std::vector<PlannedFrame> exposureSamples(const FramePlan& plan, int64_t k, const ExposureSettings& settings);

// The mouth's motion in px (along its path) that no exposure covers between
// frame k and frame k + 1: from the end of k's exposure to the start of
// k + 1's (the paper's per-frame displacement criterion restated for exposed
// frames; with shutter 0 it is the motion from frame to frame). 0 for the
// last frame.
double uncoveredMotion(const FramePlan& plan, int64_t k, double shutter);

}  // namespace miketalk
