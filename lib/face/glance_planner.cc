// SPDX-License-Identifier: LGPL-2.1-or-later
#include "face/glance_planner.h"

namespace miketalk::face {

namespace {
constexpr double kNsPerS = 1e9;
int64_t ns(double s) { return static_cast<int64_t>(s * kNsPerS); }
}  // namespace

GlancePlanner::GlancePlanner(uint64_t seed, int64_t origin_ns) : random_(seed) {
  next_start_ = origin_ns + ns(random_.uniform(0.5, kMinGapS + kMeanExtraGapS));
}

void GlancePlanner::planUntil(int64_t t) {
  while (next_start_ <= t) {
    Pulse g;
    g.start_ns = next_start_;
    g.rise_ns = kSaccadeNs;
    g.hold_ns = ns(random_.uniform(kMinHoldS, kMaxHoldS));
    g.fall_ns = kSaccadeNs;
    const double side = random_.coin() ? 1.0 : -1.0;
    g.peak = side * random_.uniform(kMinTarget, kMaxTarget);
    glances_.push_back(g);
    if (glances_.size() > kHistory) glances_.pop_front();
    next_start_ = g.endNs() + ns(kMinGapS + random_.exponential(kMeanExtraGapS));
  }
}

double GlancePlanner::gazeAt(int64_t t) {
  planUntil(t);
  for (auto it = glances_.rbegin(); it != glances_.rend(); ++it) {
    if (it->start_ns <= t) return it->at(t);
  }
  return 0;
}

}  // namespace miketalk::face
