// SPDX-License-Identifier: LGPL-2.1-or-later
// The frame plan (paper section 7, eq. 8-10) with oversampling and closed-lip
// frames; docs/lip-sync.md explains the definitions this file implements.
#include "timeline/frame_plan.h"

#include <algorithm>
#include <cmath>
#include <string>

#include "common/error.h"
#include "timeline/alpha_schedule.h"
#include "timeline/frame_grid.h"
#include "timeline/integer_time.h"
#include "timeline/viseme_targets.h"

namespace miketalk {
namespace {

// floor and ceil of a / b for b > 0 and any sign of a.
__int128 floorDiv(__int128 a, __int128 b) { return a >= 0 ? a / b : -((-a + b - 1) / b); }
__int128 ceilDiv(__int128 a, __int128 b) { return a >= 0 ? (a + b - 1) / b : -((-a) / b); }

// Frame k of the plan is grid frame n = n0 + k, which starts at output sample
// q_k = (n * fps_d / fps_n - start_ns / 1e9) * rate, a rational number of
// samples; all comparisons with it are done on integers scaled by
// fps_n * 1e9 (for start_ns = 0 this is k * rate * fps_d / fps_n).
struct FrameClock {
  __int128 per_frame = 1;   // fps_d * 1e9 * rate
  __int128 offset = 0;      // start_ns * fps_n * rate
  __int128 per_sample = 1;  // fps_n * 1e9
  int64_t n0 = 0;           // first grid frame at or after the output start

  FrameClock(int rate, const FramePlanSettings& s) {
    per_frame = static_cast<__int128>(s.fps_d) * 1000000000 * rate;
    offset = static_cast<__int128>(s.start_ns) * s.fps_n * rate;
    per_sample = static_cast<__int128>(s.fps_n) * 1000000000;
    n0 = static_cast<int64_t>(ceilDiv(offset, per_frame));
  }
  // Smallest k with q_k >= x.
  int64_t firstAtOrAfter(int64_t x) const {
    return static_cast<int64_t>(ceilDiv(scaledSample(x) + offset, per_frame)) - n0;
  }
  // Smallest k with q_k > x.
  int64_t firstAfter(int64_t x) const {
    return static_cast<int64_t>(floorDiv(scaledSample(x) + offset, per_frame)) + 1 - n0;
  }
  // ceil(q_k): the first sample at or after frame k's start.
  int64_t ceilSample(int64_t k) const { return static_cast<int64_t>(ceilDiv(scaled(k), per_sample)); }
  // q_k * fps_n * 1e9, exact.
  __int128 scaled(int64_t k) const { return static_cast<__int128>(n0 + k) * per_frame - offset; }
  __int128 scaledSample(int64_t x) const { return static_cast<__int128>(x) * per_sample; }
  double frameSamples() const { return static_cast<double>(per_frame) / static_cast<double>(per_sample); }
};

// A closure: consecutive targets of one closed-lip viseme. Between them the
// plan shows only that viseme, so one frame anywhere in the span shows it.
struct Closure {
  int viseme = 0;
  int first_target = 0;
  int last_target = 0;
  int64_t in_begin = 0;  // the span in input samples: from the first target
  int64_t in_end = 0;    // (or 0) to the last (or the end of the audio)
  int64_t out_begin = 0;
  int64_t out_end = 0;
};

void checkSettings(const FramePlanSettings& s, const MaxDisplacementFn& fn) {
  if (s.fps_n <= 0 || s.fps_d <= 0) {
    throw Error("frame rate " + std::to_string(s.fps_n) + "/" + std::to_string(s.fps_d) +
                    " is not positive; use a rate such as 30/1",
                "frame plan settings");
  }
  if (!(s.max_displacement >= 0.0) || !std::isfinite(s.max_displacement)) {
    throw Error("max-displacement " + std::to_string(s.max_displacement) +
                    " is not a finite number of pixels >= 0 (0 turns oversampling off)",
                "frame plan settings");
  }
  if (!std::isfinite(s.max_stretch) || !(s.max_stretch == 0.0 || s.max_stretch >= 1.0)) {
    throw Error("max-stretch " + std::to_string(s.max_stretch) + " must be >= 1, or 0 for no limit",
                "frame plan settings");
  }
  if (s.start_ns < 0) {
    throw Error("the utterance's start on the frame grid is " + std::to_string(s.start_ns) +
                    " ns; it must be >= 0 (the grid starts at the segment start)",
                "frame plan settings");
  }
  if (s.max_displacement > 0.0 && !fn) {
    throw Error(
        "oversampling needs the model's maximal displacements but none were given; "
        "pass a MaxDisplacementFn or set max-displacement to 0",
        "frame plan settings");
  }
}

bool contains(const std::vector<int>& set, int v) {
  return std::find(set.begin(), set.end(), v) != set.end();
}

// Holds before the first and after the last target, transitions between
// consecutive targets (eq. 8: each starts where the previous ends). Segments
// of no input samples (targets at the same sample) show no frame and carry no
// audio, so they are left out; the rest stay contiguous.
std::vector<PlanSegment> segmentsOf(const std::vector<VisemeTarget>& targets, int64_t samples) {
  std::vector<PlanSegment> segments;
  auto add = [&](int from, int to, int64_t begin, int64_t end) {
    if (end <= begin) return;
    PlanSegment s;
    s.from_viseme = from;
    s.to_viseme = to;
    s.in_start = begin;
    s.in_samples = end - begin;
    segments.push_back(s);
  };
  add(targets.front().viseme, targets.front().viseme, 0, targets.front().in_sample);
  for (size_t j = 0; j + 1 < targets.size(); ++j) {
    add(targets[j].viseme, targets[j + 1].viseme, targets[j].in_sample, targets[j + 1].in_sample);
  }
  add(targets.back().viseme, targets.back().viseme, targets.back().in_sample, samples);
  return segments;
}

std::vector<Closure> closuresOf(const std::vector<VisemeTarget>& targets, const std::vector<int>& closed,
                                int64_t samples) {
  std::vector<Closure> closures;
  const int n = static_cast<int>(targets.size());
  for (int j = 0; j < n;) {
    if (!contains(closed, targets[j].viseme)) {
      ++j;
      continue;
    }
    Closure c;
    c.viseme = targets[j].viseme;
    c.first_target = j;
    while (j + 1 < n && targets[j + 1].viseme == c.viseme) ++j;
    c.last_target = j;
    // The holds show the first and last targets' viseme up to the audio's ends.
    c.in_begin = c.first_target == 0 ? 0 : targets[c.first_target].in_sample;
    c.in_end = c.last_target == n - 1 ? samples : targets[c.last_target].in_sample;
    closures.push_back(c);
    ++j;
  }
  return closures;
}

// Output position of an input position that is a segment boundary (every
// target and closure end is one).
int64_t outputOfBoundary(const std::vector<PlanSegment>& segments, int64_t in, int64_t output_samples) {
  for (const PlanSegment& s : segments) {
    if (s.in_start == in) return s.out_start;
    if (s.in_start + s.in_samples == in) return s.out_start + s.out_samples;
  }
  return in == 0 ? 0 : output_samples;
}

std::string visemeName(const PhoneMap& map, int v) { return "'" + map.visemes()[v] + "'"; }

// Output samples the displacement rule gives a transition: the alpha step of
// one frame, frame_samples / out, times its largest displacement must not
// exceed max_displacement.
int64_t displacementSamples(const PlanSegment& s, double displacement, const FramePlanSettings& settings,
                            const FrameClock& clock, const PhoneMap& map) {
  if (settings.max_displacement <= 0.0 || displacement <= 0.0) return s.in_samples;
  const double frame_samples = clock.frameSamples();
  const double needed = std::ceil(displacement * frame_samples / settings.max_displacement);
  if (!(needed < 1e15)) {
    throw Error("the transition from viseme " + visemeName(map, s.from_viseme) + " to " +
                    visemeName(map, s.to_viseme) + " moves " + std::to_string(displacement) +
                    " px, which would need " + std::to_string(needed) +
                    " output samples; check the model's flow statistics or raise max-displacement",
                "frame plan");
  }
  int64_t out = std::max(s.in_samples, static_cast<int64_t>(needed));
  if (settings.max_stretch > 0.0) {
    const int64_t cap =
        static_cast<int64_t>(std::floor(static_cast<double>(s.in_samples) * settings.max_stretch));
    out = std::min(out, std::max(s.in_samples, cap));
  }
  return out;
}

// Frame k's visemes and alpha (eq. 10) in segment i: the time since the
// segment's start over its length, both in output samples times fps_n.
PlannedFrame frameIn(const PlanSegment& s, int index, int64_t k, const FrameClock& clock) {
  PlannedFrame f;
  f.from_viseme = s.from_viseme;
  f.to_viseme = s.to_viseme;
  f.segment = index;
  if (s.from_viseme != s.to_viseme) {
    const __int128 elapsed = clock.scaled(k) - clock.scaledSample(s.out_start);
    const __int128 length = clock.scaledSample(s.out_samples);
    f.alpha = s.alphaAt(static_cast<double>(elapsed) / static_cast<double>(length));
  }
  return f;
}

// Makes sure a closure nobody sees gets its frame: the frame nearest the span
// shows the closed-lip viseme exactly (alpha 1 on the way in, 0 on the way
// out, or the viseme itself when the nearest frame is further away).
void snapClosure(const Closure& c, const std::vector<PlanSegment>& segments, const FrameClock& clock,
                 std::vector<PlannedFrame>& frames) {
  const int64_t total = static_cast<int64_t>(frames.size());
  const int64_t first_inside = clock.firstAtOrAfter(c.out_begin);
  if (first_inside < total && clock.scaled(first_inside) <= clock.scaledSample(c.out_end)) return;

  const int64_t before = first_inside - 1;  // last frame before the span, if >= 0
  const int64_t after = first_inside;       // first frame after it, if < total
  int64_t k = before;
  if (before < 0) {
    k = after;
  } else if (after < total) {
    const __int128 gap_before = clock.scaledSample(c.out_begin) - clock.scaled(before);
    const __int128 gap_after = clock.scaled(after) - clock.scaledSample(c.out_end);
    if (gap_after < gap_before) k = after;
  }
  if (k < 0 || k >= total) return;
  PlannedFrame& f = frames[static_cast<size_t>(k)];
  const PlanSegment& s = segments[static_cast<size_t>(f.segment)];
  if (s.to_viseme == c.viseme && s.in_start + s.in_samples == c.in_begin) {
    f.alpha = 1.0;
  } else if (s.from_viseme == c.viseme && s.in_start == c.in_end) {
    f.alpha = 0.0;
  } else {
    f.from_viseme = f.to_viseme = c.viseme;
    f.alpha = 0.0;
  }
  f.closed_lip = true;
}

// The frame whose start is nearest an output position; a tie goes to the earlier.
int64_t nearestFrame(const FramePlan& plan, const FrameClock& clock, int64_t out_sample) {
  const int64_t total = static_cast<int64_t>(plan.frames.size());
  const int64_t after = clock.firstAtOrAfter(out_sample);
  const int64_t before = after - 1;
  if (after >= total) return total - 1;
  if (before < 0) return after;
  const __int128 gap_after = clock.scaled(after) - clock.scaledSample(out_sample);
  const __int128 gap_before = clock.scaledSample(out_sample) - clock.scaled(before);
  return gap_after < gap_before ? after : before;
}

// The frame that shows target t: the nearest frame, or for a closed-lip
// target the nearest one that renders its viseme exactly.
int64_t frameOfTarget(const FramePlan& plan, const FrameClock& clock, const VisemeTarget& t) {
  const int64_t total = static_cast<int64_t>(plan.frames.size());
  const int64_t k = nearestFrame(plan, clock, t.out_sample);
  if (!contains(plan.closed_lip_visemes, t.viseme)) return k;
  for (int64_t d = 0; d < total; ++d) {
    for (int64_t c : {k - d, k + d}) {
      if (c >= 0 && c < total && plan.frames[static_cast<size_t>(c)].renders(t.viseme)) return c;
    }
  }
  return -1;
}

}  // namespace

std::vector<int> closedLipVisemes(const PhoneMap& map) {
  std::vector<int> visemes;
  for (const char* phone : {"p", "b", "m", "em"}) {
    const std::vector<int>* t = map.targets(phone);
    if (t == nullptr) continue;
    for (int v : *t) {
      if (!contains(visemes, v)) visemes.push_back(v);
    }
  }
  return visemes;
}

namespace {
int64_t gridNs(int64_t n, int fps_n, int fps_d) { return gridFrameNs(n, fps_n, fps_d); }
}  // namespace

int64_t FramePlan::frameTimeNs(int64_t k) const {
  return fps_n > 0 ? gridNs(first_grid_frame + k, fps_n, fps_d) - start_ns : 0;
}

int64_t FramePlan::frameDurationNs(int64_t k) const {
  return fps_n > 0
             ? gridNs(first_grid_frame + k + 1, fps_n, fps_d) - gridNs(first_grid_frame + k, fps_n, fps_d)
             : 0;
}

int64_t FramePlan::outputDurationNs() const {
  return sample_rate > 0 ? scaleFloor(output_samples, 1000000000, sample_rate) : 0;
}

int64_t FramePlan::frameSample(int64_t k) const {
  if (fps_n <= 0) return 0;
  FramePlanSettings s;
  s.fps_n = fps_n;
  s.fps_d = fps_d;
  s.start_ns = start_ns;
  const FrameClock clock(sample_rate, s);
  return static_cast<int64_t>(floorDiv(clock.scaled(k), clock.per_sample));
}

double FramePlan::framePosition(int64_t k) const {
  if (fps_n <= 0) return 0.0;
  FramePlanSettings s;
  s.fps_n = fps_n;
  s.fps_d = fps_d;
  s.start_ns = start_ns;
  const FrameClock clock(sample_rate, s);
  return static_cast<double>(clock.scaled(k)) / static_cast<double>(clock.per_sample);
}

double FramePlan::frameSamples() const {
  return fps_n > 0 ? static_cast<double>(sample_rate) * fps_d / fps_n : 0.0;
}

int FramePlan::segmentAt(double x) const {
  if (segments.empty()) return 0;
  auto it = std::upper_bound(segments.begin(), segments.end(), x, [](double v, const PlanSegment& seg) {
    return v < static_cast<double>(seg.out_start);
  });
  const int i = static_cast<int>(it - segments.begin()) - 1;
  return std::max(0, i);
}

namespace {
double fractionIn(const PlanSegment& seg, double x) {
  const double s = (x - static_cast<double>(seg.out_start)) / static_cast<double>(seg.out_samples);
  return std::min(1.0, std::max(0.0, s));
}
}  // namespace

double FramePlan::pathAt(double x) const {
  if (segments.empty()) return 0.0;
  const PlanSegment& seg = segments[static_cast<size_t>(segmentAt(x))];
  return seg.path_start + seg.max_displacement * seg.alphaAt(fractionIn(seg, x));
}

PlannedFrame FramePlan::frameAt(double x) const {
  PlannedFrame f;
  if (segments.empty()) return f;
  f.segment = segmentAt(x);
  const PlanSegment& seg = segments[static_cast<size_t>(f.segment)];
  f.from_viseme = seg.from_viseme;
  f.to_viseme = seg.to_viseme;
  f.alpha = seg.from_viseme == seg.to_viseme ? 0.0 : seg.alphaAt(fractionIn(seg, x));
  return f;
}

FramePlan planFrames(const UtteranceTimeline& utterance, const PhoneMap& map,
                     const MaxDisplacementFn& max_displacement, const FramePlanSettings& settings) {
  checkSettings(settings, max_displacement);
  checkTimeline(utterance, map);

  FramePlan plan;
  plan.sample_rate = utterance.sample_rate;
  plan.fps_n = settings.fps_n;
  plan.fps_d = settings.fps_d;
  plan.start_ns = settings.start_ns;
  plan.input_samples = utterance.samples;
  plan.targets = visemeTargets(utterance, map);
  plan.closed_lip_visemes = closedLipVisemes(map);
  plan.segments = segmentsOf(plan.targets, utterance.samples);
  std::vector<Closure> closures = closuresOf(plan.targets, plan.closed_lip_visemes, utterance.samples);

  const FrameClock clock(utterance.sample_rate, settings);
  plan.first_grid_frame = clock.n0;
  const bool oversampling = settings.max_displacement > 0.0;

  // Lay the segments out in output time, one after the other.
  int64_t out = 0;
  for (PlanSegment& s : plan.segments) {
    if (s.from_viseme != s.to_viseme && max_displacement) {
      const double d = max_displacement(s.from_viseme, s.to_viseme);
      if (!(d >= 0.0) || !std::isfinite(d)) {
        throw Error("the maximal displacement from viseme " + visemeName(map, s.from_viseme) + " to " +
                        visemeName(map, s.to_viseme) + " is " + std::to_string(d) +
                        " px; it must be a finite number >= 0 (check the model's flow statistics)",
                    "frame plan");
      }
      s.max_displacement = d;
    }
    s.out_start = out;
    s.out_samples = displacementSamples(s, s.max_displacement, settings, clock, map);

    // Where the audio may change anyway, a closure entered at this segment's
    // end that no frame would see is moved onto the next frame: the least
    // lengthening that puts a frame start within one sample before it.
    if (oversampling) {
      const int64_t in_end = s.in_start + s.in_samples;
      for (const Closure& c : closures) {
        if (c.first_target == 0 || c.in_begin != in_end) continue;
        // The span's segments hold one viseme, so they keep their length.
        const int64_t begin = out + s.out_samples;
        const int64_t end = begin + (c.in_end - c.in_begin);
        const bool to_the_end = c.in_end == utterance.samples;  // no frame starts at the end
        const __int128 k = clock.scaled(clock.firstAtOrAfter(begin));
        if (to_the_end ? k < clock.scaledSample(end) : k <= clock.scaledSample(end)) break;  // seen
        const int64_t aligned = std::max(begin, clock.ceilSample(clock.firstAfter(begin - 1)));
        s.closure_samples = aligned - begin;
        s.out_samples += s.closure_samples;
        break;
      }
    }
    s.oversampled = s.out_samples > s.in_samples;
    out += s.out_samples;
  }
  plan.output_samples = out;
  applySchedule(settings.schedule, static_cast<bool>(max_displacement), plan.segments);

  // Frames: k runs while frame k starts before the end of the output (eq. 9),
  // the end being the output's duration in whole ns as the stream lays it out
  // (frame_grid.h: the next run starts there and owns the frames from there).
  const int64_t total =
      gridFrameAtOrAfter(settings.start_ns + plan.outputDurationNs(), settings.fps_n, settings.fps_d) -
      clock.n0;
  plan.frames.reserve(static_cast<size_t>(total));
  size_t i = 0;
  for (int64_t k = 0; k < total; ++k) {
    while (clock.scaled(k) >= clock.scaledSample(plan.segments[i].out_start + plan.segments[i].out_samples))
      ++i;
    plan.frames.push_back(frameIn(plan.segments[i], static_cast<int>(i), k, clock));
  }
  for (PlanSegment& s : plan.segments) {
    s.first_frame = std::min(total, clock.firstAtOrAfter(s.out_start));
    s.frame_count = std::min(total, clock.firstAtOrAfter(s.out_start + s.out_samples)) - s.first_frame;
  }

  for (Closure& c : closures) {
    c.out_begin = outputOfBoundary(plan.segments, c.in_begin, plan.output_samples);
    c.out_end = outputOfBoundary(plan.segments, c.in_end, plan.output_samples);
    snapClosure(c, plan.segments, clock, plan.frames);
  }
  for (VisemeTarget& t : plan.targets) {
    t.out_sample = outputOfBoundary(plan.segments, t.in_sample, plan.output_samples);
    t.frame = frameOfTarget(plan, clock, t);
  }
  return plan;
}

}  // namespace miketalk
