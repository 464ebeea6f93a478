// SPDX-License-Identifier: LGPL-2.1-or-later
#include "motion_report.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <vector>

#include "timeline/exposure.h"

namespace miketalk {
namespace {

double speedOf(const PlanSegment& s, double at) {
  if (s.from_viseme == s.to_viseme) return 0.0;
  return s.max_displacement / static_cast<double>(s.out_samples) * s.slopeAt(at);
}

// The mouth's path position shown by frame k (its alpha, closures included).
double framePath(const FramePlan& plan, size_t k) {
  const PlannedFrame& f = plan.frames[k];
  const PlanSegment& s = plan.segments[static_cast<size_t>(f.segment)];
  if (f.from_viseme != s.from_viseme || f.to_viseme != s.to_viseme) {
    // A closure snapped to the viseme itself: the nearer end of the segment.
    return f.from_viseme == s.to_viseme ? s.path_start + s.max_displacement : s.path_start;
  }
  return s.path_start + (s.from_viseme == s.to_viseme ? 0.0 : s.max_displacement * f.alpha);
}

double quantile(std::vector<double> v, double q) {
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  const size_t i =
      std::min(v.size() - 1, static_cast<size_t>(std::floor(q * static_cast<double>(v.size() - 1) + 0.5)));
  return v[i];
}

}  // namespace

void printMotionReport(const FramePlan& plan, double shutter) {
  const double frame = plan.frameSamples();
  // At the schedule: the speed just before and just after each join of two
  // transitions where the mouth moves on both sides.
  double jump_max = 0.0, jump_sum = 0.0;
  int joins = 0;
  for (size_t i = 1; i < plan.segments.size(); ++i) {
    const PlanSegment& a = plan.segments[i - 1];
    const PlanSegment& b = plan.segments[i];
    if (a.from_viseme == a.to_viseme || b.from_viseme == b.to_viseme) continue;
    if (!(a.max_displacement > 0.0) || !(b.max_displacement > 0.0)) continue;
    const double jump = std::abs(speedOf(b, 0.0) - speedOf(a, 1.0)) * frame;
    jump_max = std::max(jump_max, jump);
    jump_sum += jump;
    ++joins;
  }
  // On the frames: the move into a target's frame and the move out of it.
  double fjump_max = 0.0, fjump_sum = 0.0, open_max = 0.0, open_sum = 0.0;
  int fjoins = 0, open_joins = 0;
  for (const VisemeTarget& t : plan.targets) {
    if (t.frame < 1 || t.frame + 1 >= static_cast<int64_t>(plan.frames.size())) continue;
    const size_t k = static_cast<size_t>(t.frame);
    const double in = framePath(plan, k) - framePath(plan, k - 1);
    const double out = framePath(plan, k + 1) - framePath(plan, k);
    if (in <= 0.0 && out <= 0.0) continue;  // at rest
    const double jump = std::abs(out - in);
    fjump_max = std::max(fjump_max, jump);
    fjump_sum += jump;
    ++fjoins;
    // The same without the frames a closure snapped (they jump by design).
    if (plan.frames[k - 1].closed_lip || plan.frames[k].closed_lip || plan.frames[k + 1].closed_lip) continue;
    open_max = std::max(open_max, jump);
    open_sum += jump;
    ++open_joins;
  }
  std::printf(
      "\nspeed jump at a target (px/frame), %d joins of moving transitions: largest %.2f, mean %.2f\n", joins,
      jump_max, joins ? jump_sum / joins : 0.0);
  std::printf("frame motion around a target's frame (|out - in| px), %d targets: largest %.2f, mean %.2f\n",
              fjoins, fjump_max, fjoins ? fjump_sum / fjoins : 0.0);
  std::printf("  the same without closure-snapped frames, %d targets: largest %.2f, mean %.2f\n", open_joins,
              open_max, open_joins ? open_sum / open_joins : 0.0);

  std::vector<double> uncovered, moved;
  for (int64_t k = 0; k + 1 < static_cast<int64_t>(plan.frames.size()); ++k) {
    uncovered.push_back(uncoveredMotion(plan, k, shutter));
    moved.push_back(uncoveredMotion(plan, k, 0.0));
  }
  auto share = [](const std::vector<double>& v, double over) {
    if (v.empty()) return 0.0;
    return 100.0 *
           static_cast<double>(std::count_if(v.begin(), v.end(), [over](double x) { return x > over; })) /
           static_cast<double>(v.size());
  };
  std::printf(
      "uncovered motion per frame at shutter %.2f (px, %zu frame gaps): median %.2f, p90 %.2f, p99 %.2f, "
      "max %.2f; over 3 px %.1f%%, over 2.5 px %.1f%%\n",
      shutter, uncovered.size(), quantile(uncovered, 0.5), quantile(uncovered, 0.9),
      quantile(uncovered, 0.99), quantile(uncovered, 1.0), share(uncovered, 3.0), share(uncovered, 2.5));
  std::printf(
      "motion per frame, no shutter (px): median %.2f, p90 %.2f, p99 %.2f, max %.2f; over 3 px %.1f%%\n",
      quantile(moved, 0.5), quantile(moved, 0.9), quantile(moved, 0.99), quantile(moved, 1.0),
      share(moved, 3.0));
}

}  // namespace miketalk
