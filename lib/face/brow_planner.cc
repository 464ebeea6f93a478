// SPDX-License-Identifier: LGPL-2.1-or-later
#include "face/brow_planner.h"

#include <algorithm>

#include "face/random.h"

namespace miketalk::face {

void BrowPlanner::addAccentedWord(int64_t word_start, int64_t word_end, int64_t now) {
  // The brows are still up for the raise before (it has not begun to fall):
  // they stay up through this word too.
  if (!raises_.empty()) {
    Pulse& last = raises_.back();
    if (last.fallStartNs() >= now && word_start - kRiseNs <= last.endNs()) {
      last.hold_ns = std::max(last.hold_ns, word_end - last.peakStartNs());
      return;
    }
  }
  Pulse raise;
  raise.start_ns = word_start - kRiseNs;
  raise.rise_ns = kRiseNs;
  if (raise.start_ns < now) {  // too late to lead the word: rise faster, from now
    raise.rise_ns = std::max<int64_t>(kRiseNs / 3, word_start - now);
    raise.start_ns = now;
  }
  raise.hold_ns = std::max<int64_t>(0, word_end - raise.peakStartNs());
  raise.fall_ns = kFallNs;
  raise.peak =
      kMinPeak + (kMaxPeak - kMinPeak) * unitFromHash(hash2(seed_, static_cast<uint64_t>(word_start)));
  raises_.push_back(raise);
  if (raises_.size() > kHistory) raises_.pop_front();
}

double BrowPlanner::browAt(int64_t t) const {
  double brow = 0;
  for (const Pulse& raise : raises_) brow = std::max(brow, raise.at(t));
  return brow;
}

}  // namespace miketalk::face
