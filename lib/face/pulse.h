// SPDX-License-Identifier: LGPL-2.1-or-later
// The shape of every movement of the living face: a rise, a hold and a fall,
// each eased with a raised cosine so that the speed is zero where a movement
// starts and stops (a face never jerks into motion).
#pragma once

#include <cstdint>

namespace miketalk::face {

// 0 for s <= 0, 1 for s >= 1, 0.5 - 0.5 cos(pi s) between.
double ease(double s);

struct Pulse {
  int64_t start_ns = 0;  // the rise begins
  int64_t rise_ns = 0;
  int64_t hold_ns = 0;  // at `peak`
  int64_t fall_ns = 0;
  double peak = 1.0;

  int64_t peakStartNs() const { return start_ns + rise_ns; }
  int64_t fallStartNs() const { return start_ns + rise_ns + hold_ns; }
  int64_t endNs() const { return start_ns + rise_ns + hold_ns + fall_ns; }
  // 0 outside [start, end); continuous in t.
  double at(int64_t t_ns) const;
};

}  // namespace miketalk::face
