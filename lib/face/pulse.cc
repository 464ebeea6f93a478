// SPDX-License-Identifier: LGPL-2.1-or-later
#include "face/pulse.h"

#include <cmath>

namespace miketalk::face {

double ease(double s) {
  if (s <= 0) return 0;
  if (s >= 1) return 1;
  return 0.5 - 0.5 * std::cos(M_PI * s);
}

double Pulse::at(int64_t t) const {
  if (t < start_ns || t >= endNs()) return 0;
  if (t < peakStartNs()) return peak * ease(static_cast<double>(t - start_ns) / static_cast<double>(rise_ns));
  if (t < fallStartNs()) return peak;
  return peak * (1.0 - ease(static_cast<double>(t - fallStartNs()) / static_cast<double>(fall_ns)));
}

}  // namespace miketalk::face
