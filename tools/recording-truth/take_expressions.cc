// SPDX-License-Identifier: LGPL-2.1-or-later
#include "take_expressions.h"

#include <algorithm>

#include "face/pulse.h"

namespace miketalk {
namespace {

constexpr int64_t kMs = 1000000;

face::Pulse pulse(int64_t start_ms, int64_t rise_ms, int64_t hold_ms, int64_t fall_ms) {
  face::Pulse p;
  p.start_ns = start_ms * kMs, p.rise_ns = rise_ms * kMs, p.hold_ns = hold_ms * kMs,
  p.fall_ns = fall_ms * kMs;
  return p;
}

// After the first second (where from-video finds the face and takes its
// reference) and apart from each other, so each is one event.
const face::Pulse kBlinks[] = {pulse(1400, 100, 40, 150), pulse(4600, 100, 40, 150)};
const face::Pulse kBrow = pulse(2200, 150, 700, 300);
const face::Pulse kGazeLeft = pulse(3500, 60, 700, 60);
const face::Pulse kGazeRight = pulse(5400, 60, 700, 60);

}  // namespace

void takeExpressions(int64_t t_ns, synth::Articulation& a) {
  double blink = 0;
  for (const auto& b : kBlinks) blink = std::max(blink, b.at(t_ns));
  a.blink = float(blink);
  a.brow = float(kBrow.at(t_ns));
  a.gaze = float(kGazeRight.at(t_ns) - kGazeLeft.at(t_ns));
}

}  // namespace miketalk
