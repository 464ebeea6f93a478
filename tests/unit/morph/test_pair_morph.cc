// SPDX-License-Identifier: LGPL-2.1-or-later
// The pair morph on images and flows made here, where the right answer is
// known: integer translations, hand-made hole runs, an expanding disc, and
// the region-restricted path against the full-frame reference.
#include <gtest/gtest.h>

#include <opencv2/imgproc.hpp>

#include "common/error.h"
#include "morph/image_metrics.h"
#include "morph/pair_morph.h"
#include "morph/reference_morph.h"

namespace miketalk::morph {
namespace {

cv::Mat texture(cv::Size size, uint64_t seed) {
  cv::Mat img(size, CV_8UC3);
  cv::RNG rng(seed);
  rng.fill(img, cv::RNG::UNIFORM, 40, 220);
  cv::GaussianBlur(img, img, cv::Size(3, 3), 0.8);
  return img;
}

// A textured square of side `side` over a textured background at `at`.
cv::Mat squareScene(const cv::Mat& background, const cv::Mat& patch, cv::Point at) {
  cv::Mat img = background.clone();
  patch.copyTo(img(cv::Rect(at, patch.size())));
  return img;
}

cv::Mat squareFlow(cv::Size size, cv::Rect square, cv::Point2f d) {
  cv::Mat flow(size, CV_32FC2, cv::Scalar::all(0));
  flow(square).setTo(cv::Scalar(d.x, d.y));
  return flow;
}

cv::Mat render(const MorphPair& pair, double alpha, bool parallel = false) {
  MorphRenderer r;
  cv::Mat out;
  r.render(pair, alpha, out, parallel);
  return out;
}

bool identical(const cv::Mat& a, const cv::Mat& b) {
  return a.size() == b.size() && a.type() == b.type() && cv::norm(a, b, cv::NORM_INF) == 0.0;
}

struct SquareCase {
  cv::Size size{96, 80};
  cv::Point from{20, 16}, to{36, 24};  // moves (16, 8)
  cv::Mat background = texture(size, 1), patch = texture({24, 24}, 2);
  cv::Mat i0 = squareScene(background, patch, from), i1 = squareScene(background, patch, to);
  cv::Point2f d{float(to.x - from.x), float(to.y - from.y)};
  cv::Mat c0 = squareFlow(size, {from, patch.size()}, d);
  cv::Mat c1 = squareFlow(size, {to, patch.size()}, -d);
  cv::Mat truth(double alpha) const {
    return squareScene(background, patch, from + cv::Point(cvRound(alpha * d.x), cvRound(alpha * d.y)));
  }
};

TEST(PairMorph, TranslatedSquareIsExactWithLargestMotionRule) {
  SquareCase s;
  MorphOptions opt;
  opt.median = MedianScope::kNone;
  MorphPair pair;
  pair.prepare(s.i0, s.i1, s.c0, s.c1, opt);
  for (double alpha : {0.25, 0.5, 0.75}) EXPECT_TRUE(identical(render(pair, alpha), s.truth(alpha))) << alpha;
}

TEST(PairMorph, LastWriteWinsLetsStillBackgroundOverwriteTheSquareMovingDown) {
  // Figure 6 as written: the still background rows below are scanned after
  // the square's rows and overwrite it where the square lands on them.
  SquareCase s;
  MorphOptions opt;
  opt.median = MedianScope::kNone;
  opt.collisions = CollisionRule::kLastWriteWins;
  MorphPair pair;
  pair.prepare(s.i0, s.i1, s.c0, s.c1, opt);
  MorphRenderer r;
  cv::Mat out;
  r.render(pair, 0.5, out);
  MorphStages st;
  r.stages(pair, st);
  const cv::Mat truth = s.truth(0.5);
  // Where the square lands (x 28..51, y 20..43) beyond its old place (x 20..43),
  // the still background of I0 was scanned after the square and won.
  const cv::Rect strip(44, 20, 8, 24);
  EXPECT_TRUE(identical(st.warp0(strip), s.background(strip)));
  EXPECT_FALSE(identical(truth(strip), s.background(strip)));
  EXPECT_FALSE(identical(out, truth));
}

TEST(PairMorph, EndpointsAreTheImagesThemselves) {
  SquareCase s;
  for (MedianScope m : {MedianScope::kNone, MedianScope::kNoise}) {
    MorphOptions opt;
    opt.median = m;
    MorphPair pair;
    pair.prepare(s.i0, s.i1, s.c0, s.c1, opt);
    EXPECT_TRUE(identical(render(pair, 0.0), s.i0));
    EXPECT_TRUE(identical(render(pair, 1.0), s.i1));
  }
}

// A single row 10,20,...,80 (all channels), still but for pixel `moved`,
// which moves by d0 in C_01 and by d1 in C_10 (I1 = I0).
struct RowCase {
  cv::Mat img = cv::Mat(1, 8, CV_8UC3);
  cv::Mat c0 = cv::Mat(1, 8, CV_32FC2, cv::Scalar::all(0)), c1 = c0.clone();
  RowCase(int moved, float d0, float d1) {
    for (int x = 0; x < 8; ++x) img.at<cv::Vec3b>(0, x) = cv::Vec3b::all(uint8_t(10 * (x + 1)));
    c0.at<cv::Vec2f>(0, moved) = {d0, 0.f};
    c1.at<cv::Vec2f>(0, moved) = {d1, 0.f};
  }
  cv::Mat morph(double alpha, MedianScope m, MorphStages* st = nullptr) const {
    MorphOptions opt;
    opt.median = m;
    MorphPair pair;
    pair.prepare(img, img, c0, c1, opt);
    MorphRenderer r;
    cv::Mat out;
    r.render(pair, alpha, out);
    if (st) r.stages(pair, *st);
    return out;
  }
};

std::vector<int> row(const cv::Mat& m) {
  std::vector<int> v;
  for (int x = 0; x < m.cols; ++x) v.push_back(m.at<cv::Vec3b>(0, x)[1]);
  return v;
}

TEST(PairMorph, HoleBetweenTwoEndsIsInterpolatedThenMedianed) {
  // Pixel 3 moves +1 in W0 (RND(0.5) = 1) and +1 in W1 (RND(0.5*2) = 1):
  // both warps leave column 3 empty; the larger motion keeps column 4.
  RowCase c(3, 1.f, 2.f);
  MorphStages st;
  const cv::Mat out = c.morph(0.5, MedianScope::kNoise, &st);
  EXPECT_EQ(row(st.filled), (std::vector<int>{10, 20, 30, 35, 40, 60, 70, 80}));
  EXPECT_EQ(st.holes.at<uint8_t>(0, 3), 255);
  EXPECT_EQ(cv::countNonZero(st.holes), 1);
  EXPECT_EQ(row(out), (std::vector<int>{10, 20, 30, 35, 40, 60, 70, 80}));
  EXPECT_EQ(st.medianed.at<uint8_t>(0, 3), 255);
}

TEST(PairMorph, HoleAtTheFrameEdgeTakesItsOneEnd) {
  RowCase c(0, 1.f, 2.f);
  MorphStages st;
  c.morph(0.5, MedianScope::kNone, &st);
  EXPECT_EQ(row(st.filled), (std::vector<int>{10, 10, 30, 40, 50, 60, 70, 80}));
}

TEST(PairMorph, PixelPushedOffTheFrameLeavesAHole) {
  RowCase c(7, 3.f, 3.f);  // lands at 8 or beyond: dropped (Figure 6 "within the image")
  MorphStages st;
  c.morph(0.5, MedianScope::kNone, &st);
  EXPECT_EQ(st.hole0.at<uint8_t>(0, 7), 255);
  EXPECT_EQ(row(st.filled), (std::vector<int>{10, 20, 30, 40, 50, 60, 70, 70}));
}

TEST(PairMorph, ExpandingDiscOpensHolesThatFillingCloses) {
  // A textured disc of radius 12 grows to 24 over a still background: the
  // radial flow has divergence, so W0 tears open (5.3) and the fill closes it.
  const cv::Size size(96, 96);
  const cv::Point2f c(48, 48);
  const cv::Mat disc = texture(size, 3), background = texture(size, 4);
  auto scene = [&](double r) {
    cv::Mat img = background.clone(), map(size, CV_32FC2);
    for (int y = 0; y < size.height; ++y)
      for (int x = 0; x < size.width; ++x) {
        const float s = float(12.0 / r);  // disc texture scales with the radius
        map.at<cv::Vec2f>(y, x) = {c.x + (x - c.x) * s, c.y + (y - c.y) * s};
      }
    cv::Mat scaled;
    cv::remap(disc, scaled, map, cv::noArray(), cv::INTER_LINEAR, cv::BORDER_REFLECT);
    cv::Mat mask = cv::Mat::zeros(size, CV_8U);
    cv::circle(mask, c, int(r), 255, cv::FILLED);
    scaled.copyTo(img, mask);
    return img;
  };
  auto flow = [&](double rFrom, double rTo) {
    cv::Mat f(size, CV_32FC2, cv::Scalar::all(0));
    for (int y = 0; y < size.height; ++y)
      for (int x = 0; x < size.width; ++x)
        if (std::hypot(x - c.x, y - c.y) <= rFrom) {
          const float k = float(rTo / rFrom - 1.0);
          f.at<cv::Vec2f>(y, x) = {(x - c.x) * k, (y - c.y) * k};
        }
    return f;
  };
  const cv::Mat i0 = scene(12), i1 = scene(24);
  MorphPair pair;
  pair.prepare(i0, i1, flow(12, 24), flow(24, 12), MorphOptions());
  MorphRenderer r;
  cv::Mat out;
  r.render(pair, 0.5, out);
  MorphStages st;
  r.stages(pair, st);
  EXPECT_GT(cv::countNonZero(st.hole0), 100);  // the growing disc tears W0
  const cv::Mat truth = scene(18);
  cv::Mat dissolve;
  crossDissolve(i0, i1, 0.5, dissolve);
  const cv::Rect box(24, 24, 48, 48);
  EXPECT_GT(psnr(out, truth, box), psnr(dissolve, truth, box) + 3.0);
}

// Smooth random motion in a blob, sub-half-pixel noise everywhere (as real
// optical flow has), a strip pushed off the frame's edge and a patch where
// I0 and I1 differ without motion.
struct RandomCase {
  cv::Size size{160, 120};
  cv::Mat i0, i1, c0, c1;
  RandomCase(uint64_t seed, cv::Point blob) {
    i0 = texture(size, seed);
    i1 = i0.clone();
    texture({10, 8}, seed + 1).copyTo(i1(cv::Rect(blob + cv::Point(30, 0), cv::Size(10, 8))));
    c0 = field(seed + 2, blob);
    c1 = field(seed + 3, blob);
  }
  cv::Mat field(uint64_t seed, cv::Point blob) const {
    cv::RNG rng(seed);
    cv::Mat noise(size, CV_32FC2);
    rng.fill(noise, cv::RNG::UNIFORM, -0.45, 0.45);
    cv::Mat motion(cv::Size(40, 30), CV_32FC2);
    rng.fill(motion, cv::RNG::UNIFORM, -9.0, 9.0);
    cv::GaussianBlur(motion, motion, cv::Size(0, 0), 2.0);
    motion *= 3.0;
    noise(cv::Rect(blob, motion.size())) += motion;
    noise(cv::Rect(0, 100, 6, 10)).setTo(cv::Scalar(-7.f, 1.f));  // off the left edge
    return noise;
  }
};

TEST(PairMorph, RegionRestrictedEqualsFullFrameReferenceByteForByte) {
  int cases = 0;
  for (cv::Point blob : {cv::Point(60, 40), cv::Point(0, 0), cv::Point(120, 90)}) {
    const RandomCase rc(7 + blob.x, blob);
    for (CollisionRule rule : {CollisionRule::kLastWriteWins, CollisionRule::kLargestMotion})
      for (MedianScope scope : {MedianScope::kNone, MedianScope::kNoise, MedianScope::kFullFrame})
        for (bool restrict : {true, false}) {
          MorphOptions opt;
          opt.collisions = rule;
          opt.median = scope;
          opt.restrictToRegion = restrict;
          MorphPair pair, striped;
          pair.prepare(rc.i0, rc.i1, rc.c0, rc.c1, opt);
          striped.prepare(rc.i0, rc.i1, rc.c0, rc.c1, opt, /*parallel=*/true);
          EXPECT_EQ(pair.region(), striped.region());
          if (restrict && scope != MedianScope::kFullFrame) {
            EXPECT_LT(pair.region().area(), rc.size.area() / 2);  // the restriction is real
          }
          MorphRenderer r;
          for (double alpha : {0.0, 0.13, 0.5, 0.77, 1.0})
            for (bool parallel : {false, true}) {
              cv::Mat fast, ref;
              r.render(pair, alpha, fast, parallel);
              referenceMorph(rc.i0, rc.i1, rc.c0, rc.c1, alpha, opt, ref);
              ASSERT_TRUE(identical(fast, ref))
                  << "blob " << blob << " rule " << int(rule) << " scope " << int(scope) << " restrict "
                  << restrict << " alpha " << alpha << " parallel " << parallel;
              ++cases;
            }
        }
  }
  EXPECT_EQ(cases, 3 * 2 * 3 * 2 * 5 * 2);
}

TEST(PairMorph, StagesMatchTheReference) {
  const RandomCase rc(11, {60, 40});
  MorphPair pair;
  pair.prepare(rc.i0, rc.i1, rc.c0, rc.c1, MorphOptions());
  MorphRenderer r;
  cv::Mat fast, ref;
  r.render(pair, 0.4, fast);
  MorphStages a, b;
  r.stages(pair, a);
  referenceMorph(rc.i0, rc.i1, rc.c0, rc.c1, 0.4, MorphOptions(), ref, &b);
  EXPECT_TRUE(identical(a.warp0, b.warp0));
  EXPECT_TRUE(identical(a.warp1, b.warp1));
  EXPECT_TRUE(identical(a.hole0, b.hole0));
  EXPECT_TRUE(identical(a.hole1, b.hole1));
  EXPECT_TRUE(identical(a.holes, b.holes));
  EXPECT_TRUE(identical(a.blended, b.blended));
  EXPECT_TRUE(identical(a.filled, b.filled));
  EXPECT_TRUE(identical(a.medianed, b.medianed));
  EXPECT_GT(cv::countNonZero(a.holes), 0);
}

TEST(PairMorph, StillPairHasNoRegionAndGivesI0) {
  const cv::Mat img = texture({40, 30}, 5);
  cv::Mat noise(img.size(), CV_32FC2);
  cv::RNG(6).fill(noise, cv::RNG::UNIFORM, -0.49, 0.49);
  MorphPair pair;
  pair.prepare(img, img, noise, noise, MorphOptions());
  EXPECT_EQ(pair.region().area(), 0);
  EXPECT_TRUE(identical(render(pair, 0.5), img));
}

TEST(PairMorph, RendersIntoTheCallersBufferWithoutReallocating) {
  SquareCase s;
  MorphPair pair;
  pair.prepare(s.i0, s.i1, s.c0, s.c1, MorphOptions());
  cv::Mat big(s.size.height + 10, s.size.width + 20, CV_8UC3, cv::Scalar::all(7));
  cv::Mat view = big(cv::Rect(cv::Point(10, 5), s.size));  // strided, like a video frame plane
  const uint8_t* data = view.data;
  MorphRenderer r;
  r.render(pair, 0.3, view);
  EXPECT_EQ(view.data, data);
  cv::Mat expected;
  referenceMorph(s.i0, s.i1, s.c0, s.c1, 0.3, MorphOptions(), expected);
  EXPECT_TRUE(identical(view, expected));
  EXPECT_EQ(big.at<cv::Vec3b>(0, 0), cv::Vec3b(7, 7, 7));  // nothing outside the view is touched
}

TEST(PairMorph, InBetweensAreNoSofterThanTheEndpoints) {
  SquareCase s;
  MorphPair pair;
  pair.prepare(s.i0, s.i1, s.c0, s.c1, MorphOptions());
  const double ends = std::min(sharpness(s.i0), sharpness(s.i1));
  for (double alpha : {0.25, 0.5, 0.75}) EXPECT_GE(sharpness(render(pair, alpha)), 0.97 * ends) << alpha;
  // ...which a median over the whole frame would not keep.
  MorphOptions full;
  full.median = MedianScope::kFullFrame;
  MorphPair fullPair;
  fullPair.prepare(s.i0, s.i1, s.c0, s.c1, full);
  EXPECT_LT(sharpness(render(fullPair, 0.5)), 0.8 * ends);
}

TEST(PairMorph, RejectsBadInput) {
  SquareCase s;
  MorphPair pair;
  try {
    pair.prepare(s.i0, s.i1(cv::Rect(0, 0, 10, 10)), s.c0, s.c1, MorphOptions());
    FAIL();
  } catch (const Error& e) {
    EXPECT_STREQ(e.what(), "The two images of a morph must be CV_8UC3 of one size.");
    EXPECT_EQ(e.where(), "image 1 (10x10 CV_8UC3, image 0 is 96x80 CV_8UC3)");
  }
  cv::Mat bad = s.c1.clone();
  bad.at<cv::Vec2f>(3, 5)[1] = std::numeric_limits<float>::quiet_NaN();
  for (bool parallel : {false, true}) {
    try {
      pair.prepare(s.i0, s.i1, s.c0, bad, MorphOptions(), parallel);
      FAIL();
    } catch (const Error& e) {
      EXPECT_STREQ(e.what(), "The flow holds a non-finite value; rebuild the model or fix the flow.");
      EXPECT_EQ(e.where(), "flow C_10 at (5, 3)");
    }
  }
  pair.prepare(s.i0, s.i1, s.c0, s.c1, MorphOptions());
  MorphRenderer r;
  cv::Mat out;
  try {
    r.render(pair, 1.5, out);
    FAIL();
  } catch (const Error& e) {
    EXPECT_STREQ(e.what(), "The morph parameter alpha must lie in [0, 1].");
    EXPECT_EQ(e.where(), "alpha = 1.500000");
  }
  EXPECT_THROW(r.render(MorphPair(), 0.5, out), Error);
}

}  // namespace
}  // namespace miketalk::morph
