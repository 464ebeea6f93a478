// SPDX-License-Identifier: LGPL-2.1-or-later
#include "coart_report.h"

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <vector>

#include "timeline/coarticulated_plan.h"

namespace miketalk {
namespace {

struct Motion {
  double path = 0.0, largest = 0.0, p90 = 0.0;
  int64_t largest_frame = 0;
  int closures = 0, tucks = 0;
};

std::vector<WeightedViseme> shown(const PlannedFrame& f, bool blended) {
  return blended ? f.blend : pairwiseBlend(f);
}

Motion measure(const FramePlan& plan, bool blended, const Coarticulation& c, const PhoneMap& map,
               const MaxDisplacementFn& d) {
  Motion m;
  std::vector<double> steps;
  for (size_t k = 1; k < plan.frames.size(); ++k) {
    const double step = blendDistance(shown(plan.frames[k - 1], blended), shown(plan.frames[k], blended), d);
    steps.push_back(step);
    m.path += step;
    if (step > m.largest) {
      m.largest = step;
      m.largest_frame = int64_t(k);
    }
  }
  if (!steps.empty()) {
    std::sort(steps.begin(), steps.end());
    m.p90 = steps[std::min(steps.size() - 1, size_t(0.9 * double(steps.size())))];
  }
  // A closure or tuck is shown when a frame within half a frame period of its
  // centre (input time) shows its viseme alone.
  const int p = map.visemeIndex("p"), f = map.visemeIndex("f");
  for (const CoarticulationTarget& t : c.targets()) {
    if (!t.params.must_reach) continue;
    bool seen = false;
    for (size_t k = 0; k < plan.frames.size() && !seen; ++k) {
      const int64_t at = inputTimeNs(plan, plan.frameTimeNs(int64_t(k)));
      const int64_t half = plan.frameDurationNs(int64_t(k)) / 2 + 1;
      if (std::llabs(at - t.centre_ns) > half) continue;
      const std::vector<WeightedViseme> w = shown(plan.frames[k], blended);
      seen = w.size() == 1 && w[0].viseme == t.viseme;
    }
    if (seen) (t.viseme == p ? m.closures : t.viseme == f ? m.tucks : m.closures) += 1;
  }
  return m;
}

}  // namespace

void printCoarticulationReport(const FramePlan& pairwise, const FramePlan& blended, const Coarticulation& c,
                               const PhoneMap& map, const MaxDisplacementFn& d) {
  int closures = 0, tucks = 0;
  for (const CoarticulationTarget& t : c.targets()) {
    if (!t.params.must_reach) continue;
    (t.viseme == map.visemeIndex("f") ? tucks : closures) += 1;
  }
  const double seconds = double(pairwise.outputDurationNs()) * 1e-9;
  const Motion a = measure(pairwise, false, c, map, d), b = measure(blended, true, c, map, d);
  std::printf("\ncoarticulation: the mouth's motion in px (bound from the flows' maximal displacements)\n");
  std::printf("%-24s %12s %14s %12s %10s %10s\n", "plan", "path px/s", "largest px", "p90 px", "closures",
              "tucks");
  std::printf("%-24s %12.1f %9.2f (f%-4lld %12.2f %6d/%-4d %5d/%-4d\n", "pairwise (0)", a.path / seconds,
              a.largest, (long long)a.largest_frame, a.p90, a.closures, closures, a.tucks, tucks);
  std::printf("%-24s %12.1f %9.2f (f%-4lld %12.2f %6d/%-4d %5d/%-4d\n", "coarticulated", b.path / seconds,
              b.largest, (long long)b.largest_frame, b.p90, b.closures, closures, b.tucks, tucks);
  std::printf("ratio coarticulated / pairwise: path %.3f, largest %.3f\n", b.path / a.path,
              b.largest / a.largest);
  size_t sizes[5] = {0, 0, 0, 0, 0};
  for (const PlannedFrame& f : blended.frames) ++sizes[std::min<size_t>(4, f.blend.size())];
  std::printf("frames blending 1/2/3/4 visemes: %zu/%zu/%zu/%zu\n", sizes[1], sizes[2], sizes[3], sizes[4]);
}

}  // namespace miketalk
