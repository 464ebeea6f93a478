// SPDX-License-Identifier: LGPL-2.1-or-later
#include "timeline/exposure.h"

#include <algorithm>
#include <cmath>
#include <string>

#include "common/error.h"

namespace miketalk {
namespace {

// Frame k is one that must render its closed-lip viseme exactly.
bool showsClosure(const FramePlan& plan, int64_t k) {
  if (plan.frames[static_cast<size_t>(k)].closed_lip) return true;
  for (const VisemeTarget& t : plan.targets) {
    if (t.frame != k) continue;
    if (std::find(plan.closed_lip_visemes.begin(), plan.closed_lip_visemes.end(), t.viseme) !=
        plan.closed_lip_visemes.end())
      return true;
  }
  return false;
}

}  // namespace

void checkExposureSettings(const ExposureSettings& s) {
  if (!(s.shutter >= 0.0 && s.shutter <= 1.0)) {
    throw Error(
        "shutter " + std::to_string(s.shutter) +
            " is not a fraction of the frame period in [0, 1] (0: sharp frames, 0.5: film's 180 degrees)",
        "exposure settings");
  }
  if (!(s.spacing_px > 0.0) || !std::isfinite(s.spacing_px)) {
    throw Error("the sub-frame spacing " + std::to_string(s.spacing_px) + " px must be a positive number",
                "exposure settings");
  }
  if (s.max_samples < 1) {
    throw Error("at most " + std::to_string(s.max_samples) + " sub-frame morphs: it must be at least 1",
                "exposure settings");
  }
}

ExposureInterval exposureOf(const FramePlan& plan, int64_t k, double shutter) {
  const double centre = plan.framePosition(k);
  const double half = 0.5 * shutter * plan.frameSamples();
  ExposureInterval e;
  e.begin = std::max(0.0, centre - half);
  e.end = std::min(static_cast<double>(plan.output_samples), centre + half);
  if (e.end < e.begin) e.end = e.begin;
  return e;
}

std::vector<PlannedFrame> exposureSamples(const FramePlan& plan, int64_t k,
                                          const ExposureSettings& settings) {
  const PlannedFrame& sharp = plan.frames[static_cast<size_t>(k)];
  if (settings.shutter <= 0.0 || showsClosure(plan, k)) return {sharp};
  const ExposureInterval e = exposureOf(plan, k, settings.shutter);
  const double motion = plan.pathAt(e.end) - plan.pathAt(e.begin);
  int n = std::min(settings.max_samples, static_cast<int>(std::ceil(motion / settings.spacing_px - 1e-9)));
  if (n <= 1) return {sharp};
  // Equal time steps, but the speed varies inside the exposure (a join, the
  // cubic): add samples until no two neighbours are more than spacing_px
  // apart along the path.
  for (int round = 0; round < 8 && n < settings.max_samples; ++round) {
    const double step = (e.end - e.begin) / n;
    double widest = 0.0, prev = plan.pathAt(e.begin + 0.5 * step);
    for (int i = 1; i < n; ++i) {
      const double at = plan.pathAt(e.begin + (i + 0.5) * step);
      widest = std::max(widest, at - prev);
      prev = at;
    }
    if (widest <= settings.spacing_px) break;
    n = std::min(settings.max_samples,
                 static_cast<int>(std::ceil(1.05 * n * widest / settings.spacing_px)) + 1);
  }
  std::vector<PlannedFrame> samples;
  samples.reserve(static_cast<size_t>(n));
  const double step = (e.end - e.begin) / n;
  for (int i = 0; i < n; ++i) samples.push_back(plan.frameAt(e.begin + (i + 0.5) * step));
  return samples;
}

double uncoveredMotion(const FramePlan& plan, int64_t k, double shutter) {
  if (k + 1 >= static_cast<int64_t>(plan.frames.size())) return 0.0;
  const double end = exposureOf(plan, k, shutter).end;
  const double next = exposureOf(plan, k + 1, shutter).begin;
  return next > end ? plan.pathAt(next) - plan.pathAt(end) : 0.0;
}

}  // namespace miketalk
