// SPDX-License-Identifier: LGPL-2.1-or-later
// Where vismorph's output lands in time (no GStreamer here, so it is unit-tested
// on its own). Stretching makes an utterance's output longer than its input, so
// the next utterance must start where the stretched output ended, not where its
// input started; a real gap in the input (no audio between two utterances) is
// kept as it is. Audio with no timeline ("untimed") gets frames on its own grid.
#pragma once

#include <cstdint>

#include "timeline/integer_time.h"  // samplesToNs, frameStartNs, framesStartingBefore

namespace miketalk {

class OutputClock {
 public:
  // Forget every run: the next begin() starts the output at its input time.
  void reset();

  // A run of input (an utterance, or audio without a timeline) begins at input
  // time `in_start_ns` (ns; negative: unknown, right after the last run).
  // Input gaps up to `tolerance_ns` (timestamp rounding) count as no gap.
  // Returns the output time where the run starts.
  int64_t begin(int64_t in_start_ns, int64_t tolerance_ns);

  // The run begin() started took `in_ns` of input and gave `out_ns` of output.
  void end(int64_t in_ns, int64_t out_ns);

  bool started() const { return started_; }
  int64_t inputEnd() const { return in_end_; }    // where the last run's input ended
  int64_t outputEnd() const { return out_end_; }  // where the last run's output ended
  // How far the output is ahead of the input after the last run (what
  // stretching added and nothing has taken back yet; ns).
  int64_t lead() const { return out_end_ - in_end_; }

 private:
  bool started_ = false;
  int64_t in_end_ = 0;
  int64_t out_end_ = 0;
  int64_t run_in_start_ = 0;
  int64_t run_out_start_ = 0;
};

}  // namespace miketalk
