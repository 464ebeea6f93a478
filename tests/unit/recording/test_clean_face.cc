// SPDX-License-Identifier: LGPL-2.1-or-later
// lib/recording/clean_face: which pixels of a noisy image differ from the
// still face (drawn images with known noise and known changes).
#include <gtest/gtest.h>

#include <opencv2/imgproc.hpp>

#include "recording/clean_face.h"
#include "recording/static_plate.h"

using namespace miketalk;

namespace {

// A still face: a smooth gradient with some structure (so blur and
// registration-free comparison are tested on more than a flat field).
cv::Mat stillFace(cv::Size size) {
  cv::Mat m(size, CV_8UC3);
  for (int y = 0; y < size.height; ++y)
    for (int x = 0; x < size.width; ++x)
      m.at<cv::Vec3b>(y, x) = cv::Vec3b(uint8_t(60 + x / 2), uint8_t(90 + y / 3), uint8_t(120 + (x + y) / 6));
  cv::circle(m, {40, 40}, 12, cv::Scalar(30, 40, 50), cv::FILLED);  // an eye: still, in both images
  return m;
}

// `still` plus Gaussian noise of `sigma` grey levels in every channel (a fixed seed).
cv::Mat noisy(const cv::Mat& still, double sigma, uint64_t seed) {
  cv::Mat n(still.size(), CV_32FC3), f;
  cv::RNG rng(seed);
  rng.fill(n, cv::RNG::NORMAL, 0, sigma);
  still.convertTo(f, CV_32FC3);
  f += n;
  cv::Mat out;
  f.convertTo(out, CV_8UC3);
  return out;
}

}  // namespace

TEST(CleanFace, NoiseIsMeasuredAfterTheBlur) {
  // White noise of sigma 3 blurred by a Gaussian of sigma 1.4: 3 / (2 sqrt(pi) 1.4) = 0.605.
  const cv::Mat still = stillFace({200, 160});
  const double n = stillFaceNoise(noisy(still, 3.0, 7), still, cv::Mat(), 1.4);
  EXPECT_NEAR(n, 0.605, 0.06);
  // Unblurred: the noise itself (rounded to whole grey levels: a little more).
  EXPECT_NEAR(stillFaceNoise(noisy(still, 3.0, 7), still, cv::Mat(), 0), 3.0, 0.3);
}

TEST(CleanFace, NoiseAloneMovesNothing) {
  const cv::Mat still = stillFace({200, 160});
  for (uint64_t seed : {1, 2, 3}) {
    const cv::Mat mask = movingMask(noisy(still, 3.0, seed), still, cv::Mat());
    EXPECT_EQ(cv::countNonZero(mask), 0) << "seed " << seed;
  }
  // Identical images (noise 0): nothing moved either.
  EXPECT_EQ(cv::countNonZero(movingMask(still, still, cv::Mat())), 0);
}

TEST(CleanFace, TheMovedPartIsWholeAndTheRestIsTheStillFace) {
  const cv::Size size(200, 160);
  const cv::Mat still = stillFace(size);
  cv::Mat moved = still.clone();
  // An open mouth (much darker) and a faint change beside it: 8 grey levels,
  // under 3 times the raw noise, but far over the blurred difference's noise.
  cv::ellipse(moved, {100, 110}, {30, 14}, 0, 0, 360, cv::Scalar(20, 20, 60), cv::FILLED);
  cv::Mat faint = moved(cv::Rect(150, 60, 20, 20));
  faint += cv::Scalar(8, 8, 8);
  const cv::Mat image = noisy(moved, 3.0, 11);
  const MovingMaskSettings s;
  const cv::Mat mask = movingMask(image, still, cv::Mat(), s);

  cv::Mat changed;  // where the noise-free images differ
  cv::absdiff(moved, still, changed);
  cv::cvtColor(changed, changed, cv::COLOR_BGR2GRAY);
  changed = changed > 0;
  // Every changed pixel is the image's own, exactly.
  EXPECT_EQ(cv::countNonZero((mask < 1.0f) & changed), 0);
  // Nothing further from a change than its reach takes any of the image: the
  // comparison's blur (sigma 1.4) flags up to 3 px outside a strong edge,
  // then the growth (4 px), the feather's own growth (2 x 2 px) and its
  // blur's kernel (8 px along each axis, so 11.3 px on a diagonal).
  const int reach = 3 + s.grow + int(2 * s.feather_sigma) + 12;
  cv::Mat near;
  cv::dilate(changed, near,
             cv::getStructuringElement(cv::MORPH_ELLIPSE, cv::Size(2 * reach + 1, 2 * reach + 1)));
  EXPECT_EQ(cv::countNonZero((mask > 0.0f) & (near == 0)), 0);
  // The still face far from the changes, the image on them: onPlate gives each byte-exact.
  const cv::Mat out = onPlate(image, still, mask);
  cv::Mat same_as_still, same_as_image;
  cv::Mat d;
  cv::absdiff(out, still, d);
  cv::cvtColor(d, d, cv::COLOR_BGR2GRAY);
  EXPECT_EQ(cv::countNonZero((d != 0) & (near == 0)), 0);
  cv::absdiff(out, image, d);
  cv::cvtColor(d, d, cv::COLOR_BGR2GRAY);
  EXPECT_EQ(cv::countNonZero((d != 0) & changed), 0);
  // The eye (still, in both) is the still face's: its noise is gone.
  EXPECT_EQ(out.at<cv::Vec3b>(40, 40), still.at<cv::Vec3b>(40, 40));
}

TEST(CleanFace, OnlyInsideTheRegionAndNotTinySpecks) {
  const cv::Size size(200, 160);
  const cv::Mat still = stillFace(size);
  cv::Mat moved = still.clone();
  cv::rectangle(moved, cv::Rect(20, 100, 30, 30), cv::Scalar(0, 0, 0), cv::FILLED);   // outside the region
  cv::rectangle(moved, cv::Rect(120, 100, 30, 30), cv::Scalar(0, 0, 0), cv::FILLED);  // inside
  // A speck of 4 px, 12 grey levels brighter: over the threshold after the
  // blur, but on fewer pixels than a moving part.
  moved(cv::Rect(100, 20, 2, 2)) += cv::Scalar(12, 12, 12);
  cv::Mat region = cv::Mat::zeros(size, CV_8U);
  region(cv::Rect(90, 0, 110, 160)).setTo(255);
  const cv::Mat mask = movingMask(noisy(moved, 2.0, 5), still, region);
  EXPECT_EQ(mask.at<float>(115, 135), 1.0f);
  EXPECT_EQ(mask.at<float>(115, 35), 0.0f);
  EXPECT_EQ(mask.at<float>(21, 101), 0.0f);
  // The region's own left edge (x 90) is 30 px from the square inside it: nothing reaches it.
  EXPECT_EQ(cv::countNonZero(mask(cv::Rect(0, 0, 95, 160))), 0);
}

TEST(CleanFace, SettingsScaleWithTheHeight) {
  const MovingMaskSettings at360 = movingMaskSettings(360), at720 = movingMaskSettings(720);
  const MovingMaskSettings defaults;
  EXPECT_EQ(at360.blur_sigma, defaults.blur_sigma);
  EXPECT_EQ(at360.grow, defaults.grow);
  EXPECT_EQ(at360.min_area, defaults.min_area);
  EXPECT_DOUBLE_EQ(at720.blur_sigma, 2 * defaults.blur_sigma);
  EXPECT_DOUBLE_EQ(at720.feather_sigma, 2 * defaults.feather_sigma);
  EXPECT_EQ(at720.grow, 2 * defaults.grow);
  EXPECT_EQ(at720.min_area, 4 * defaults.min_area);
  EXPECT_EQ(at720.threshold, defaults.threshold);
}
