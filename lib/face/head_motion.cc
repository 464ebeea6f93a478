// SPDX-License-Identifier: LGPL-2.1-or-later
#include "face/head_motion.h"

#include <algorithm>
#include <cmath>

#include "face/random.h"

namespace miketalk::face {

static_assert(HeadMotion::kSwayAngleDeg <= HeadMotion::kMaxAngleDeg, "sway rotation within the bound");
static_assert(HeadMotion::kSwayDx <= HeadMotion::kMaxShift, "sway shift within the bound");
static_assert(HeadMotion::kSwayDy + HeadMotion::kNodDepth <= HeadMotion::kMaxShift,
              "sway and nod together within the bound");

double HeadMotion::Wave::at(double t) const {
  double sum = 0;
  for (int i = 0; i < 3; ++i) sum += weight[i] * std::sin(2 * M_PI * hz[i] * t + phase[i]);
  return sum;
}

HeadMotion::HeadMotion(uint64_t seed, int image_height, double amplitude)
    : height_(image_height), amplitude_(std::clamp(amplitude, 0.0, 1.0)) {
  Random random(seed);
  for (Wave* w : {&angle_, &dx_, &dy_}) {
    double total = 0;
    for (int i = 0; i < 3; ++i) {
      w->hz[i] = random.uniform(kMinSwayHz, kMaxSwayHz);
      w->weight[i] = random.uniform(0.5, 1.0);
      w->phase[i] = random.uniform(0, 2 * M_PI);
      total += w->weight[i];
    }
    for (double& x : w->weight) x /= total;
  }
}

void HeadMotion::setAmplitude(double amplitude) { amplitude_ = std::clamp(amplitude, 0.0, 1.0); }

void HeadMotion::addNod(int64_t syllable_ns, int64_t now_ns) {
  int64_t start = syllable_ns - kNodLeadNs;
  if (!nods_.empty() && start < nods_.back().start_ns + kMinNodGapNs) return;
  // Never into frames already shown: the nod starts later (and shorter on
  // the way down) rather than jump.
  int64_t down = kNodDownNs;
  if (start < now_ns) {
    down = std::max<int64_t>(kNodDownNs / 3, start + kNodDownNs - now_ns);
    start = now_ns;
  }
  nods_.push_back({start, down, 0, kNodUpNs, kNodDepth * height_});
  if (nods_.size() > kHistory) nods_.pop_front();
}

HeadPose HeadMotion::poseAt(int64_t t) const {
  HeadPose pose;
  if (amplitude_ == 0) return pose;
  const double s = static_cast<double>(t) / 1e9;
  pose.angle_deg = amplitude_ * kSwayAngleDeg * angle_.at(s);
  pose.dx_px = amplitude_ * kSwayDx * height_ * dx_.at(s);
  double nod = 0;
  // Nods never overlap (kMinNodGapNs is longer than a nod) and end in order.
  for (auto it = nods_.rbegin(); it != nods_.rend() && it->endNs() > t; ++it) nod = std::max(nod, it->at(t));
  pose.dy_px = amplitude_ * (kSwayDy * height_ * dy_.at(s) + nod);
  return pose;
}

}  // namespace miketalk::face
