// SPDX-License-Identifier: LGPL-2.1-or-later
// findChangedBands: the band layout and which bands vismorph must convert.
#include <gtest/gtest.h>

#include <opencv2/core.hpp>

#include <vector>

#include "morph/changed_bands.h"

namespace miketalk {
namespace {

std::vector<bool> changedFlags(const std::vector<RowBand>& bands) {
  std::vector<bool> out;
  for (const auto& b : bands) out.push_back(b.changed);
  return out;
}

TEST(ChangedBands, LayoutCoversEveryRowWithAShorterLastBand) {
  cv::Mat frame(40, 8, CV_8UC3, cv::Scalar(1, 2, 3));
  std::vector<RowBand> bands;
  findChangedBands(frame, frame.clone(), 16, bands);
  ASSERT_EQ(bands.size(), 3u);
  EXPECT_EQ(bands[0].y0, 0);
  EXPECT_EQ(bands[0].rows, 16);
  EXPECT_EQ(bands[1].y0, 16);
  EXPECT_EQ(bands[1].rows, 16);
  EXPECT_EQ(bands[2].y0, 32);
  EXPECT_EQ(bands[2].rows, 8);
  EXPECT_EQ(changedFlags(bands), (std::vector<bool>{false, false, false}));
}

TEST(ChangedBands, FrameShorterThanOneBand) {
  cv::Mat frame(5, 4, CV_8UC3, cv::Scalar(0, 0, 0));
  std::vector<RowBand> bands;
  findChangedBands(frame, cv::Mat(), 16, bands);
  ASSERT_EQ(bands.size(), 1u);
  EXPECT_EQ(bands[0].rows, 5);
  EXPECT_TRUE(bands[0].changed);
}

TEST(ChangedBands, OneChangedByteMarksOnlyItsBand) {
  cv::Mat prev(48, 10, CV_8UC3, cv::Scalar(9, 9, 9));
  cv::Mat cur = prev.clone();
  cur.at<cv::Vec3b>(20, 9)[2] = 10;  // last byte of row 20: band 1
  std::vector<RowBand> bands;
  findChangedBands(cur, prev, 16, bands);
  EXPECT_EQ(changedFlags(bands), (std::vector<bool>{false, true, false}));
  cur.at<cv::Vec3b>(47, 0)[0] = 0;  // the last row: band 2
  findChangedBands(cur, prev, 16, bands);
  EXPECT_EQ(changedFlags(bands), (std::vector<bool>{false, true, true}));
}

TEST(ChangedBands, NoComparablePreviousFrameChangesEveryBand) {
  cv::Mat cur(32, 8, CV_8UC3, cv::Scalar(1, 1, 1));
  std::vector<RowBand> bands;
  findChangedBands(cur, cv::Mat(), 16, bands);
  EXPECT_EQ(changedFlags(bands), (std::vector<bool>{true, true}));
  findChangedBands(cur, cv::Mat(32, 9, CV_8UC3, cv::Scalar(1, 1, 1)), 16, bands);  // another width
  EXPECT_EQ(changedFlags(bands), (std::vector<bool>{true, true}));
  findChangedBands(cur, cv::Mat(32, 8, CV_8UC4, cv::Scalar(1, 1, 1, 1)), 16, bands);  // another type
  EXPECT_EQ(changedFlags(bands), (std::vector<bool>{true, true}));
}

TEST(ChangedBands, ComparesRowBytesNotPaddingOfARoi) {
  // Views into wider images: only the view's own bytes count.
  cv::Mat big_prev(32, 20, CV_8UC3, cv::Scalar(5, 5, 5)), big_cur = big_prev.clone();
  big_cur.at<cv::Vec3b>(3, 15) = cv::Vec3b(0, 0, 0);  // outside the 10-column view
  std::vector<RowBand> bands;
  findChangedBands(big_cur.colRange(0, 10), big_prev.colRange(0, 10), 16, bands);
  EXPECT_EQ(changedFlags(bands), (std::vector<bool>{false, false}));
}

}  // namespace
}  // namespace miketalk
