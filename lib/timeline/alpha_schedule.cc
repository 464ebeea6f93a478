// SPDX-License-Identifier: LGPL-2.1-or-later
#include "timeline/alpha_schedule.h"

#include <algorithm>

namespace miketalk {

double hermiteAlpha(double s, double m0, double m1) {
  if (m0 == 1.0 && m1 == 1.0) return s;  // the linear schedule, bit for bit
  const double r = 1.0 - s;
  // h01 + m0 h10 + m1 h11 on the unit interval, alpha(0) = 0, alpha(1) = 1.
  const double a = s * s * (3.0 - 2.0 * s) + m0 * s * r * r - m1 * s * s * r;
  return std::min(1.0, std::max(0.0, a));
}

double hermiteSlope(double s, double m0, double m1) {
  if (m0 == 1.0 && m1 == 1.0) return 1.0;
  const double r = 1.0 - s;
  return 6.0 * s * r + m0 * r * (1.0 - 3.0 * s) - m1 * s * (2.0 - 3.0 * s);
}

double PlanSegment::alphaAt(double s) const {
  return from_viseme == to_viseme ? 0.0 : hermiteAlpha(s, slope_start, slope_end);
}

double PlanSegment::slopeAt(double s) const {
  return from_viseme == to_viseme ? 0.0 : hermiteSlope(s, slope_start, slope_end);
}

void applySchedule(AlphaSchedule schedule, bool have_displacement, std::vector<PlanSegment>& segments) {
  const size_t n = segments.size();
  double path = 0.0;
  for (PlanSegment& s : segments) {
    s.path_start = path;
    path += s.from_viseme == s.to_viseme ? 0.0 : s.max_displacement;
    s.slope_start = s.slope_end = s.from_viseme == s.to_viseme ? 0.0 : 1.0;
  }
  if (schedule == AlphaSchedule::kLinear || n == 0) return;

  // Secants of the path in px (or unit weights) per output sample.
  std::vector<double> weight(n), secant(n);
  for (size_t i = 0; i < n; ++i) {
    const PlanSegment& s = segments[i];
    weight[i] = s.from_viseme == s.to_viseme ? 0.0 : (have_displacement ? s.max_displacement : 1.0);
    secant[i] = weight[i] / static_cast<double>(s.out_samples);
  }
  // Tangent at the knot before segment i (i = 0: the utterance's start, at
  // rest; i = n: its end, at rest).
  std::vector<double> tangent(n + 1, 0.0);
  for (size_t i = 1; i < n; ++i) {
    const double d0 = secant[i - 1], d1 = secant[i];
    if (!(d0 > 0.0) || !(d1 > 0.0)) continue;  // a hold or a still transition: at rest
    const double h0 = static_cast<double>(segments[i - 1].out_samples);
    const double h1 = static_cast<double>(segments[i].out_samples);
    const double w1 = 2.0 * h1 + h0, w2 = h1 + 2.0 * h0;
    tangent[i] = (w1 + w2) / (w1 / d0 + w2 / d1);
  }
  for (size_t i = 0; i < n; ++i) {
    if (!(weight[i] > 0.0)) continue;  // holds stay 0; a 0 px transition stays linear
    // The harmonic mean keeps tangent / secant in [0, 3]: monotone.
    segments[i].slope_start = std::min(3.0, tangent[i] / secant[i]);
    segments[i].slope_end = std::min(3.0, tangent[i + 1] / secant[i]);
  }
}

}  // namespace miketalk
