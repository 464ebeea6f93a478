// SPDX-License-Identifier: LGPL-2.1-or-later
#include "timeline/output_clock.h"

namespace miketalk {

void OutputClock::reset() { *this = OutputClock(); }

int64_t OutputClock::begin(int64_t in_start_ns, int64_t tolerance_ns) {
  if (!started_) {
    started_ = true;
    run_in_start_ = in_start_ns < 0 ? 0 : in_start_ns;
    run_out_start_ = run_in_start_;
    return run_out_start_;
  }
  int64_t in = in_start_ns < 0 ? in_end_ : in_start_ns;
  int64_t gap = in - in_end_;
  if (gap <= tolerance_ns) gap = 0;  // contiguous (or overlapping) input
  run_in_start_ = in_end_ + gap;
  run_out_start_ = out_end_ + gap;
  return run_out_start_;
}

void OutputClock::end(int64_t in_ns, int64_t out_ns) {
  in_end_ = run_in_start_ + in_ns;
  out_end_ = run_out_start_ + out_ns;
}

}  // namespace miketalk
