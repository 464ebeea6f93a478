// SPDX-License-Identifier: LGPL-2.1-or-later
// The expression compositor (lib/morph/expression_compositor.h) on the
// default model: rest is the input byte for byte, only the layers' boxes
// change, head motion is the similarity warp it says, and the composited
// frames match the synthetic subject's truth (floors a little below the table
// in docs/morph.md, measured by `miketalk-bench expressions`).
#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include <opencv2/imgproc.hpp>

#include "common/data_dir.h"
#include "common/error.h"
#include "morph/expression_compositor.h"
#include "morph/expression_quality.h"
#include "morph/image_metrics.h"
#include "morph/morpher.h"
#include "morph/synthetic_truth.h"

using namespace miketalk;

namespace {

std::shared_ptr<const FaceModel> model() {
  static const auto m = FaceModel::load(defaultModelDir());
  return m;
}

cv::Mat mouthFrame() {
  Morpher m(model());
  cv::Mat out;
  m.render(model()->visemeIndex("aa"), model()->visemeIndex("i"), 0.4, out);
  return out;
}

int differing(const cv::Mat& a, const cv::Mat& b) {
  cv::Mat d;
  cv::absdiff(a, b, d);
  return cv::countNonZero(d.reshape(1));
}

face::FaceState state(double blink, double brow, double gaze) {
  face::FaceState s;
  s.blink = blink;
  s.brow = brow;
  s.gaze = gaze;
  return s;
}

}  // namespace

TEST(ExpressionCompositor, DefaultModelHasEveryLayer) {
  ExpressionCompositor c(model());
  EXPECT_TRUE(c.hasBlink());
  EXPECT_TRUE(c.hasBrow());
  EXPECT_TRUE(c.hasGaze());
  EXPECT_TRUE(c.hasHeadMask());
  EXPECT_EQ(model()->expressions().rest_viseme, model()->visemeIndex("#"));
}

TEST(ExpressionCompositor, RestIsTheInputByteForByte) {
  ExpressionCompositor c(model());
  const cv::Mat mouth = mouthFrame();
  cv::Mat out;
  c.compose(mouth, face::FaceState{}, out);
  EXPECT_EQ(differing(out, mouth), 0);
  EXPECT_NE(out.data, mouth.data);
  // In place: untouched.
  cv::Mat same = mouth.clone();
  const cv::Mat before = same.clone();
  c.compose(same, face::FaceState{}, same);
  EXPECT_EQ(differing(same, before), 0);
}

TEST(ExpressionCompositor, InPlaceGivesTheSameBytes) {
  ExpressionCompositor c(model());
  const cv::Mat mouth = mouthFrame();
  face::FaceState s = state(0.6, 0.3, -0.4);
  s.head_angle_deg = 0.8;
  s.head_dy_px = 1.7;
  cv::Mat out, in_place = mouth.clone();
  c.compose(mouth, s, out);
  c.compose(in_place, s, in_place);
  EXPECT_EQ(differing(out, in_place), 0);
}

// Each expression changes its box only (the morph runs there): every pixel
// outside the union of the layers' boxes is the mouth frame's.
TEST(ExpressionCompositor, OnlyTheMaskedRegionsChange) {
  ExpressionCompositor c(model());
  const cv::Mat mouth = mouthFrame();
  cv::Mat out;
  c.compose(mouth, state(0.7, 0.8, 0.9), out);
  const cv::Rect eyes = morph::expressionBox(*model());
  // The boxes are the masks' grown by the feather and the largest motion.
  const cv::Rect grown(eyes.x - 24, eyes.y - 24, eyes.width + 48, eyes.height + 48);
  cv::Mat outside(mouth.size(), CV_8U, cv::Scalar(255));
  outside(grown & cv::Rect({0, 0}, mouth.size())).setTo(0);
  cv::Mat diff;
  cv::absdiff(out, mouth, diff);
  cv::Mat changed;
  cv::transform(diff, changed, cv::Matx13f(1, 1, 1));
  changed.convertTo(changed, CV_8U);
  EXPECT_EQ(cv::countNonZero(changed & outside), 0);
  // And inside they do change: the eyes close and the brows rise.
  EXPECT_GT(cv::countNonZero(changed), 3000);
}

TEST(ExpressionCompositor, OutOfRangeValuesAreClamped) {
  ExpressionCompositor c(model());
  const cv::Mat mouth = mouthFrame();
  cv::Mat a, b;
  c.compose(mouth, state(1.7, -0.5, -3), a);
  c.compose(mouth, state(1, 0, -1), b);
  EXPECT_EQ(differing(a, b), 0);
  // The head: +-180 degrees, +-the image's size.
  face::FaceState far, edge;
  far.head_angle_deg = 1e9;
  far.head_dx_px = -1e12;
  far.head_dy_px = 5e11;
  edge.head_angle_deg = 180;
  edge.head_dx_px = -384;
  edge.head_dy_px = 480;
  c.compose(mouth, far, a);
  c.compose(mouth, edge, b);
  EXPECT_EQ(differing(a, b), 0);
  // The head is out of the frame: the background everywhere.
  EXPECT_EQ(differing(a, model()->expressions().background), 0);
}

TEST(ExpressionCompositor, NonFiniteValuesAreAnError) {
  ExpressionCompositor c(model());
  const cv::Mat mouth = mouthFrame();
  cv::Mat out;
  face::FaceState s;
  s.gaze = std::numeric_limits<double>::quiet_NaN();
  try {
    c.compose(mouth, s, out);
    FAIL() << "no error";
  } catch (const Error& e) {
    EXPECT_EQ(e.describe(),
              "FaceState::gaze: FaceState gaze is not a finite number; give a value in its range");
  }
  face::FaceState h;
  h.head_dx_px = std::numeric_limits<double>::infinity();
  try {
    c.compose(mouth, h, out);
    FAIL() << "no error";
  } catch (const Error& e) {
    EXPECT_EQ(
        e.describe(),
        "FaceState::head_dx_px: FaceState head_dx_px is not a finite number; give a value in its range");
  }
}

TEST(ExpressionCompositor, WrongFrameIsAnError) {
  ExpressionCompositor c(model());
  cv::Mat small(10, 10, CV_8UC3, cv::Scalar::all(0)), out;
  try {
    c.compose(small, state(1, 0, 0), out);
    FAIL() << "no error";
  } catch (const Error& e) {
    EXPECT_EQ(e.describe(),
              model()->directory() +
                  ": the expression compositor needs the mouth frame as CV_8UC3 of 384x480 (the "
                  "model's size), not CV_8UC3 of 10x10");
  }
}

// The frame's head matte: the model's head mask, raised to full where the
// frame is 24 grey levels or more from the background (its largest channel)
// and in proportion below that (the compositor's kMatteRampLevels).
int frameMatte(const cv::Mat& frame, int x, int y) {
  const cv::Vec3b f = frame.at<cv::Vec3b>(y, x);
  const cv::Vec3b b = model()->expressions().background.at<cv::Vec3b>(y, x);
  const int d = std::max({std::abs(f[0] - b[0]), std::abs(f[1] - b[1]), std::abs(f[2] - b[2])});
  return std::max(int(model()->expressions().head_mask.at<uint8_t>(y, x)),
                  std::min(255, (d * 255 + 12) / 24));
}

// The head moves over the background: a whole-pixel translation moves every
// head pixel by exactly that (bilinear at whole pixels is a copy), the open
// mouth's chin below the head mask (the rest pose's matte) included, and
// where the head was and is no more, the background shows.
TEST(ExpressionCompositor, HeadTranslationMovesTheHeadOverTheBackground) {
  ExpressionCompositor c(model());
  const cv::Mat mouth = mouthFrame();
  face::FaceState s;
  s.head_dx_px = 3;
  s.head_dy_px = -2;
  cv::Mat out;
  c.compose(mouth, s, out);
  const cv::Mat& head = model()->expressions().head_mask;
  const cv::Mat& background = model()->expressions().background;
  int inside = 0, chin = 0, behind = 0;
  for (int y = 2; y < mouth.rows - 2; ++y)
    for (int x = 0; x < mouth.cols - 3; ++x) {
      // A pixel fully inside the head lands at (x+3, y-2) unchanged; so does
      // one outside the mask that is the chin (far from the background).
      if (frameMatte(mouth, x, y) == 255) {
        ASSERT_EQ(out.at<cv::Vec3b>(y - 2, x + 3), mouth.at<cv::Vec3b>(y, x)) << x << "," << y;
        ++(head.at<uint8_t>(y, x) == 255 ? inside : chin);
      }
      // Where the moved head has no coverage at all, the background.
      if (x >= 3 && frameMatte(mouth, x - 3, y + 2) == 0) {
        ASSERT_EQ(out.at<cv::Vec3b>(y, x), background.at<cv::Vec3b>(y, x)) << x << "," << y;
        ++behind;
      }
    }
  EXPECT_GT(inside, 60000);
  EXPECT_GT(chin, 1000);
  EXPECT_GT(behind, 80000);
}

// A roll about the pivot (the chin): the head premultiplied by the frame's
// matte (colour - (1 - matte) x background) and the matte, each
// cv::warpAffine'd about it, then composited over the background once.
TEST(ExpressionCompositor, HeadRotationIsAboutThePivot) {
  ExpressionCompositor c(model());
  const cv::Point2d pivot = c.headPivot();
  const cv::Rect head = cv::boundingRect(model()->expressions().head_mask);
  EXPECT_DOUBLE_EQ(pivot.x, head.x + head.width / 2.0);
  EXPECT_DOUBLE_EQ(pivot.y, head.y + 0.8 * head.height);
  const cv::Mat& background = model()->expressions().background;
  for (const char* viseme : {"#", "aa"}) {
    face::FaceState s;
    s.head_angle_deg = 2;
    cv::Mat out;
    const cv::Mat mouth = model()->image(model()->visemeIndex(viseme));
    c.compose(mouth, s, out);
    // The expected image, in floating point over the whole frame.
    cv::Mat premultiplied(mouth.size(), CV_32FC4);
    for (int y = 0; y < mouth.rows; ++y)
      for (int x = 0; x < mouth.cols; ++x) {
        const int a = frameMatte(mouth, x, y);
        cv::Vec4f& p = premultiplied.at<cv::Vec4f>(y, x);
        for (int ch = 0; ch < 3; ++ch)
          p[ch] =
              float(mouth.at<cv::Vec3b>(y, x)[ch] - (255 - a) * background.at<cv::Vec3b>(y, x)[ch] / 255.0);
        p[3] = float(a);
      }
    const cv::Mat m = cv::getRotationMatrix2D(pivot, 2, 1);
    cv::Mat warped;
    cv::warpAffine(premultiplied, warped, m, mouth.size(), cv::INTER_LINEAR, cv::BORDER_CONSTANT,
                   cv::Scalar::all(0));
    int checked = 0, off_by_one = 0;
    for (int y = 0; y < mouth.rows; y += 3)
      for (int x = 0; x < mouth.cols; x += 3) {
        const cv::Vec4f w = warped.at<cv::Vec4f>(y, x);
        for (int ch = 0; ch < 3; ++ch) {
          const int want =
              cv::saturate_cast<uint8_t>(w[ch] + (255 - w[3]) * background.at<cv::Vec3b>(y, x)[ch] / 255.0);
          // The compositor warps 8-bit images of the moved content's box
          // only: warpAffine's fixed-point coordinates and weights, and
          // the rounding of the head and what lies behind it, two levels at most.
          const int got = out.at<cv::Vec3b>(y, x)[ch];
          ASSERT_LE(std::abs(got - want), 2) << viseme << " " << x << "," << y;
          off_by_one += got != want;
        }
        ++checked;
      }
    EXPECT_GT(checked, 20000);
    EXPECT_LT(off_by_one, checked * 3 / 100) << viseme;
    EXPECT_GT(differing(out, mouth), 10000);
  }
}

// Ground truth (issue 11): mouth visemes and transition morphs combined with
// blink, brow and gaze states against the subject rendered with both
// parameter sets. Floors ~1 dB below `miketalk-bench expressions`
// (docs/morph.md); and the composite is always much closer to the truth than
// the mouth frame without the expression.
TEST(ExpressionCompositor, MatchesTheSyntheticTruth) {
  const synth::SyntheticFace face;
  const auto cases = morph::expressionQuality(model(), face);
  ASSERT_EQ(cases.size(), 8u * 9u);
  const std::map<std::string, double> floor = {
      {"blink 0.5", 30.8},
      {"blink 1", 80},
      {"brow 0.5", 34.5},
      {"brow 1", 80},
      {"gaze -1", 80},
      {"gaze 0.5", 43.5},
      {"gaze -0.7 + blink 0.6", 30},
      {"brow 1 + blink 1", 33.2},
      {"brow 0.6 + gaze 0.8", 31.5},
  };
  for (const auto& c : cases) {
    ASSERT_TRUE(floor.count(c.state)) << c.state;
    EXPECT_GE(c.psnr_eyes, floor.at(c.state)) << c.mouth << " / " << c.state;
    EXPECT_GE(c.psnr_eyes, c.psnr_eyes_before + 8) << c.mouth << " / " << c.state;
    EXPECT_GE(c.psnr_frame, 37.5) << c.mouth << " / " << c.state;
  }
}

// A model without layers (here the synthetic subject with its true flows):
// blink, brow and gaze change nothing, and head motion warps the whole frame.
TEST(ExpressionCompositor, WithoutLayersOnlyTheHeadMovesTheWholeFrame) {
  const morph::SyntheticTruth truth;
  const auto plain = truth.model();
  ASSERT_TRUE(plain->expressions().empty());
  ExpressionCompositor c(plain);
  EXPECT_FALSE(c.hasBlink() || c.hasBrow() || c.hasGaze() || c.hasHeadMask());
  EXPECT_EQ(c.headPivot(), cv::Point2d(192, 240));
  const cv::Mat& mouth = plain->image(plain->visemeIndex("aa"));
  cv::Mat out;
  c.compose(mouth, state(1, 1, -1), out);
  EXPECT_EQ(differing(out, mouth), 0);
  face::FaceState s = state(1, 0, 0);
  s.head_angle_deg = -1.5;
  s.head_dy_px = 2.5;
  c.compose(mouth, s, out);
  cv::Mat m = cv::getRotationMatrix2D({192, 240}, -1.5, 1), want;
  m.at<double>(1, 2) += 2.5;
  cv::warpAffine(mouth, want, m, mouth.size(), cv::INTER_LINEAR, cv::BORDER_REPLICATE);
  EXPECT_EQ(differing(out, want), 0);
}
