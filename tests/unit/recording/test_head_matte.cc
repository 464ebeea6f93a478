// SPDX-License-Identifier: LGPL-2.1-or-later
// lib/recording/head_matte: the head's matte from an empty plate on drawn
// images (a head over a textured wall, with a hole the wall's colour, a speck
// of noise and a moved object apart from it), the refusals, and the model
// image put on the plate.
#include <gtest/gtest.h>

#include <opencv2/imgproc.hpp>

#include "common/error.h"
#include "recording/head_matte.h"

using namespace miketalk;

namespace {

// A wall: a horizontal ramp with blurred noise from a fixed seed.
cv::Mat wall(cv::Size size) {
  cv::Mat w(size, CV_8UC3), noise(size, CV_32FC3);
  for (int y = 0; y < size.height; ++y)
    for (int x = 0; x < size.width; ++x) w.at<cv::Vec3b>(y, x) = cv::Vec3b(uint8_t(60 + x / 2), 110, 150);
  cv::RNG rng(3);
  rng.fill(noise, cv::RNG::NORMAL, 0, 6);
  cv::GaussianBlur(noise, noise, cv::Size(0, 0), 1.0);
  cv::Mat f;
  w.convertTo(f, CV_32FC3);
  cv::Mat(f + noise).convertTo(w, CV_8UC3);
  return w;
}

struct Scene {
  cv::Mat plate, reference, head;  // head: the true matte (255 / 0)
  cv::Rect sure{80, 50, 40, 40};
  Scene() {
    const cv::Size size(200, 160);
    plate = wall(size);
    head = cv::Mat::zeros(size, CV_8U);
    cv::ellipse(head, cv::Point(100, 75), cv::Size(45, 60), 0, 0, 360, cv::Scalar(255), cv::FILLED);
    reference = plate.clone();
    reference.setTo(cv::Scalar(120, 150, 200), head);  // skin
    // An eye's white that happens to be the wall's colour there: a hole in the difference.
    plate(cv::Rect(85, 60, 10, 6)).copyTo(reference(cv::Rect(85, 60, 10, 6)));
    reference.at<cv::Vec3b>(10, 10) = cv::Vec3b(255, 255, 255);        // a hot pixel
    reference(cv::Rect(170, 120, 20, 30)).setTo(cv::Scalar(0, 0, 0));  // a chair moved, apart from the head
  }
};

double iou(const cv::Mat& a, const cv::Mat& b) {
  return double(cv::countNonZero(a & b)) / double(cv::countNonZero(a | b));
}

}  // namespace

TEST(HeadMatte, TheHeadWithItsHolesAndNothingElse) {
  const Scene s;
  const cv::Mat matte = headMatteFromPlate(s.reference, s.plate, s.sure);
  ASSERT_EQ(matte.type(), CV_8U);
  const cv::Mat m = matte > 127;
  EXPECT_GT(iou(m, s.head), 0.98);
  EXPECT_EQ(cv::countNonZero(m(cv::Rect(85, 60, 10, 6))), 60);        // the hole is filled
  EXPECT_EQ(cv::countNonZero(matte(cv::Rect(160, 110, 40, 50))), 0);  // not the chair
  EXPECT_EQ(matte.at<uint8_t>(10, 10), 0);                            // nor the speck
  // The edge has coverage between 0 and 255.
  EXPECT_GT(cv::countNonZero((matte > 0) & (matte < 255)), 200);
}

TEST(HeadMatte, SharesAndRefusals) {
  const Scene s;
  EXPECT_EQ(differingShare(s.plate, s.plate), 0.0);
  // The head is 0.27 of the picture (pi 45 60 / (200 160)), the chair 0.019.
  EXPECT_NEAR(differingShare(s.reference, s.plate), 0.27 + 0.019, 0.01);
  cv::Mat other;
  cv::bitwise_not(s.plate, other);
  EXPECT_GT(differingShare(s.reference, other), 0.95);
  try {
    headMatteFromPlate(s.plate, s.plate, s.sure);  // the plate shows the same as the frame
    FAIL();
  } catch (const Error& e) {
    EXPECT_EQ(e.describe(),
              "the background does not differ from the recording where the face is; it must show the scene "
              "without the person (docs/recording.md, the head mask)");
  }
}

TEST(HeadMatte, ModelImageOnThePlate) {
  const Scene s;
  const cv::Mat matte = headMatteFromPlate(s.reference, s.plate, s.sure);
  // A registered frame: the head in place, the wall moved by 3 px (the
  // camera stood still, the head moved), and a chin below the matte.
  cv::Mat image = wall(cv::Size(206, 160))(cv::Rect(3, 0, 200, 160)).clone();
  s.reference.copyTo(image, s.head);
  image(cv::Rect(90, 136, 20, 8)).setTo(cv::Scalar(120, 150, 200));
  cv::Mat shown = differingPixels(image, s.plate);
  const cv::Mat out = onBackground(image, s.plate, matte, shown);
  // The head and the chin stay as they are; the wall far from them is the plate's.
  cv::Mat inner;
  cv::erode(s.head, inner, cv::getStructuringElement(cv::MORPH_ELLIPSE, {5, 5}));
  EXPECT_EQ(cv::norm(out, image, cv::NORM_INF, inner), 0.0);
  EXPECT_EQ(out.at<cv::Vec3b>(140, 100), cv::Vec3b(120, 150, 200));
  cv::Mat far;
  cv::dilate(matte > 0, far, cv::getStructuringElement(cv::MORPH_ELLIPSE, {15, 15}));
  far = ~far;
  far(cv::Rect(80, 126, 40, 28)).setTo(0);
  EXPECT_EQ(cv::norm(out, s.plate, cv::NORM_INF, far), 0.0);
}
