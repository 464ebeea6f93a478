// SPDX-License-Identifier: LGPL-2.1-or-later
// Time-stretches consecutive segments of mono speech to exact sample counts,
// pitch kept (SoundTouch, speech settings), with no click at segment joins.
// Interface shared by lib/audio (implements it) and gst/vismorph (uses it).
#pragma once

#include <cstdint>
#include <memory>
#include <vector>

namespace miketalk {

struct StretchRequest {
  int64_t in_samples = 0;   // input samples of the segment
  int64_t out_samples = 0;  // exact output samples wanted
};

class SegmentStretcher {
 public:
  explicit SegmentStretcher(int sample_rate);
  ~SegmentStretcher();

  // Stretches consecutive segments of `in` (their in_samples add up to
  // in.size()) and appends exactly the sum of their out_samples to `out`.
  // Segments with in_samples == out_samples pass through unchanged.
  void stretch(const std::vector<int16_t>& in, const std::vector<StretchRequest>& segments,
               std::vector<int16_t>& out);

  // The same, one segment at a time, for a caller that sends the output on
  // before the rest is made (vismorph in a live pipeline): begin() checks the
  // segments and takes a copy of `in`; each next() appends exactly the next
  // segment's out_samples to `out`, and returns false once none is left.
  // Output is identical to stretch().
  void begin(const std::vector<int16_t>& in, const std::vector<StretchRequest>& segments);
  bool next(std::vector<int16_t>& out);

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace miketalk
