// SPDX-License-Identifier: LGPL-2.1-or-later
// The synthetic subject's viseme images and true correspondences, rendered
// once and shared by the evaluations of miketalk-flow-eval.
#pragma once

#include <map>
#include <string>
#include <utility>
#include <vector>

#include <opencv2/core.hpp>

#include "synth/synthetic_face.h"

namespace miketalk::floweval {

struct Truth {
  cv::Mat flow;                 // CV_32FC2
  cv::Mat valid;                // CV_8U, 255 where the point is visible in both images
  cv::Mat moving;               // valid and |flow| > 0.5 px
  double max_displacement = 0;  // over valid pixels
};

class GroundTruth {
 public:
  GroundTruth();
  const std::vector<std::string>& visemes() const { return names_; }
  const cv::Mat& image(int v) const { return images_[size_t(v)]; }
  const Truth& truth(int from, int to);
  // Frames 0..n at lerp(from, to, k/n): frames[0] and frames[n] are the visemes.
  std::vector<cv::Mat> frames(int from, int to, int n) const;
  int index(const std::string& name) const;
  const synth::SyntheticFace& face() const { return face_; }

 private:
  synth::SyntheticFace face_;
  std::vector<std::string> names_;
  std::vector<cv::Mat> images_;
  std::map<std::pair<int, int>, Truth> truths_;
};

// Ordered pairs (from, to): every pair, or those from or to '#'.
std::vector<std::pair<int, int>> allPairs(int n);
std::vector<std::pair<int, int>> silencePairs(const GroundTruth& gt);

}  // namespace miketalk::floweval
