// SPDX-License-Identifier: LGPL-2.1-or-later
// Which recorded frame becomes a viseme's image.
//
// A recording is coarticulated: at a phone's centre the mouth is pulled
// towards its neighbours' shapes, more so in short phones, so the frames a
// viseme's phones give differ, and few (sometimes none) show the viseme's own
// shape (measured on the synthetic recording, docs/recording.md). The medoid
// of the candidates resists a mistimed frame but picks the typical, i.e. the
// averagely coarticulated, one. Coarticulation mixes a target with the
// shapes around it, so it moves the mouth towards what the recording shows
// on average; the least coarticulated frame is the one furthest from that
// average in the direction of the viseme. mostDistinctIndex() picks it.
#pragma once

#include <cstddef>
#include <functional>
#include <vector>

#include <opencv2/core.hpp>

namespace miketalk {

// The k-th of a set of images, read when asked. from-video keeps its
// registered mouths in its work folder, not in memory, so that its memory
// does not grow with the take's length (docs/recording.md, "Memory"); each
// function below has a form over a vector (for callers that hold the images)
// and one over an ImageAt, and both give the same result to the bit.
using ImageAt = std::function<cv::Mat(size_t)>;

// Index of the medoid of `mouths` (same size and type each) under the L2
// distance; 0 for one image. Ties: the lower index. Empty input: -1.
int medoidIndex(const std::vector<cv::Mat>& mouths);
// The same over `n` images read through `at`; each is read up to n times (the
// distances are pairwise).
int medoidIndex(size_t n, const ImageAt& at);

// Per-pixel mean of `images` (one size and type, at least one), CV_32F with
// their channels.
cv::Mat meanImage(const std::vector<cv::Mat>& images);
// The same over `n` (at least one) images read through `at`, each once.
cv::Mat meanImage(size_t n, const ImageAt& at);

// Among `pool` (the frames a viseme's phones give, each a mouth image of
// `mean`'s size and channels), the index of the frame that shows the viseme
// most distinctly: the largest projection of (frame - mean) on the direction
// from `mean` (the recording's average mouth) to `typical` (from-video gives
// the mean of the viseme's centre frames). Measured on the synthetic
// recording (docs/recording.md): subtracting 0.25 or 0.5 times the distance
// from that line chose frames 0.6 and 0.8 dB further from the ideal visemes;
// with the medoid as `typical`, 1.2 dB. `typical` equal to `mean`: the
// medoid of `pool`. Ties: the lower index. Empty pool: -1.
int mostDistinctIndex(const std::vector<cv::Mat>& pool, const cv::Mat& typical, const cv::Mat& mean);
// The same over a pool of `n` images read through `at`, each once (but for
// `typical` equal to `mean`: medoidIndex's pairwise reads).
int mostDistinctIndex(size_t n, const ImageAt& at, const cv::Mat& typical, const cv::Mat& mean);

}  // namespace miketalk
