// SPDX-License-Identifier: LGPL-2.1-or-later
#include "timeline/coarticulated_plan.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>

#include "common/error.h"

namespace miketalk {
namespace {

constexpr int64_t kNs = 1000000000;  // per second

// The segment whose output holds position x (x = samples * 1e9, exact).
const PlanSegment& segmentOfScaled(const FramePlan& plan, __int128 x) {
  size_t lo = 0, hi = plan.segments.size();
  while (hi - lo > 1) {
    const size_t mid = (lo + hi) / 2;
    if (static_cast<__int128>(plan.segments[mid].out_start) * kNs <= x)
      lo = mid;
    else
      hi = mid;
  }
  return plan.segments[lo];
}

// a * wa + b * wb, the heaviest four kept, renormalised.
std::vector<WeightedViseme> mix(const std::vector<WeightedViseme>& a, double wa,
                                const std::vector<WeightedViseme>& b, double wb) {
  std::vector<WeightedViseme> out;
  for (const WeightedViseme& e : a) addToBlend(out, e.viseme, wa * e.weight);
  for (const WeightedViseme& e : b) addToBlend(out, e.viseme, wb * e.weight);
  return normaliseBlend(std::move(out), Coarticulation::kMaxVisemes);
}

std::vector<WeightedViseme> blendAtInput(const Coarticulation& c, double amount, int64_t t_in,
                                         const PlannedFrame& pairwise) {
  if (amount >= 1.0) return c.at(t_in);
  return mix(c.at(t_in), amount, pairwiseBlend(pairwise), 1.0 - amount);
}

// The must-reach target whose centre lies in [lo, hi) nearest to t, or null.
const CoarticulationTarget* mustReachIn(const Coarticulation& c, int64_t lo, int64_t hi, int64_t t) {
  const CoarticulationTarget* best = nullptr;
  for (const CoarticulationTarget& target : c.targets()) {
    if (!target.params.must_reach || target.centre_ns < lo || target.centre_ns >= hi) continue;
    if (!best || std::llabs(target.centre_ns - t) < std::llabs(best->centre_ns - t)) best = &target;
  }
  return best;
}

int64_t outputNsOf(const FramePlan& plan, double x) {
  return static_cast<int64_t>(std::floor(x * static_cast<double>(kNs) / plan.sample_rate));
}

}  // namespace

void checkCoarticulationAmount(double amount) {
  if (!(amount >= 0.0 && amount <= 1.0)) {
    throw Error("coarticulation " + std::to_string(amount) +
                    " is not in [0, 1] (0: the pairwise plan, 1: the dominance model alone)",
                "frame plan settings");
  }
}

int64_t inputTimeNs(const FramePlan& plan, int64_t out_ns) {
  if (plan.segments.empty() || plan.sample_rate <= 0) return out_ns;
  const __int128 x = static_cast<__int128>(out_ns) * plan.sample_rate;
  const PlanSegment& s = segmentOfScaled(plan, x);
  const __int128 begin = static_cast<__int128>(s.out_start) * kNs;
  const __int128 length = static_cast<__int128>(s.out_samples) * kNs;
  const __int128 offset = std::clamp(x - begin, static_cast<__int128>(0), length);
  // (in_start + offset * in / out) / rate, in ns: one division.
  const __int128 num = static_cast<__int128>(s.in_start) * kNs * s.out_samples + offset * s.in_samples;
  const __int128 den = static_cast<__int128>(plan.sample_rate) * s.out_samples;
  return static_cast<int64_t>(num / den);
}

int64_t outputTimeNs(const FramePlan& plan, int64_t in_ns) {
  if (plan.segments.empty() || plan.sample_rate <= 0) return in_ns;
  const __int128 x = static_cast<__int128>(in_ns) * plan.sample_rate;
  size_t lo = 0, hi = plan.segments.size();
  while (hi - lo > 1) {
    const size_t mid = (lo + hi) / 2;
    if (static_cast<__int128>(plan.segments[mid].in_start) * kNs <= x)
      lo = mid;
    else
      hi = mid;
  }
  const PlanSegment& s = plan.segments[lo];
  const __int128 begin = static_cast<__int128>(s.in_start) * kNs;
  const __int128 length = static_cast<__int128>(s.in_samples) * kNs;
  const __int128 offset = std::clamp(x - begin, static_cast<__int128>(0), length);
  const __int128 num = static_cast<__int128>(s.out_start) * kNs * s.in_samples + offset * s.out_samples;
  const __int128 den = static_cast<__int128>(plan.sample_rate) * s.in_samples;
  return static_cast<int64_t>(num / den);
}

std::vector<WeightedViseme> pairwiseBlend(const PlannedFrame& f) {
  const double a = f.from_viseme == f.to_viseme ? 0.0 : f.alpha;
  std::vector<WeightedViseme> out;
  if (a < 1.0) out.push_back({f.from_viseme, 1.0 - a});
  if (a > 0.0) out.push_back({f.to_viseme, a});
  return out;
}

void coarticulateFrames(FramePlan& plan, const Coarticulation& c, double amount) {
  checkCoarticulationAmount(amount);
  const int64_t total = static_cast<int64_t>(plan.frames.size());
  if (amount == 0.0 || total == 0) return;
  // Frame k stands for the output time from the midpoint with the frame
  // before it to the midpoint with the one after it (the first and last
  // frames to the utterance's ends): these spans tile the utterance, so each
  // must-reach centre falls in exactly one of them.
  auto mid = [&](int64_t k) {
    return plan.frameTimeNs(k) + (plan.frameTimeNs(k + 1) - plan.frameTimeNs(k)) / 2;
  };
  for (int64_t k = 0; k < total; ++k) {
    PlannedFrame& f = plan.frames[static_cast<size_t>(k)];
    const int64_t t = inputTimeNs(plan, plan.frameTimeNs(k));
    const int64_t lo = k == 0 ? std::numeric_limits<int64_t>::min() : inputTimeNs(plan, mid(k - 1));
    const int64_t hi = k + 1 == total ? std::numeric_limits<int64_t>::max() : inputTimeNs(plan, mid(k));
    if (const CoarticulationTarget* reach = mustReachIn(c, lo, hi, t)) {
      f.blend = c.at(reach->centre_ns);  // that viseme alone (coarticulation.h)
      f.must_reach = true;
    } else {
      f.blend = blendAtInput(c, amount, t, f);
    }
  }
  // The pairwise plan's closure frames keep their closure at every amount.
  for (const VisemeTarget& target : plan.targets) {
    if (target.frame < 0 || std::find(plan.closed_lip_visemes.begin(), plan.closed_lip_visemes.end(),
                                      target.viseme) == plan.closed_lip_visemes.end())
      continue;
    PlannedFrame& f = plan.frames[static_cast<size_t>(target.frame)];
    f.blend = {{target.viseme, 1.0}};
    f.must_reach = true;
  }
}

std::vector<WeightedViseme> blendAt(const FramePlan& plan, const Coarticulation& c, double amount, double x) {
  return blendAtInput(c, amount, inputTimeNs(plan, outputNsOf(plan, x)), plan.frameAt(x));
}

double blendDistance(const std::vector<WeightedViseme>& a, const std::vector<WeightedViseme>& b,
                     const MaxDisplacementFn& d) {
  std::vector<WeightedViseme> delta;
  for (const WeightedViseme& e : a) addToBlend(delta, e.viseme, e.weight);
  for (const WeightedViseme& e : b) addToBlend(delta, e.viseme, -e.weight);
  double best = std::numeric_limits<double>::infinity();
  for (const WeightedViseme& r : delta) {
    double sum = 0.0;
    for (const WeightedViseme& m : delta)
      if (m.viseme != r.viseme) sum += std::fabs(m.weight) * d(r.viseme, m.viseme);
    best = std::min(best, sum);
  }
  return std::isfinite(best) ? best : 0.0;
}

std::vector<std::vector<WeightedViseme>> blendedExposureSamples(const FramePlan& plan,
                                                                const Coarticulation& c, double amount,
                                                                int64_t k, const ExposureSettings& settings,
                                                                const MaxDisplacementFn& d) {
  const PlannedFrame& sharp = plan.frames[static_cast<size_t>(k)];
  if (settings.shutter <= 0.0 || sharp.must_reach || sharp.closed_lip || sharp.blend.empty())
    return {sharp.blend};
  const ExposureInterval e = exposureOf(plan, k, settings.shutter);
  auto at = [&](double x) { return blendAt(plan, c, amount, x); };
  const double centre = 0.5 * (e.begin + e.end);
  const double motion = blendDistance(at(e.begin), at(centre), d) + blendDistance(at(centre), at(e.end), d);
  int n = std::min(settings.max_samples, static_cast<int>(std::ceil(motion / settings.spacing_px - 1e-9)));
  if (n <= 1) return {sharp.blend};
  std::vector<std::vector<WeightedViseme>> samples;
  // Equal time steps; add samples until no two neighbours are more than
  // spacing_px apart (the weights change at uneven speed).
  for (int round = 0; round < 8; ++round) {
    samples.clear();
    const double step = (e.end - e.begin) / n;
    for (int i = 0; i < n; ++i) samples.push_back(at(e.begin + (i + 0.5) * step));
    double widest = 0.0;
    for (size_t i = 1; i < samples.size(); ++i)
      widest = std::max(widest, blendDistance(samples[i - 1], samples[i], d));
    if (widest <= settings.spacing_px || n >= settings.max_samples) break;
    n = std::min(settings.max_samples,
                 static_cast<int>(std::ceil(1.05 * n * widest / settings.spacing_px)) + 1);
  }
  return samples;
}

}  // namespace miketalk
