// SPDX-License-Identifier: LGPL-2.1-or-later
// Less noise in an exemplar: the mean of the registered frames that show the
// same mouth. Sensor noise and x264 put ~4 grey levels RMS on every recorded
// frame (the exemplars are 35-36 dB from their true renders on the synthetic
// recording, docs/recording.md), and the model's flows find motion in it. A
// viseme that the mouth holds (the closure of p/b/m, the pause's rest, the
// tuck of f/v) shows up in several frames whose mouths differ only by that
// noise; their mean has less of it. Frames that differ by more (another
// shape, a lip in motion) are left out, so the mean does not blur the shape.
#pragma once

#include <cstddef>
#include <utility>
#include <vector>

#include <opencv2/core.hpp>

namespace miketalk {

// RMS difference per value of two images of one size and type.
double rmsDifference(const cv::Mat& a, const cv::Mat& b);

// Indices into `others` of the mouths within `max_rms` of `mouth`
// (rmsDifference), nearest first, at most `limit`.
std::vector<size_t> sameMouthFrames(const cv::Mat& mouth, const std::vector<cv::Mat>& others, double max_rms,
                                    size_t limit);

// sameMouthFrames() over others offered one at a time: from-video reads each
// registered mouth once from its work folder and offers it to the search of
// every exemplar, instead of holding all of them in memory
// (docs/recording.md, "Memory"). Holds at most `limit` (difference, id)
// pairs; the same choice, in the same order, as sameMouthFrames() over the
// others in the order offered.
class SameMouthSearch {
 public:
  SameMouthSearch(const cv::Mat& mouth, double max_rms, size_t limit);
  void offer(const cv::Mat& other, size_t id);
  // The ids of the nearest offered mouths within max_rms, nearest first
  // (ties: the one offered first).
  std::vector<size_t> found() const;

 private:
  cv::Mat mouth_;
  double max_rms_;
  size_t limit_;
  std::vector<std::pair<double, size_t>> near_;  // sorted by difference, at most limit_
};

}  // namespace miketalk
