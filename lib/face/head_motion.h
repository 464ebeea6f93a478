// SPDX-License-Identifier: LGPL-2.1-or-later
// The head's pose: a slow idle sway, and a small nod on accented syllables.
// The sway of each axis is a sum of three sinusoids of seeded frequencies in
// kMinSwayHz..kMaxSwayHz (band-limited, well below 1 Hz: the postural sway
// of a seated speaker is mostly under 0.5 Hz) with weights summing to 1, so
// its extremes are bounded by construction. A nod moves the head down by
// kNodDepth of the image height, 150 ms down and 250 ms back (Hadar et al.,
// "Head movement during listening turns in conversation", J. Nonverbal
// Behav. 9, 1985: nods of speakers are small and fast, on stressed
// syllables); nods closer than kMinNodGapNs to the one before are left out.
// At amplitude 1 the pose stays within kMaxAngleDeg (2 degrees) of rotation
// and 1.5% of the image height of translation on each axis.
#pragma once

#include <cstddef>
#include <cstdint>
#include <deque>

#include "face/pulse.h"

namespace miketalk::face {

struct HeadPose {
  double angle_deg = 0;
  double dx_px = 0;
  double dy_px = 0;
};

class HeadMotion {
 public:
  static constexpr double kMinSwayHz = 0.05;
  static constexpr double kMaxSwayHz = 0.25;
  // Sway extremes at amplitude 1, and the nod's depth, as fractions of the
  // image height (translation) or in degrees.
  static constexpr double kSwayAngleDeg = 1.5;
  static constexpr double kSwayDx = 0.008;
  static constexpr double kSwayDy = 0.005;
  static constexpr double kNodDepth = 0.009;
  static constexpr int64_t kNodLeadNs = 80000000;  // the nod starts this long before the syllable
  static constexpr int64_t kNodDownNs = 150000000;
  static constexpr int64_t kNodUpNs = 250000000;
  static constexpr int64_t kMinNodGapNs = 600000000;
  // The bounds the pose never leaves at amplitude 1.
  static constexpr double kMaxAngleDeg = 2.0;
  static constexpr double kMaxShift = 0.015;

  // amplitude 0..1 scales everything (0: the head is still); it may change
  // at any time (the pose then changes with it).
  HeadMotion(uint64_t seed, int image_height, double amplitude);
  void setAmplitude(double amplitude);

  // A nod for an accented syllable starting at syllable_ns; never starts
  // before `now_ns` (the frames before it are out already).
  void addNod(int64_t syllable_ns, int64_t now_ns);

  HeadPose poseAt(int64_t t_ns) const;
  // At amplitude 1.
  const std::deque<Pulse>& nods() const { return nods_; }
  static constexpr size_t kHistory = 32;

 private:
  struct Wave {
    double hz[3];
    double weight[3];
    double phase[3];
    double at(double t_s) const;
  };
  double height_;
  double amplitude_;
  Wave angle_, dx_, dy_;
  std::deque<Pulse> nods_;
};

}  // namespace miketalk::face
