// SPDX-License-Identifier: LGPL-2.1-or-later
// Utterance timeline -> viseme targets -> transitions V_i -> frames (paper
// section 7, eq. 8-10), with oversampling of transitions that move too far per
// frame and the audio stretch plan that keeps sync. Interface shared by
// lib/timeline (implements it) and gst/vismorph (uses it).
#pragma once

#include <cstdint>
#include <functional>
#include <vector>

#include "phones/phone_map.h"
#include "timeline/utterance.h"
#include "timeline/weighted_viseme.h"

namespace miketalk {

// How alpha runs through a transition (docs/lip-sync.md, "Schedule").
enum class AlphaSchedule {
  // The paper's eq. 10: alpha linear in time inside each transition, so the
  // mouth changes speed abruptly at every target.
  kLinear,
  // A monotone cubic (Fritsch-Carlson, in its PCHIP form) through the
  // cumulative mouth path at the targets: pixel speed is continuous at every
  // target, zero where a hold begins or ends, and each target is still
  // reached at its time.
  kMonotoneCubic,
};

struct FramePlanSettings {
  int fps_n = 30;  // frame rate fps_n / fps_d
  int fps_d = 1;
  // Where the utterance's output starts on the stream's one frame grid: ns
  // after the grid's origin (the segment start; >= 0). The plan's frames are
  // the grid frames n with n * fps_d / fps_n s in the utterance's output.
  int64_t start_ns = 0;
  AlphaSchedule schedule = AlphaSchedule::kLinear;
  // Largest displacement in pixels one frame may show; a transition that would
  // move more gets more frames and longer audio. 0 turns oversampling off.
  double max_displacement = 3.0;
  // Largest out/in sample ratio the displacement rule may give one segment
  // (>= 1); 0 = no limit. A model with huge flows would otherwise turn a
  // 60 ms diphone into seconds of drawn-out speech. Where the cap wins, the
  // per-frame displacement may exceed max_displacement.
  double max_stretch = 0.0;
};

// Largest displacement in pixels of the flow from viseme `from` to viseme `to`
// (FaceModel::maxDisplacement), indices of the phone map's visemes.
using MaxDisplacementFn = std::function<double(int from, int to)>;

// One stretch of the utterance: a hold of one viseme (from == to) or a
// transition between two targets' middles. Segments are contiguous and cover
// the input audio [0, samples) and the output audio [0, output_samples).
struct PlanSegment {
  int from_viseme = 0;
  int to_viseme = 0;
  int64_t in_start = 0;      // first input sample
  int64_t in_samples = 0;    // input samples of this segment
  int64_t out_start = 0;     // first output sample
  int64_t out_samples = 0;   // output samples: in_samples unless oversampled
  bool oversampled = false;  // out_samples > in_samples
  // Largest displacement of this transition in px (0 for from == to).
  double max_displacement = 0.0;
  // Of the added samples, those that move the next closed-lip target onto a
  // frame (docs/lip-sync.md, "Closed lips"); the rest come from the
  // displacement rule.
  int64_t closure_samples = 0;
  // Frames whose start falls in [out_start, out_start + out_samples).
  int64_t first_frame = 0;
  int64_t frame_count = 0;
  // The alpha schedule's shape: d(alpha)/ds at the segment's start and end,
  // s being the linear time fraction (1, 1 for the linear schedule; 0 where
  // the mouth is at rest). Pixel speed in px per output sample is
  // max_displacement / out_samples times this slope.
  double slope_start = 1.0;
  double slope_end = 1.0;
  // Path length in px of the transitions before this one (the mouth's
  // cumulative path at out_start).
  double path_start = 0.0;

  // Alpha and d(alpha)/ds at the time fraction s in [0, 1] (holds: 0).
  double alphaAt(double s) const;
  double slopeAt(double s) const;
};

// A viseme target: the middle of a phone, or of each half of a diphthong.
struct VisemeTarget {
  int viseme = 0;
  int phone = 0;           // index into UtteranceTimeline::phones
  int64_t in_sample = 0;   // position in the input audio
  int64_t out_sample = 0;  // position in the output audio
  // The frame nearest the target; for a closed-lip target, the nearest frame
  // that renders the closed-lip viseme exactly (see renders()).
  int64_t frame = -1;
};

struct PlannedFrame {
  int from_viseme = 0;
  int to_viseme = 0;
  double alpha = 0.0;  // morph parameter, eq. 10
  int segment = 0;     // index into FramePlan::segments
  // Alpha (or the visemes) were snapped so that this frame shows a closed-lip
  // target exactly (docs/lip-sync.md, "Closed lips").
  bool closed_lip = false;
  // Coarticulation (coarticulated_plan.h): when not empty, the frame shows
  // this convex blend of up to four visemes, heaviest first, instead of
  // from -> to at alpha (which stay the pairwise plan's, for reference).
  std::vector<WeightedViseme> blend;
  // The blend is a must-reach gesture alone (a p/b/m closure or an f/v lip
  // tuck at its centre, or a pairwise closure frame): never blurred.
  bool must_reach = false;

  // True when the frame's image is exactly viseme v (alpha 0 from v, alpha 1
  // into v, or a hold of v; with a blend: the blend is v alone).
  bool renders(int v) const {
    if (!blend.empty()) return blend.size() == 1 && blend[0].viseme == v;
    return (from_viseme == v && (to_viseme == v || alpha == 0.0)) || (to_viseme == v && alpha == 1.0);
  }
};

struct FramePlan {
  int sample_rate = 0;
  int fps_n = 30;
  int fps_d = 1;
  int64_t start_ns = 0;          // FramePlanSettings::start_ns
  int64_t first_grid_frame = 0;  // the grid index of frames[0]
  std::vector<PlanSegment> segments;
  // Frame k is grid frame n = first_grid_frame + k, at n * fps_d / fps_n s on
  // the grid, start_ns before that the utterance's output starts; frames
  // cover [0, output_samples) and no frame starts at or after it.
  std::vector<PlannedFrame> frames;
  int64_t output_samples = 0;
  int64_t input_samples = 0;
  std::vector<VisemeTarget> targets;
  std::vector<int> closed_lip_visemes;  // see closedLipVisemes()

  // Start of frame k in ns from the utterance's output start: the grid
  // time of frame n, floor(n * fps_d * 1e9 / fps_n) (gst_util_uint64_scale),
  // minus start_ns.
  int64_t frameTimeNs(int64_t k) const;
  // Frame k lasts until the next grid frame (past the output's end for the last).
  int64_t frameDurationNs(int64_t k) const;
  // Output duration in ns (output_samples / sample_rate, rounded down).
  int64_t outputDurationNs() const;
  // Start of frame k in output samples, rounded down.
  int64_t frameSample(int64_t k) const;
  // Start of frame k in output samples, exactly (as a double).
  double framePosition(int64_t k) const;
  // Output samples per frame period.
  double frameSamples() const;

  // The segment and its time fraction s at output position x (clamped to
  // [0, output_samples)); the mouth's path position in px there.
  int segmentAt(double x) const;
  double pathAt(double x) const;
  // The (from, to, alpha) the schedule gives at output position x.
  PlannedFrame frameAt(double x) const;
};

// The visemes of the map's bilabial phones (p, b, m, em): the lips close for
// them, and the plan makes sure a frame shows each closure.
std::vector<int> closedLipVisemes(const PhoneMap& map);

// Throws miketalk::Error when the timeline names a phone the map lacks or is
// inconsistent (phones not contiguous, not covering the audio).
FramePlan planFrames(const UtteranceTimeline& utterance, const PhoneMap& map,
                     const MaxDisplacementFn& max_displacement, const FramePlanSettings& settings);

}  // namespace miketalk
