// SPDX-License-Identifier: LGPL-2.1-or-later
// lib/recording's expression layers (docs/recording.md, "Expressions"): the
// search over per-frame measures (which frame is the peak, which frames make
// the layer, the thresholds, marks, refusals), the measures themselves on a
// drawn eye band with known shifts, the eye boxes where the cascade finds no
// eyes, and the layer's mask box and image on drawn frames.
#include <gtest/gtest.h>

#include <cmath>

#include <opencv2/imgproc.hpp>

#include "common/error.h"
#include "recording/expression_finder.h"
#include "recording/expression_layer.h"
#include "recording/face_layout.h"

using namespace miketalk;

namespace {

// 80 frames at rest with a small deterministic wobble on every measure:
// iris match 0.95 +- 0.01 (MAD 0.01: the blink threshold is its floor, 0.2),
// gaze and brow lift 0 +- 0.1 px (MAD 0.1: their threshold is its floor, 1 px).
std::vector<ExpressionSample> restSamples(int n = 80) {
  std::vector<ExpressionSample> s(static_cast<size_t>(n));
  for (int f = 0; f < n; ++f) {
    const double w = (f % 3) - 1;  // -1, 0, 1
    s[size_t(f)].iris_match = 0.95 + 0.01 * w;
    s[size_t(f)].gaze_px = 0.1 * w;
    s[size_t(f)].brow_lift_px = -0.1 * w;
    s[size_t(f)].eye_change = 3;
  }
  return s;
}

ExpressionSearch allUsable(int n = 80) {
  ExpressionSearch s;
  s.fps = 25;
  for (int f = 0; f < n; ++f) s.usable.push_back(f);
  return s;
}

void closeEyes(std::vector<ExpressionSample>& s, int frame, double match, double change) {
  s[size_t(frame)].iris_match = match;
  s[size_t(frame)].eye_change = change;
}

std::optional<FoundExpression> find(const std::string& name, const std::vector<ExpressionSample>& s,
                                    const ExpressionSearch& search, std::optional<double> mark,
                                    std::string* why) {
  return findExpression(name, s, search, mark, why);
}

}  // namespace

TEST(ExpressionFinder, BlinkPeakIsWhereTheEyesChangeMost) {
  auto s = restSamples();
  // A blink over frames 10-12: the iris match falls, the eyes' change grows
  // to the closed frame and falls again.
  closeEyes(s, 10, 0.50, 33);
  closeEyes(s, 11, 0.30, 35);
  closeEyes(s, 12, 0.60, 20);
  std::string why;
  const auto b = find("blink", s, allUsable(), std::nullopt, &why);
  ASSERT_TRUE(b.has_value()) << why;
  EXPECT_EQ(b->name, "blink");
  EXPECT_EQ(b->peak, 11);
  EXPECT_DOUBLE_EQ(b->strength, 35);
  EXPECT_EQ(b->frames, (std::vector<int>{10, 11}));  // 33 >= 0.9 * 35; 20 is not
  EXPECT_FALSE(b->marked);
}

TEST(ExpressionFinder, LongClosureIsNoBlinkAndTheStrongerBlinkWins) {
  auto s = restSamples();
  // Eyes shut on purpose for 14 frames (0.56 s, over blink_max_s 0.5 s = 13
  // frames), stronger than any blink: not a blink.
  for (int f = 40; f < 54; ++f) closeEyes(s, f, 0.2, 60);
  std::string why;
  EXPECT_FALSE(find("blink", s, allUsable(), std::nullopt, &why).has_value());
  EXPECT_EQ(why, "the eyes never close as in a blink (under 0.5 s)");
  // 13 frames is still a blink.
  closeEyes(s, 53, 0.95, 3);
  ASSERT_TRUE(find("blink", s, allUsable(), std::nullopt, &why).has_value());
  for (int f = 40; f < 53; ++f) closeEyes(s, f, 0.95, 3);
  // Two blinks: the stronger (frame 61) without a mark, the one near a mark with it.
  closeEyes(s, 20, 0.4, 25);
  closeEyes(s, 60, 0.4, 28);
  closeEyes(s, 61, 0.3, 30);
  auto b = find("blink", s, allUsable(), std::nullopt, &why);
  ASSERT_TRUE(b.has_value());
  EXPECT_EQ(b->peak, 61);
  EXPECT_EQ(b->frames, (std::vector<int>{60, 61}));
  b = find("blink", s, allUsable(), 0.9, &why);  // frame 22.5: 20 is within 0.4 s (10 frames)
  ASSERT_TRUE(b.has_value());
  EXPECT_EQ(b->peak, 20);
  EXPECT_TRUE(b->marked);
  EXPECT_FALSE(find("blink", s, allUsable(), 1.6, &why).has_value());  // frame 40: both 11+ frames away
  EXPECT_EQ(why, "the eyes never close as in a blink (under 0.5 s) near the time given");
}

TEST(ExpressionFinder, BlinkThresholdFollowsTheNoise) {
  // Noisy iris match (MAD 0.05): 8 MAD = 0.4 > 0.2, so a fall of 0.3 is noise.
  auto s = restSamples();
  for (int f = 0; f < 80; ++f) s[size_t(f)].iris_match = 0.9 + 0.05 * ((f % 3) - 1);
  closeEyes(s, 30, 0.6, 40);  // 0.3 under the median
  std::string why;
  EXPECT_FALSE(find("blink", s, allUsable(), std::nullopt, &why).has_value());
  closeEyes(s, 30, 0.45, 40);  // 0.45 under it
  const auto b = find("blink", s, allUsable(), std::nullopt, &why);
  ASSERT_TRUE(b.has_value());
  EXPECT_EQ(b->peak, 30);
}

TEST(ExpressionFinder, BrowsAndGazeWithTheirThresholds) {
  auto s = restSamples();
  for (int f : {40, 41, 42, 43, 44}) s[size_t(f)].brow_lift_px = 3.0;
  s[42].brow_lift_px = 4.0;
  s[43].brow_lift_px = 3.7;
  for (int f : {50, 51, 52}) s[size_t(f)].gaze_px = -3.0;
  s[51].gaze_px = -3.5;
  std::string why;
  auto brow = find("brow", s, allUsable(), std::nullopt, &why);
  ASSERT_TRUE(brow.has_value()) << why;
  EXPECT_EQ(brow->peak, 42);
  EXPECT_DOUBLE_EQ(brow->strength, 4.0);  // the median lift is 0
  EXPECT_EQ(brow->frames, (std::vector<int>{42, 43}));
  auto left = find("gaze-left", s, allUsable(), std::nullopt, &why);
  ASSERT_TRUE(left.has_value()) << why;
  EXPECT_EQ(left->peak, 51);
  EXPECT_DOUBLE_EQ(left->strength, 3.5);
  EXPECT_EQ(left->frames, (std::vector<int>{51}));  // 3.0 < 0.9 * 3.5 = 3.15
  EXPECT_FALSE(find("gaze-right", s, allUsable(), std::nullopt, &why).has_value());
  EXPECT_EQ(why, "the irises never move to the image's right by more than 1.0 px");
  // A shift of 0.9 px is under the 1 px floor.
  for (int f : {50, 51, 52}) s[size_t(f)].gaze_px = 0.9;
  EXPECT_FALSE(find("gaze-right", s, allUsable(), std::nullopt, &why).has_value());
  EXPECT_FALSE(find("brow", s, allUsable(), 0.4, &why).has_value());  // frame 10: the raise is at 42
  EXPECT_EQ(why, "the brows never rise by more than 1.0 px near the time given");
}

TEST(ExpressionFinder, NoGazeOrBrowWhileTheEyesAreShut) {
  auto s = restSamples();
  // The irises seem to move when the lids cover them: with the match 0.15
  // under its median (over half the blink threshold) the frame gives no gaze.
  s[30].gaze_px = -4;
  s[30].iris_match = 0.80;
  s[31].brow_lift_px = 3;
  s[31].iris_match = 0.70;
  std::string why;
  EXPECT_FALSE(find("gaze-left", s, allUsable(), std::nullopt, &why).has_value());
  EXPECT_EQ(why, "the irises never move to the image's left by more than 1.0 px");
  EXPECT_FALSE(find("brow", s, allUsable(), std::nullopt, &why).has_value());
  s[30].iris_match = 0.90;  // 0.05 under: open enough
  const auto left = find("gaze-left", s, allUsable(), std::nullopt, &why);
  ASSERT_TRUE(left.has_value());
  EXPECT_EQ(left->peak, 30);
}

TEST(ExpressionFinder, UnusableFramesAreSkipped) {
  auto s = restSamples();
  closeEyes(s, 10, 0.3, 30);
  closeEyes(s, 11, 0.3, 32);
  closeEyes(s, 12, 0.3, 31);
  ExpressionSearch search = allUsable();
  // Frame 11 not registered: the run is cut in two; the peak is the best usable frame.
  search.usable.erase(search.usable.begin() + 11);
  std::string why;
  auto b = find("blink", s, search, std::nullopt, &why);
  ASSERT_TRUE(b.has_value());
  EXPECT_EQ(b->peak, 12);
  EXPECT_EQ(b->frames, (std::vector<int>{12}));
  // None of them registered: no blink.
  search.usable.erase(search.usable.begin() + 10, search.usable.begin() + 12);  // frames 10 and 12
  EXPECT_FALSE(find("blink", s, search, std::nullopt, &why).has_value());
  search.usable.clear();
  EXPECT_FALSE(find("blink", s, search, std::nullopt, &why).has_value());
  EXPECT_EQ(why, "no frame of the recording was registered");
}

TEST(ExpressionFinder, UnknownExpressionIsNamed) {
  std::string why;
  try {
    find("smile", restSamples(), allUsable(), std::nullopt, &why);
    FAIL();
  } catch (const Error& e) {
    EXPECT_EQ(e.describe(),
              "smile: unknown expression; the expressions are blink, brow, gaze-left and gaze-right");
  }
  EXPECT_EQ(expressionNames(), (std::vector<std::string>{"gaze-left", "gaze-right", "brow", "blink"}));
}

namespace {

// A drawn eye band: textured skin (grey 170 with blurred noise from a fixed
// seed: phase correlation needs texture), two eyes (white sclera ellipses
// with a dark iris disc at their centre) and two dark brow bars. Boxes are in
// crop coordinates; the band starts at (10, 5) of the crop.
struct DrawnBand {
  EyeRegions r;
  cv::Mat skin;
  DrawnBand() {
    r.band = cv::Rect(10, 5, 120, 64);
    r.eye[0] = cv::Rect(30, 40, 30, 14);
    r.eye[1] = cv::Rect(80, 40, 30, 14);
    r.brows = cv::Rect(22, 12, 96, 26);
    cv::Mat noise(r.band.size(), CV_32F);
    cv::RNG rng(7);
    rng.fill(noise, cv::RNG::NORMAL, 0, 30);
    cv::GaussianBlur(noise, noise, cv::Size(0, 0), 1.5);
    noise.convertTo(skin, CV_8U, 1, 170);
  }
  // The band's grey image with the irises `gaze` px to the right, the brows'
  // box (bars and skin) `lift` px up; `shut`: the lids closed (skin over the
  // eye, a lash line).
  cv::Mat draw(int gaze, int lift, bool shut) const {
    const cv::Point o = r.band.tl();
    cv::Mat b = skin.clone();
    for (int side = 0; side < 2; ++side) {
      const cv::Rect eye = r.eye[side] - o;
      cv::rectangle(b, cv::Rect(eye.x + 2, 22 - o.y, eye.width - 4, 5), cv::Scalar(70), cv::FILLED);
    }
    if (lift != 0) {
      cv::Mat up;
      cv::warpAffine(b, up, cv::Matx23d(1, 0, 0, 0, 1, -lift), b.size(), cv::INTER_NEAREST,
                     cv::BORDER_REFLECT);
      up(r.brows - o).copyTo(b(r.brows - o));
    }
    for (const auto& e : r.eye) {
      const cv::Rect eye = e - o;
      if (shut) {
        cv::line(b, {eye.x, eye.y + eye.height / 2}, {eye.x + eye.width - 1, eye.y + eye.height / 2},
                 cv::Scalar(60), 2);
        continue;
      }
      cv::ellipse(b, (eye.tl() + eye.br()) / 2, {eye.width / 2, eye.height / 2}, 0, 0, 360, cv::Scalar(235),
                  cv::FILLED);
      cv::circle(b, (eye.tl() + eye.br()) / 2 + cv::Point(gaze, 0), 4, cv::Scalar(40), cv::FILLED);
    }
    cv::GaussianBlur(b, b, cv::Size(0, 0), 1.0);
    return b;
  }
};

}  // namespace

TEST(ExpressionMeter, RestGazeBrowsAndClosedEyes) {
  const DrawnBand d;
  const cv::Mat rest = d.draw(0, 0, false);
  const ExpressionMeter meter(rest, d.r);
  const ExpressionSample at_rest = meter.measure(rest);
  EXPECT_EQ(at_rest.eye_change, 0.0);
  EXPECT_NEAR(at_rest.iris_match, 1.0, 1e-5);
  EXPECT_NEAR(at_rest.gaze_px, 0.0, 1e-3);
  // OpenCV's phaseCorrelate pads the 26-row brows box to 27 rows (its
  // optimal DFT size) and then reports half a pixel for no shift: a constant
  // for one box size, which findExpression removes with the median lift. So
  // the lift is measured against the rest band's own.
  EXPECT_NEAR(at_rest.brow_lift_px, -0.5, 0.01);

  // Irises 3 px to the image's right, and 4 px to its left.
  EXPECT_NEAR(meter.measure(d.draw(3, 0, false)).gaze_px, 3.0, 0.05);
  EXPECT_NEAR(meter.measure(d.draw(-4, 0, false)).gaze_px, -4.0, 0.05);
  // Brows up by 3 px: the phase correlation of the brows' box.
  const ExpressionSample up = meter.measure(d.draw(0, 3, false));
  EXPECT_NEAR(up.brow_lift_px - at_rest.brow_lift_px, 3.0, 0.2);
  EXPECT_NEAR(up.gaze_px, 0.0, 1e-3);
  // Lids closed: the iris match falls by more than the 0.2 a blink needs at
  // least (measured 0.63 here), and the eyes change by tens of grey levels.
  const ExpressionSample shut = meter.measure(d.draw(0, 0, true));
  EXPECT_LT(shut.iris_match, 0.75);
  EXPECT_GT(shut.eye_change, 30.0);
}

TEST(ExpressionFinder, FixedProportionsWhereTheCascadeFindsNoEyes) {
  // The synthetic subject's face box at 384x480, the model 480 px tall
  // (scale 480 / (1.62 * 266), margin 28 px), over a plain grey reference:
  // no eyes for the cascade, so the boxes come from the face box's
  // proportions: centres at (0.33, 0.42) and (0.71, 0.42) of the box (296.3
  // model px), 0.20 x 0.12 of it; the brows from one eye height (36 px) above.
  const FaceLayout l = faceLayout(cv::Rect(54, 109, 266, 266), cv::Size(384, 480), 480);
  const cv::Mat grey(l.crop.size(), CV_8UC3, cv::Scalar::all(128));
  const EyeRegions r = findEyeRegions(grey, l);
  EXPECT_FALSE(r.found);
  EXPECT_EQ(r.eye[0], cv::Rect(104, 172, 59, 36));
  EXPECT_EQ(r.eye[1], cv::Rect(216, 172, 59, 36));
  EXPECT_EQ(r.brows, cv::Rect(86, 100, 207, 84));
  EXPECT_EQ(r.band, cv::Rect(68, 64, 243, 162));
  // The parts registration leaves out, in working coordinates (the crop at
  // (28, 28)): each eye grown by a third of its height, and the brows.
  EXPECT_EQ(movingParts(r, l), (std::vector<cv::Rect>{cv::Rect(120, 188, 83, 60), cv::Rect(232, 188, 83, 60),
                                                      cv::Rect(114, 128, 207, 84)}));
  // The band kept per frame is that box of the image, in grey.
  const cv::Mat band = expressionBand(grey, r);
  EXPECT_EQ(band.size(), r.band.size());
  EXPECT_EQ(band.type(), CV_8U);
  EXPECT_EQ(band.at<uint8_t>(10, 10), 128);
}

TEST(ExpressionFinder, EyesOutsideTheImageAreRefused) {
  // A reference far smaller than the layout's crop: the eye boxes fall outside it.
  const FaceLayout l = faceLayout(cv::Rect(54, 109, 266, 266), cv::Size(384, 480), 480);
  try {
    findEyeRegions(cv::Mat(40, 40, CV_8UC3, cv::Scalar::all(128)), l);
    FAIL();
  } catch (const Error& e) {
    EXPECT_EQ(e.describe(),
              "the eyes are outside the model image; the face box is wrong (docs/recording.md, framing)");
  }
}

namespace {

// A 100x80 crop: eyes at (20, 20) and (60, 20), 30x10 each (a tenth of that,
// 30 px, is the smallest part the mask keeps); the band above the speech
// region, which starts at row 50.
EyeRegions layerRegions() {
  EyeRegions r;
  r.eye[0] = cv::Rect(15, 20, 30, 10);
  r.eye[1] = cv::Rect(55, 20, 30, 10);
  r.brows = cv::Rect(10, 5, 80, 20);
  r.band = cv::Rect(5, 2, 90, 52);
  return r;
}

}  // namespace

TEST(ExpressionLayer, MaskBoxAndImage) {
  const EyeRegions r = layerRegions();
  const cv::Rect speech(0, 50, 100, 30);
  const cv::Mat rest(80, 100, CV_8UC3, cv::Scalar(100, 120, 140));
  const cv::Mat plate = rest.clone();
  cv::Mat peak = rest.clone();
  peak(cv::Rect(22, 22, 10, 4)).setTo(cv::Scalar(30, 40, 50));  // the left lid, 70-90 levels darker
  peak(cv::Rect(62, 22, 10, 4)).setTo(cv::Scalar(30, 40, 50));  // the right one
  peak.at<cv::Vec3b>(40, 50) = cv::Vec3b(255, 255, 255);        // a speck: too small to keep
  peak(cv::Rect(40, 52, 20, 4)).setTo(cv::Scalar(0, 0, 0));     // in the speech region: never
  peak(cv::Rect(0, 60, 4, 4)).setTo(cv::Scalar(0, 0, 0));       // outside the band: never
  // Three frames at the peak; one has a stray bright bar the median votes out.
  cv::Mat stray = peak.clone();
  stray(cv::Rect(30, 10, 20, 3)).setTo(cv::Scalar(250, 250, 250));
  const ExpressionLayer layer = expressionLayer({peak, stray, peak}, plate, rest, r, speech);
  ASSERT_EQ(layer.mask.type(), CV_8U);
  ASSERT_EQ(layer.image.type(), CV_8UC3);
  // Each lid: the changed box grown by the blur (1 px) and the 7x7 dilation (3 px).
  cv::Mat left = cv::Mat::zeros(layer.mask.size(), CV_8U), right = left.clone();
  layer.mask(cv::Rect(0, 0, 50, 80)).copyTo(left(cv::Rect(0, 0, 50, 80)));
  layer.mask(cv::Rect(50, 0, 50, 80)).copyTo(right(cv::Rect(50, 0, 50, 80)));
  EXPECT_EQ(cv::boundingRect(left), cv::Rect(18, 18, 18, 12));
  EXPECT_EQ(cv::boundingRect(right), cv::Rect(58, 18, 18, 12));
  EXPECT_EQ(cv::countNonZero(layer.mask), cv::countNonZero(left) + cv::countNonZero(right));
  // Outside the mask the image is the rest image exactly; inside its inner
  // part (2 px from the edge) the peak frames' median.
  cv::Mat outside;
  cv::bitwise_not(layer.mask, outside);
  EXPECT_EQ(cv::norm(layer.image, rest, cv::NORM_INF, outside), 0.0);
  // (The inner weight is a blurred box: 0.99 there, one level off the peak.)
  EXPECT_LE(cv::norm(cv::Vec3d(layer.image.at<cv::Vec3b>(23, 26)) - cv::Vec3d(30, 40, 50), cv::NORM_INF),
            1.0);
  EXPECT_EQ(layer.image.at<cv::Vec3b>(11, 40), cv::Vec3b(100, 120, 140));  // the stray bar voted out
}

TEST(ExpressionLayer, NothingChangedGivesAnEmptyMask) {
  const EyeRegions r = layerRegions();
  const cv::Mat rest(80, 100, CV_8UC3, cv::Scalar(100, 120, 140));
  cv::Mat peak = rest.clone();
  peak(cv::Rect(15, 20, 30, 10)) += cv::Scalar::all(10);  // under the 12 levels that count
  const ExpressionLayer layer = expressionLayer({peak}, rest, rest, r, cv::Rect(0, 50, 100, 30));
  EXPECT_EQ(cv::countNonZero(layer.mask), 0);
  EXPECT_EQ(cv::norm(layer.image, rest, cv::NORM_INF), 0.0);
}
