// SPDX-License-Identifier: LGPL-2.1-or-later
// lib/flow against exact expectations: codec round trips and quantisation
// bounds, the concatenation algebra of the appendix on fields whose
// composition is known in closed form, and flow estimation on textured images
// with known motion.
#include <gtest/gtest.h>

#include <cmath>

#include <opencv2/imgproc.hpp>

#include "common/error.h"
#include "flow/flow_codec.h"
#include "flow/flow_concat.h"
#include "flow/flow_estimator.h"
#include "flow/flow_metrics.h"

using namespace miketalk;

namespace {

// Fine random texture, blurred so that it has gradients at every scale.
cv::Mat texture(cv::Size size, int seed) {
  cv::RNG rng(seed);
  cv::Mat noise(size, CV_8UC1);
  rng.fill(noise, cv::RNG::UNIFORM, 0, 256);
  cv::Mat fine, coarse, out;
  cv::GaussianBlur(noise, fine, cv::Size(0, 0), 1.2);
  cv::GaussianBlur(noise, coarse, cv::Size(0, 0), 6.0);
  cv::addWeighted(fine, 0.6, coarse, 2.0, -100, out);
  cv::Mat bgr;
  cv::cvtColor(out, bgr, cv::COLOR_GRAY2BGR);
  return bgr;
}

// The flow of a zoom by factor (1 + s) about `c`: d(p) = s (p - c).
cv::Mat zoomField(cv::Size size, double s, cv::Point2d c) {
  cv::Mat f(size, CV_32FC2);
  for (int y = 0; y < size.height; ++y)
    for (int x = 0; x < size.width; ++x)
      f.at<cv::Vec2f>(y, x) = cv::Vec2f(float(s * (x - c.x)), float(s * (y - c.y)));
  return f;
}

cv::Mat constantField(cv::Size size, float dx, float dy) {
  return cv::Mat(size, CV_32FC2, cv::Scalar(dx, dy));
}

cv::Mat innerMask(cv::Size size, int border) {
  cv::Mat m = cv::Mat::zeros(size, CV_8U);
  m(cv::Rect(border, border, size.width - 2 * border, size.height - 2 * border)).setTo(1);
  return m;
}

// I1 = I0 moved by (dx, dy): the pixel at p in I0 is at p + (dx, dy) in I1.
cv::Mat shifted(const cv::Mat& img, double dx, double dy) {
  cv::Mat m = (cv::Mat_<double>(2, 3) << 1, 0, dx, 0, 1, dy), out;
  cv::warpAffine(img, out, m, img.size(), cv::INTER_LINEAR, cv::BORDER_REFLECT);
  return out;
}

}  // namespace

TEST(FlowCodec, FractionBitsHoldTheLargestValue) {
  EXPECT_EQ(fractionBitsFor(0.0), 12);
  EXPECT_EQ(fractionBitsFor(7.99), 12);   // 7.99 * 4096 = 32727 fits
  EXPECT_EQ(fractionBitsFor(8.0), 11);    // 32768 does not
  EXPECT_EQ(fractionBitsFor(100.0), 8);   // 25600
  EXPECT_EQ(fractionBitsFor(1000.0), 5);  // 32000
  EXPECT_EQ(fractionBitsFor(40000.0), 0);
}

TEST(FlowCodec, ZeroFlowIsAnEmptyBoxAndDecodesToZero) {
  const cv::Mat zero = constantField(cv::Size(64, 48), 0, 0);
  const EncodedFlow e = encodeFlow(zero, FlowCodecSettings{});
  EXPECT_TRUE(e.box.empty());
  EXPECT_TRUE(e.bytes.empty());
  cv::Mat out = constantField(cv::Size(64, 48), 5, 5);  // stale content must go
  decodeFlow(e.box, e.fraction_bits, nullptr, cv::Size(64, 48), 2, out);
  EXPECT_EQ(cv::countNonZero(out.reshape(1)), 0);
}

TEST(FlowCodec, BoxIsTheMovingRegionPlusMargin) {
  cv::Mat f = constantField(cv::Size(80, 60), 0, 0);
  f(cv::Rect(20, 30, 16, 10)).setTo(cv::Scalar(3.0, -1.5));
  FlowCodecSettings s;
  s.scale = 2;
  s.margin = 2;
  const EncodedFlow e = encodeFlow(f, s);
  // Reduced region x 10..17, y 15..19, grown by 2 and clipped to 40x30.
  EXPECT_EQ(e.box.x, 8);
  EXPECT_EQ(e.box.y, 13);
  EXPECT_EQ(e.box.width, 12);
  EXPECT_EQ(e.box.height, 9);
  EXPECT_EQ(e.bytes.size(), size_t(12 * 9 * 4));
  EXPECT_EQ(e.fraction_bits, 12);
}

TEST(FlowCodec, FullResolutionRoundTripIsWithinHalfAQuantum) {
  const cv::Size size(96, 64);
  cv::Mat f = zoomField(size, 0.2, cv::Point2d(48, 32));  // |d| up to ~11.5 px
  FlowCodecSettings s;
  s.scale = 1;
  s.still_threshold = 0;
  const EncodedFlow e = encodeFlow(f, s);
  EXPECT_EQ(e.fraction_bits, 11);
  cv::Mat out;
  decodeFlow(e.box, e.fraction_bits, e.bytes.data(), size, 1, out);
  const double half_quantum = std::ldexp(1.0, -(e.fraction_bits + 1));
  double worst = 0;
  for (int y = 0; y < size.height; ++y)
    for (int x = 0; x < size.width; ++x)
      for (int c = 0; c < 2; ++c)
        worst = std::max(worst, double(std::abs(out.at<cv::Vec2f>(y, x)[c] - f.at<cv::Vec2f>(y, x)[c])));
  EXPECT_LE(worst, half_quantum + 1e-6);
}

TEST(FlowCodec, HalfResolutionRoundTripOfASmoothFlowIsAccurate) {
  const cv::Size size(128, 96);
  // A smooth bump of motion in the lower half, zero elsewhere.
  cv::Mat f(size, CV_32FC2);
  for (int y = 0; y < size.height; ++y)
    for (int x = 0; x < size.width; ++x) {
      const double r2 = (x - 64.0) * (x - 64.0) + (y - 70.0) * (y - 70.0);
      const double a = 6.0 * std::exp(-r2 / (2 * 12.0 * 12.0));
      f.at<cv::Vec2f>(y, x) = cv::Vec2f(float(0.3 * a), float(a));
    }
  FlowCodecSettings half;
  half.scale = 2;
  const EncodedFlow e = encodeFlow(f, half);
  ASSERT_FALSE(e.box.empty());
  EXPECT_LT(e.bytes.size(), size_t(size.area()));  // well under 1/4 of a full int16 field
  cv::Mat out;
  decodeFlow(e.box, e.fraction_bits, e.bytes.data(), size, 2, out);
  const EndpointError err = endpointError(out, f);
  EXPECT_LT(err.mean, 0.01);
  EXPECT_LT(err.max, 0.1);
}

TEST(FlowConcat, BackwardWarpOfAConstantFieldIsThatField) {
  const cv::Size size(40, 30);
  cv::Mat out;
  backwardWarp(constantField(size, 1.5f, -2.0f), zoomField(size, 0.1, {20, 15}), out);
  EXPECT_EQ(endpointError(out, constantField(size, 1.5f, -2.0f)).max, 0.0);
}

TEST(FlowConcat, TwoTranslationsAdd) {
  const cv::Size size(40, 30);
  cv::Mat c;
  concatenatePair(constantField(size, 1.25f, 0.5f), constantField(size, -3.0f, 2.0f), c);
  EXPECT_LT(endpointError(c, constantField(size, -1.75f, 2.5f)).max, 1e-6);
}

// Three zooms about one centre compose to the product of their factors; with
// linear fields, bilinear interpolation is exact up to remap's 1/32 px
// sampling grid. Shrinking zooms keep every sample inside the image.
TEST(FlowConcat, DownAndUpComposeZoomsExactly) {
  const cv::Size size(120, 90);
  const cv::Point2d c(60, 45);
  const std::vector<double> s = {-0.1, -0.15, -0.12};
  std::vector<cv::Mat> steps;
  for (double k : s) steps.push_back(zoomField(size, k, c));
  const double total = (1 + s[0]) * (1 + s[1]) * (1 + s[2]) - 1;
  const cv::Mat truth = zoomField(size, total, c);
  const cv::Mat mask = innerMask(size, 12);
  for (ConcatOrder order : {ConcatOrder::kDown, ConcatOrder::kUp}) {
    cv::Mat got;
    concatenateFlows(steps, order, got);
    EXPECT_LT(endpointError(got, truth, mask).max, 0.01) << (order == ConcatOrder::kDown ? "down" : "up");
  }
  // Plain addition, the mistake the appendix warns of, is measurably wrong.
  cv::Mat added = steps[0] + steps[1] + steps[2];
  EXPECT_GT(endpointError(added, truth, mask).max, 1.5);
}

TEST(FlowConcat, RejectsMismatchedInput) {
  std::vector<cv::Mat> steps = {constantField({8, 8}, 1, 1), constantField({9, 8}, 1, 1)};
  cv::Mat out;
  EXPECT_THROW(concatenateFlows(steps, ConcatOrder::kDown, out), Error);
  EXPECT_THROW(concatenateFlows({}, ConcatOrder::kUp, out), Error);
}

TEST(FlowEstimator, UnknownMethodIsNamed) {
  try {
    FlowEstimator::create("lucas-kanade-9000");
    FAIL() << "no error";
  } catch (const Error& e) {
    EXPECT_EQ(e.where(), "lucas-kanade-9000");
    EXPECT_EQ(
        std::string(e.what()).rfind("unknown optical-flow method; use one of dis-ultrafast, dis-fast,", 0),
        0u)
        << e.what();
  }
}

TEST(FlowEstimator, EveryListedMethodIsCreated) {
  for (const auto& name : flowMethodNames()) {
    auto e = FlowEstimator::create(name);
    EXPECT_EQ(e->name(), name);
    EXPECT_FALSE(e->parameters().empty());
  }
  EXPECT_NO_THROW(FlowEstimator::create(FlowEstimator::defaultMethod()));
}

TEST(FlowEstimator, DefaultMethodRecoversASubpixelShift) {
  const cv::Mat a = texture(cv::Size(160, 120), 7);
  const cv::Mat b = shifted(a, 2.5, -1.25);
  auto est = FlowEstimator::create(FlowEstimator::defaultMethod());
  cv::Mat flow;
  est->compute(a, b, flow);
  const EndpointError err =
      endpointError(flow, constantField(a.size(), 2.5f, -1.25f), innerMask(a.size(), 16));
  EXPECT_LT(err.mean, 0.1);
}

// Four steps of 4 px: each small, together 16 px. Concatenating the
// estimated steps recovers the whole motion (both variants).
TEST(FlowEstimator, ConcatenatedStepsRecoverALargeShift) {
  const cv::Mat a = texture(cv::Size(200, 150), 11);
  std::vector<cv::Mat> frames;
  for (int k = 0; k <= 4; ++k) frames.push_back(shifted(a, 4.0 * k, 1.0 * k));
  auto est = FlowEstimator::create(FlowEstimator::defaultMethod());
  const cv::Mat truth = constantField(a.size(), 16.0f, 4.0f);
  const cv::Mat mask = innerMask(a.size(), 30);
  for (ConcatOrder order : {ConcatOrder::kDown, ConcatOrder::kUp}) {
    cv::Mat flow;
    concatenatedFlow(frames, *est, order, flow);
    EXPECT_LT(endpointError(flow, truth, mask).mean, 0.2);
  }
  cv::Mat mixed;
  mixedFlow(frames, 2, *est, *est, ConcatOrder::kDown, mixed);
  EXPECT_LT(endpointError(mixed, truth, mask).mean, 0.2);
  EXPECT_THROW(mixedFlow(frames, 0, *est, *est, ConcatOrder::kDown, mixed), Error);
  EXPECT_THROW(mixedFlow(frames, 5, *est, *est, ConcatOrder::kDown, mixed), Error);
}

TEST(FlowMetrics, EndpointErrorAndMaxDisplacement) {
  const cv::Size size(10, 10);
  cv::Mat a = constantField(size, 3, 4), b = constantField(size, 0, 0);
  cv::Mat mask = cv::Mat::zeros(size, CV_8U);
  mask(cv::Rect(0, 0, 5, 2)).setTo(1);
  const EndpointError e = endpointError(a, b, mask);
  EXPECT_EQ(e.count, 10);
  EXPECT_DOUBLE_EQ(e.mean, 5.0);
  EXPECT_DOUBLE_EQ(e.max, 5.0);
  EXPECT_DOUBLE_EQ(maxDisplacement(a), 5.0);
}
