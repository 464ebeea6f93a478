// SPDX-License-Identifier: LGPL-2.1-or-later
// A model image that is the still face except where the face really moved.
// static_plate.h puts the still face (the median of many registered frames)
// around the speech region, but the speech region (everything below the
// nose, full width) is mostly still too: cheeks, the sides of the jaw, the
// neck and the backdrop carry the frame's own sensor noise and x264 blocks,
// which differ from viseme to viseme (the morph cross-fades between two
// noisy images, so the still parts shimmer in playback) and which bound the
// model's PSNR against the truth (docs/recording.md, "A clean face").
// So inside the speech region each image keeps its own pixels only where it
// differs from the still face by more than its noise: the mouth, the jaw and
// the chin of that shape, grown and feathered so no seam shows; everywhere
// else it is the still face.
#pragma once

#include <opencv2/core.hpp>

namespace miketalk {

// How "differs from the still face" is decided, in pixels of the model image
// (the caller scales them with the image height).
struct MovingMaskSettings {
  // Both images are blurred by this Gaussian sigma before they are compared:
  // it lowers the noise of the difference (about 5x at 1.4 px) so a low
  // threshold finds small true changes without flagging noise.
  double blur_sigma = 1.4;
  // A pixel moved where the largest channel's blurred difference is over
  // `threshold` times the noise of that difference (1.4826 x its median
  // absolute value over the region: most of the region is still).
  double threshold = 4.0;
  // Parts smaller than this many pixels are noise (a blotch of the blurred
  // noise or a compression block), not a moving face.
  int min_area = 40;
  // The moving parts are grown by this many pixels (the halo of small
  // differences around a moved edge stays the image's own)...
  int grow = 4;
  // ... and blended into the still face by a Gaussian of this sigma.
  double feather_sigma = 2.0;
};

// The settings for a model image `height` px tall: the defaults above were
// measured at 360 px; the lengths and the area scale with the height.
MovingMaskSettings movingMaskSettings(int height);

// Noise of an image against the still face: 1.4826 times the median absolute
// difference (all channels, after blurring both by `blur_sigma`) over the
// `region` (CV_8U mask, non-zero where it counts; empty: everywhere). Both
// images CV_8UC3 of one size.
double stillFaceNoise(const cv::Mat& image, const cv::Mat& still, const cv::Mat& region, double blur_sigma);

// CV_32F weights in [0, 1]: 1 where `image` differs from `still` (CV_8UC3,
// one size) beyond the noise, inside `region` (CV_8U, non-zero inside; the
// moving parts are looked for there only, and their grown, feathered mask may
// reach a little past it), falling to exactly 0 a few pixels away from them.
cv::Mat movingMask(const cv::Mat& image, const cv::Mat& still, const cv::Mat& region,
                   const MovingMaskSettings& s = {});

}  // namespace miketalk
