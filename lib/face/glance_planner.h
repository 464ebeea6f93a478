// SPDX-License-Identifier: LGPL-2.1-or-later
// Where the eyes look: ahead, with a glance to one side now and then, while
// speaking and at rest alike. Glances come at random (the gap after one
// glance is kMinGapS plus an exponential of mean kMeanExtraGapS), each a
// saccade of kSaccadeNs to a point kMinTarget..kMaxTarget of the model's
// gaze range to a random side, a fixation of kMinHoldS..kMaxHoldS and a
// saccade back. Saccades of the ~10 degrees a glance away takes last 40-60
// ms (Bahill, Clark & Stark, Math. Biosci. 24, 1975); fixations away from a
// listener last about a second (Kendon, Acta Psychologica 26, 1967).
// Purely a function of the seed and the time.
#pragma once

#include <cstddef>
#include <cstdint>
#include <deque>

#include "face/pulse.h"
#include "face/random.h"

namespace miketalk::face {

class GlancePlanner {
 public:
  static constexpr double kMinGapS = 1.5;
  static constexpr double kMeanExtraGapS = 3.0;
  static constexpr int64_t kSaccadeNs = 60000000;
  static constexpr double kMinHoldS = 0.5;
  static constexpr double kMaxHoldS = 1.6;
  static constexpr double kMinTarget = 0.35;
  static constexpr double kMaxTarget = 0.8;

  GlancePlanner(uint64_t seed, int64_t origin_ns);

  // Gaze -1..1 at t_ns; t before the glances still remembered (the last
  // kHistory) reads as ahead (0).
  double gazeAt(int64_t t_ns);

  // The glances planned so far (the last kHistory), for tests and measurements.
  const std::deque<Pulse>& glances() const { return glances_; }
  static constexpr size_t kHistory = 16;

 private:
  void planUntil(int64_t t_ns);
  Random random_;
  int64_t next_start_;
  std::deque<Pulse> glances_;
};

}  // namespace miketalk::face
