// SPDX-License-Identifier: LGPL-2.1-or-later
// Rendering and ground truth of the synthetic subject.
#include <cmath>
#include <string>

#include <glib.h>
#include <gtest/gtest.h>
#include <opencv2/core/utility.hpp>
#include <opencv2/imgproc.hpp>

#include "common/error.h"
#include "synth/synthetic_face.h"

namespace synth = miketalk::synth;
using synth::Articulation;
using synth::Surface;
using synth::SyntheticFace;

namespace {

const SyntheticFace& face() {
  static const SyntheticFace f;
  return f;
}

const Articulation& V(const char* name) { return synth::visemeArticulation(name); }

cv::Mat render(const Articulation& a) {
  cv::Mat img;
  face().render(a, img);
  return img;
}

std::string sha256(const cv::Mat& m) {
  EXPECT_TRUE(m.isContinuous());
  gchar* s = g_compute_checksum_for_data(G_CHECKSUM_SHA256, m.data, m.total() * m.elemSize());
  std::string r(s);
  g_free(s);
  return r;
}

int countInterior(const cv::Mat& ids) {
  int n = 0;
  for (int y = 0; y < ids.rows; ++y)
    for (int x = 0; x < ids.cols; ++x)
      n += synth::isMouthInterior(static_cast<Surface>(ids.at<uint8_t>(y, x)));
  return n;
}

// Mouth box (pixels) of the default size: the lip line is at y = 327.
const cv::Rect kMouthBox(192 - 80, 327 - 40, 160, 110);

cv::Vec2f bilinear(const cv::Mat& f, double x, double y) {
  int ix = static_cast<int>(std::floor(x)), iy = static_cast<int>(std::floor(y));
  double ax = x - ix, ay = y - iy;
  auto at = [&](int xx, int yy) { return f.at<cv::Vec2f>(yy, xx); };
  cv::Vec2f r = at(ix, iy) * static_cast<float>((1 - ax) * (1 - ay)) +
                at(ix + 1, iy) * static_cast<float>(ax * (1 - ay)) +
                at(ix, iy + 1) * static_cast<float>((1 - ax) * ay) +
                at(ix + 1, iy + 1) * static_cast<float>(ax * ay);
  return r;
}

// PSNR over mask pixels of a against b.
double maskedPsnr(const cv::Mat& a, const cv::Mat& b, const cv::Mat& mask) {
  double se = 0;
  long n = 0;
  for (int y = 0; y < a.rows; ++y)
    for (int x = 0; x < a.cols; ++x) {
      if (!mask.at<uint8_t>(y, x)) continue;
      for (int c = 0; c < 3; ++c) {
        double d = double(a.at<cv::Vec3b>(y, x)[c]) - double(b.at<cv::Vec3b>(y, x)[c]);
        se += d * d;
      }
      n += 3;
    }
  EXPECT_GT(n, 0);
  double mse = se / n;
  return mse <= 0 ? 99.0 : 10 * std::log10(255.0 * 255.0 / mse);
}

}  // namespace

TEST(SynthFace, DefaultSizeIsEvenAndTallEnough) {
  EXPECT_EQ(face().size(), cv::Size(384, 480));
  cv::Mat img = render(V("#"));
  EXPECT_EQ(img.type(), CV_8UC3);
  EXPECT_EQ(img.size(), cv::Size(384, 480));
}

TEST(SynthFace, OtherSizesKeepTheClosedMouthClosed) {
  // Edge offsets are in pixels, so a small face must not leak teeth through the seam either.
  for (cv::Size size : {cv::Size(192, 240), cv::Size(640, 480)}) {
    SyntheticFace f(size);
    cv::Mat img, ids, flow, valid;
    f.render(V("aa"), img);
    EXPECT_EQ(img.size(), size);
    f.surfaces(V("#"), ids);
    EXPECT_EQ(countInterior(ids), 0) << size;
    f.surfaces(V("aa"), ids);
    EXPECT_GT(countInterior(ids), 2000 * size.area() / (384 * 480) / 2) << size;
    f.correspondence(V("k"), V("k"), flow, valid);
    EXPECT_LT(cv::norm(flow, cv::NORM_INF), 1e-4) << size;
    EXPECT_GT(cv::countNonZero(valid), 0.9 * valid.total()) << size;
  }
}

TEST(SynthFace, RejectsBadSizes) {
  EXPECT_THROW(SyntheticFace(cv::Size(385, 480)), miketalk::Error);
  EXPECT_THROW(SyntheticFace(cv::Size(384, 200)), miketalk::Error);
  EXPECT_THROW(SyntheticFace(cv::Size(200, 480)), miketalk::Error);
  try {
    SyntheticFace f(cv::Size(384, 481));
    FAIL();
  } catch (const miketalk::Error& e) {
    EXPECT_EQ(e.describe(),
              "384x481: the synthetic face needs an even width and height; round the size to even numbers");
  }
}

TEST(SynthFace, UnknownVisemeNamesTheValidOnes) {
  try {
    synth::visemeArticulation("zz");
    FAIL() << "no error";
  } catch (const miketalk::Error& e) {
    EXPECT_EQ(std::string(e.what()),
              "unknown viseme 'zz'; the synthetic subject knows: p f t w ch k i e aa uh @@ oo u w-au o-ou #");
    EXPECT_EQ(e.where(), "zz");
  }
}

TEST(SynthFace, RenderIsDeterministicAcrossRunsAndThreadCounts) {
  const int threads = cv::getNumThreads();
  cv::Mat a = render(V("aa"));
  cv::Mat b = render(V("aa"));
  cv::setNumThreads(1);
  cv::Mat c = render(V("aa"));
  SyntheticFace fresh;  // textures painted single-threaded
  cv::Mat d;
  fresh.render(V("aa"), d);
  cv::setNumThreads(3);
  cv::Mat e = render(V("aa"));
  cv::setNumThreads(threads);
  EXPECT_EQ(cv::norm(a, b, cv::NORM_INF), 0);
  EXPECT_EQ(cv::norm(a, c, cv::NORM_INF), 0);
  EXPECT_EQ(cv::norm(a, d, cv::NORM_INF), 0);
  EXPECT_EQ(cv::norm(a, e, cv::NORM_INF), 0);
}

TEST(SynthFace, PinnedChecksumOfOneRender) {
  // Changes whenever the subject's look changes: update it on purpose only, and
  // rebuild the default model with it.
  EXPECT_EQ(sha256(render(V("aa"))), "17c08366a1a9b17d90c0dbf5efed9ba5f3df66e8df11d54953fac7616ec461e6");
}

TEST(SynthFace, LerpEndpointsRenderTheEndpoints) {
  cv::Mat a = render(V("i")), b = render(V("oo"));
  EXPECT_EQ(cv::norm(render(synth::lerp(V("i"), V("oo"), 0.0f)), a, cv::NORM_INF), 0);
  EXPECT_EQ(cv::norm(render(synth::lerp(V("i"), V("oo"), 1.0f)), b, cv::NORM_INF), 0);
  Articulation m = synth::lerp(V("i"), V("oo"), 0.5f);
  EXPECT_FLOAT_EQ(m.jaw_open, 0.5f * (V("i").jaw_open + V("oo").jaw_open));
  EXPECT_FLOAT_EQ(m.lip_spread, 0.5f * (V("i").lip_spread + V("oo").lip_spread));
}

TEST(SynthFace, ClosedMouthShowsNoInteriorOpenMouthShowsMuch) {
  cv::Mat ids;
  face().surfaces(V("#"), ids);
  EXPECT_EQ(countInterior(ids), 0);
  face().surfaces(V("p"), ids);
  EXPECT_EQ(countInterior(ids), 0);
  face().surfaces(V("aa"), ids);
  const int open = countInterior(ids);
  EXPECT_GT(open, 2000);
  // In the image: the mouth box of `aa` has many dark cavity and bright teeth pixels, `#` none.
  auto count = [](const cv::Mat& img, bool dark) {
    cv::Mat grey;
    cv::cvtColor(img(kMouthBox), grey, cv::COLOR_BGR2GRAY);
    return dark ? cv::countNonZero(grey < 30) : cv::countNonZero(grey > 175);
  };
  cv::Mat closed = render(V("#")), wide = render(V("aa"));
  EXPECT_LT(count(closed, true), 60);  // the shaded seam between the lips and its corners
  EXPECT_GT(count(wide, true), 1000);
  EXPECT_GT(count(wide, false), 80);
  // The interior is where the renderer says it is: cavity pixels are dark.
  int dark_cavity = 0, cavity = 0;
  cv::Mat grey;
  cv::cvtColor(wide, grey, cv::COLOR_BGR2GRAY);
  for (int y = 0; y < ids.rows; ++y)
    for (int x = 0; x < ids.cols; ++x)
      if (ids.at<uint8_t>(y, x) == uint8_t(Surface::kCavity)) {
        ++cavity;
        dark_cavity += grey.at<uint8_t>(y, x) < 45;
      }
  EXPECT_GT(cavity, 1000);
  EXPECT_GT(dark_cavity, cavity * 9 / 10);
}

TEST(SynthFace, JawAndChinDropWithJawOpen) {
  // Lowest skin pixel on the centre column: the chin.
  auto chin = [](const Articulation& a) {
    cv::Mat ids;
    face().surfaces(a, ids);
    for (int y = ids.rows - 1; y >= 0; --y)
      if (ids.at<uint8_t>(y, 192) == uint8_t(Surface::kSkin)) return y;
    return -1;
  };
  Articulation half, full;
  half.jaw_open = 0.5f;
  full.jaw_open = 1.0f;
  const int c0 = chin(V("#")), c1 = chin(half), c2 = chin(full);
  EXPECT_NEAR(c1 - c0, 22, 1);
  EXPECT_NEAR(c2 - c0, 44, 1);
  // A point of the chin moves straight down by the jaw drop; the forehead stays.
  cv::Point2d q;
  ASSERT_TRUE(face().mapPoint(V("#"), full, {192, 370}, q));
  EXPECT_NEAR(q.x, 192, 1e-6);
  EXPECT_NEAR(q.y, 414, 1e-6);
  ASSERT_TRUE(face().mapPoint(V("#"), full, {150, 150}, q));
  EXPECT_NEAR(q.x, 150, 1e-9);
  EXPECT_NEAR(q.y, 150, 1e-9);
}

TEST(SynthFace, SelfCorrespondenceIsZeroAndValid) {
  for (const char* v : {"#", "aa", "f", "u"}) {
    cv::Mat flow, valid;
    face().correspondence(V(v), V(v), flow, valid);
    ASSERT_EQ(flow.type(), CV_32FC2);
    ASSERT_EQ(valid.type(), CV_8U);
    EXPECT_LT(cv::norm(flow, cv::NORM_INF), 1e-4) << v;
    // Only pixels on anti-aliased edges are invalid.
    EXPECT_GT(cv::countNonZero(valid), 0.95 * valid.total()) << v;
    // The face (cheeks, forehead, nose) is fully valid.
    EXPECT_EQ(cv::countNonZero(valid(cv::Rect(130, 240, 40, 40))), 1600) << v;
    EXPECT_EQ(cv::countNonZero(valid(cv::Rect(150, 130, 80, 40))), 3200) << v;
  }
}

TEST(SynthFace, ExactRoundTripIsIdentity) {
  // Point by point, without grid interpolation: a -> b -> a returns to the start.
  const std::pair<const char*, const char*> pairs[] = {{"#", "aa"}, {"i", "u"}, {"f", "oo"}, {"w", "e"}};
  for (const auto& pr : pairs) {
    cv::Mat flow, valid;
    face().correspondence(V(pr.first), V(pr.second), flow, valid);
    double worst = 0;
    int checked = 0;
    for (int y = kMouthBox.y - 20; y < kMouthBox.y + kMouthBox.height + 40; ++y)
      for (int x = kMouthBox.x; x < kMouthBox.x + kMouthBox.width; ++x) {
        if (!valid.at<uint8_t>(y, x)) continue;
        cv::Point2d q, back;
        ASSERT_TRUE(face().mapPoint(V(pr.first), V(pr.second), {double(x), double(y)}, q));
        cv::Vec2f f = flow.at<cv::Vec2f>(y, x);
        EXPECT_NEAR(q.x, x + f[0], 1e-3);
        EXPECT_NEAR(q.y, y + f[1], 1e-3);
        ASSERT_TRUE(face().mapPoint(V(pr.second), V(pr.first), q, back));
        worst = std::max(worst, std::hypot(back.x - x, back.y - y));
        ++checked;
      }
    EXPECT_GT(checked, 5000) << pr.first << "->" << pr.second;
    EXPECT_LT(worst, 1e-6) << pr.first << "->" << pr.second;
  }
}

TEST(SynthFace, GridRoundTripIsIdentityOnValidPixels) {
  // Through the two flow fields, reading the return flow bilinearly: only the
  // interpolation of a smooth field separates it from the identity. The largest
  // errors (about 0.13 px) sit where the mouth's fields bend fastest, near the
  // lip corners; 99.5% of the pixels are within 0.05 px.
  const std::pair<const char*, const char*> pairs[] = {{"#", "aa"}, {"i", "u"}, {"f", "oo"}, {"w", "e"}};
  for (const auto& pr : pairs) {
    cv::Mat fab, vab, fba, vba;
    face().correspondence(V(pr.first), V(pr.second), fab, vab);
    face().correspondence(V(pr.second), V(pr.first), fba, vba);
    double worst = 0, sum = 0;
    long checked = 0, over = 0;
    for (int y = 0; y < fab.rows; ++y)
      for (int x = 0; x < fab.cols; ++x) {
        if (!vab.at<uint8_t>(y, x)) continue;
        cv::Vec2f f = fab.at<cv::Vec2f>(y, x);
        double qx = x + f[0], qy = y + f[1];
        int ix = static_cast<int>(std::floor(qx)), iy = static_cast<int>(std::floor(qy));
        if (!(vba.at<uint8_t>(iy, ix) && vba.at<uint8_t>(iy, ix + 1) && vba.at<uint8_t>(iy + 1, ix) &&
              vba.at<uint8_t>(iy + 1, ix + 1)))
          continue;
        cv::Vec2f g = bilinear(fba, qx, qy);
        double ex = qx + g[0] - x, ey = qy + g[1] - y;
        double e = std::sqrt(ex * ex + ey * ey);
        worst = std::max(worst, e);
        sum += e;
        over += e >= 0.05;
        ++checked;
      }
    EXPECT_GT(checked, 150000) << pr.first << "->" << pr.second;
    EXPECT_LT(sum / checked, 0.002) << pr.first << "->" << pr.second;
    EXPECT_LT(over, checked / 200) << pr.first << "->" << pr.second;
    EXPECT_LT(worst, 0.2) << pr.first << "->" << pr.second;
  }
}

TEST(SynthFace, TrueFlowWarpReproducesTheTarget) {
  const std::pair<const char*, const char*> pairs[] = {
      {"#", "aa"}, {"aa", "#"}, {"i", "u"}, {"f", "ch"}, {"oo", "t"}};
  for (const auto& pr : pairs) {
    cv::Mat a = render(V(pr.first)), b = render(V(pr.second));
    // Backward warp: for each pixel of b, read a where that point is in a.
    cv::Mat fba, vba;
    face().correspondence(V(pr.second), V(pr.first), fba, vba);
    cv::Mat map(fba.size(), CV_32FC2);
    for (int y = 0; y < map.rows; ++y)
      for (int x = 0; x < map.cols; ++x)
        map.at<cv::Vec2f>(y, x) = fba.at<cv::Vec2f>(y, x) + cv::Vec2f(float(x), float(y));
    cv::Mat warped;
    cv::remap(a, warped, map, cv::noArray(), cv::INTER_LINEAR, cv::BORDER_REPLICATE);
    double psnr = maskedPsnr(warped, b, vba);
    EXPECT_GE(psnr, 50.0) << pr.first << "->" << pr.second;  // measured >= 53.8 dB
    // The same on the valid pixels that move (> 0.5 px) alone: `miketalk-synth
    // check-truth` measured at least 42.2 dB over all 240 pairs.
    cv::Mat moving = cv::Mat::zeros(vba.size(), CV_8U);
    for (int y = 0; y < map.rows; ++y)
      for (int x = 0; x < map.cols; ++x)
        if (vba.at<uint8_t>(y, x) && cv::norm(fba.at<cv::Vec2f>(y, x)) > 0.5) moving.at<uint8_t>(y, x) = 255;
    EXPECT_GT(cv::countNonZero(moving), 1000) << pr.first << "->" << pr.second;
    EXPECT_GE(maskedPsnr(warped, b, moving), 40.0) << pr.first << "->" << pr.second;
  }
}

TEST(SynthFace, InteriorIsNotValidAgainstAClosedMouth) {
  cv::Mat ids, flow, valid;
  face().surfaces(V("aa"), ids);
  face().correspondence(V("aa"), V("#"), flow, valid);
  int interior = 0, interior_valid = 0;
  for (int y = 0; y < ids.rows; ++y)
    for (int x = 0; x < ids.cols; ++x)
      if (synth::isMouthInterior(static_cast<Surface>(ids.at<uint8_t>(y, x)))) {
        ++interior;
        interior_valid += valid.at<uint8_t>(y, x) != 0;
      }
  EXPECT_GT(interior, 2000);
  EXPECT_EQ(interior_valid, 0);
  // Interior seen in two open poses corresponds (rigid teeth and tongue).
  face().correspondence(V("aa"), V("uh"), flow, valid);
  int both = 0;
  for (int y = 0; y < ids.rows; ++y)
    for (int x = 0; x < ids.cols; ++x)
      if (ids.at<uint8_t>(y, x) == uint8_t(Surface::kCavity) && valid.at<uint8_t>(y, x)) ++both;
  EXPECT_GT(both, 300);
}

TEST(SynthFace, DisplacementIsFoldFreeForEveryViseme) {
  for (const auto& n : synth::visemeNames()) EXPECT_GT(face().minJacobianDeterminant(V(n.c_str())), 0.3) << n;
}

TEST(SynthFace, DisplacementIsFoldFreeAtTheCornersOfTheParameterBox) {
  // Every skin parameter at an end of its range, in all 256 combinations.
  double worst = 1e9;
  for (int m = 0; m < 256; ++m) {
    Articulation a;
    a.jaw_open = (m & 1) ? 1.f : 0.f;
    a.lip_spread = (m & 2) ? 1.f : -1.f;
    a.rounding = (m & 4) ? 1.f : 0.f;
    a.protrusion = (m & 8) ? 1.f : 0.f;
    a.upper_lip_raise = (m & 16) ? 1.f : 0.f;
    a.lower_lip_raise = (m & 32) ? 1.f : -1.f;
    a.lower_lip_tuck = (m & 64) ? 1.f : 0.f;
    a.teeth = (m & 128) ? 1.f : 0.f;  // (the tongue does not move the skin)
    worst = std::min(worst, face().minJacobianDeterminant(a, 4.0));
  }
  EXPECT_GT(worst, 0.1);
}

// Expressions (blink, brow, gaze): fold-free over their whole box. The lids
// close to 3% of the opening; with a glance the shear takes the smallest
// determinant to 0.0138 (blink 1, gaze +-1), still positive.
TEST(SynthFace, ExpressionsAreFoldFreeAtTheCornersOfTheirBox) {
  double worst = 1e9;
  for (float blink : {0.f, 0.5f, 1.f})
    for (float brow : {0.f, 1.f})
      for (float gaze : {-1.f, 0.f, 1.f}) {
        Articulation a = V("#");
        a.blink = blink;
        a.brow = brow;
        a.gaze = gaze;
        if (blink == 0 && brow == 0 && gaze == 0) continue;
        worst = std::min(worst, face().minJacobianDeterminant(a, 1.0));
      }
  EXPECT_GT(worst, 0.01);
}

// An expression changes the eyes and brows only: the mouth, jaw and
// everything below the eyes are the same bytes as without it.
TEST(SynthFace, ExpressionsLeaveTheMouthAlone) {
  for (const char* v : {"#", "aa", "u"}) {
    Articulation a = V(v);
    const cv::Mat plain = render(a);
    a.blink = 1;
    a.brow = 1;
    a.gaze = -1;
    const cv::Mat expressive = render(a);
    const cv::Rect below(0, 250, plain.cols, plain.rows - 250);
    cv::Mat d;
    cv::absdiff(plain(below), expressive(below), d);
    EXPECT_EQ(cv::countNonZero(d.reshape(1)), 0) << v;
    cv::absdiff(plain, expressive, d);
    EXPECT_GT(cv::countNonZero(d.reshape(1)), 5000) << v;  // the eyes closed and the brows rose
  }
}

// The truth holds for the expressions as for the mouth: the rest image
// backward-warped by the true flow reproduces each expression.
TEST(SynthFace, TrueFlowWarpReproducesTheExpressions) {
  for (int e = 0; e < 4; ++e) {
    Articulation to = V("#");
    if (e == 0) to.blink = 1;
    if (e == 1) to.brow = 1;
    if (e == 2) to.gaze = -1;
    if (e == 3) to.gaze = 0.6f, to.blink = 0.5f;
    cv::Mat a = render(V("#")), b = render(to);
    cv::Mat fba, vba;
    face().correspondence(to, V("#"), fba, vba);
    cv::Mat map(fba.size(), CV_32FC2);
    for (int y = 0; y < map.rows; ++y)
      for (int x = 0; x < map.cols; ++x)
        map.at<cv::Vec2f>(y, x) = fba.at<cv::Vec2f>(y, x) + cv::Vec2f(float(x), float(y));
    cv::Mat warped;
    cv::remap(a, warped, map, cv::noArray(), cv::INTER_LINEAR, cv::BORDER_REPLICATE);
    cv::Mat moving = cv::Mat::zeros(vba.size(), CV_8U);
    for (int y = 0; y < map.rows; ++y)
      for (int x = 0; x < map.cols; ++x)
        if (vba.at<uint8_t>(y, x) && cv::norm(fba.at<cv::Vec2f>(y, x)) > 0.5) moving.at<uint8_t>(y, x) = 255;
    EXPECT_GT(cv::countNonZero(moving), 500) << e;
    // Measured: valid 54.3 / 58.9 / 49.3 / 52.0 dB, moving 35.5 / 52.4 /
    // 31.3 / 33.8 dB (blink, brow, gaze, both): where the lids squeeze the
    // opening or the sclera is compressed, the remap minifies the texture.
    EXPECT_GE(maskedPsnr(warped, b, vba), 48.0) << e;
    EXPECT_GE(maskedPsnr(warped, b, moving), 30.0) << e;
  }
}

// A region render is render()'s crop, byte for byte (the Newton solves
// restarted at the region's edge converge to the same points).
TEST(SynthFace, RegionRenderIsTheCropOfTheRender) {
  const cv::Rect box(94, 259, 197, 182);
  for (const char* v : {"#", "aa", "f", "oo"}) {
    const Articulation pose = synth::lerp(V(v), V("i"), 0.37f);
    cv::Mat region, d;
    face().renderRegion(pose, box, region);
    ASSERT_EQ(region.size(), box.size());
    cv::absdiff(region, render(pose)(box), d);
    EXPECT_EQ(cv::countNonZero(d.reshape(1)), 0) << v;
  }
  // A region leaving the image is clipped to it.
  cv::Mat clipped;
  face().renderRegion(V("#"), cv::Rect(300, 400, 200, 200), clipped);
  EXPECT_EQ(clipped.size(), cv::Size(84, 80));
}

namespace {

cv::Matx23d shift(double dx, double dy) { return cv::Matx23d(1, 0, dx, 0, 1, dy); }

}  // namespace

// Head motion's truth (issue 11): the identity is render() and the matte
// headMatte(); a whole-pixel shift moves every head pixel and its matte by
// exactly that over the unmoved backdrop.
TEST(SynthFace, MovedHeadAtWholePixelsIsTheRenderMoved) {
  cv::Mat still = render(V("aa")), matte, moved, moved_matte, backdrop, d;
  face().headMatte(V("aa"), matte);
  face().renderBackground(backdrop);
  face().renderMovedHead(V("aa"), shift(0, 0), moved);
  cv::absdiff(moved, still, d);
  EXPECT_EQ(cv::countNonZero(d.reshape(1)), 0);
  face().renderMovedHead(V("aa"), shift(5, -3), moved);
  face().movedHeadMatte(V("aa"), shift(5, -3), moved_matte);
  // Away from the head (its matte and a pixel around it: coverage under half
  // a level still tints a colour), the backdrop.
  cv::Mat near_head;
  cv::dilate(matte, near_head, cv::getStructuringElement(cv::MORPH_RECT, {3, 3}));
  int head = 0, behind = 0;
  for (int y = 3; y < still.rows - 3; ++y)
    for (int x = 5; x < still.cols - 5; ++x) {
      const int m = matte.at<uint8_t>(y, x);
      ASSERT_EQ(moved_matte.at<uint8_t>(y - 3, x + 5), m) << x << "," << y;
      if (m == 255) {
        ASSERT_EQ(moved.at<cv::Vec3b>(y - 3, x + 5), still.at<cv::Vec3b>(y, x)) << x << "," << y;
        ++head;
      }
      if (near_head.at<uint8_t>(y + 3, x - 5) == 0) {
        ASSERT_EQ(moved.at<cv::Vec3b>(y, x), backdrop.at<cv::Vec3b>(y, x)) << x << "," << y;
        ++behind;
      }
    }
  EXPECT_GT(head, 60000);
  EXPECT_GT(behind, 80000);
}

// A rotation: a head point lands where the transform says. Inside the head
// (away from its outline) the moved render at p is render() at the head's
// point T^-1 p, to within bilinear interpolation of render() (a few levels
// on the skin's texture); and the matte's area is kept.
TEST(SynthFace, MovedHeadRotatesAboutThePoint) {
  const double a = 2.0 * M_PI / 180, co = std::cos(a), si = std::sin(a);
  const cv::Point2d c(192, 380);
  // Counter-clockwise on screen (y down), about c.
  const cv::Matx23d t(co, si, c.x - co * c.x - si * c.y, -si, co, c.y + si * c.x - co * c.y);
  const cv::Mat still = render(V("#"));
  cv::Mat moved, matte, moved_matte, back;
  face().renderMovedHead(V("#"), t, moved);
  face().headMatte(V("#"), matte);
  face().movedHeadMatte(V("#"), t, moved_matte);
  EXPECT_NEAR(cv::sum(moved_matte)[0] / cv::sum(matte)[0], 1.0, 1e-3);
  // The inverse map, for cv::remap: pixel p reads render() at T^-1 p.
  cv::Mat map(still.size(), CV_32FC2);
  for (int y = 0; y < map.rows; ++y)
    for (int x = 0; x < map.cols; ++x) {
      const double dx = x - t(0, 2), dy = y - t(1, 2);
      map.at<cv::Vec2f>(y, x) = cv::Vec2f(float(co * dx - si * dy), float(si * dx + co * dy));
    }
  cv::remap(still, back, map, cv::noArray(), cv::INTER_LINEAR, cv::BORDER_REPLICATE);
  cv::Mat inside;
  cv::erode(moved_matte == 255, inside, cv::getStructuringElement(cv::MORPH_RECT, {7, 7}));
  EXPECT_GT(cv::countNonZero(inside), 55000);
  EXPECT_GE(maskedPsnr(moved, back, inside), 40.0);
  cv::Mat d;
  cv::absdiff(moved, still, d);
  EXPECT_GT(cv::countNonZero(d.reshape(1)), 100000);  // it did move
  // Not a motion: an error naming what to give.
  try {
    face().renderMovedHead(V("#"), cv::Matx23d(0, 0, 0, 0, 0, 0), moved);
    ADD_FAILURE() << "no error";
  } catch (const miketalk::Error& e) {
    EXPECT_NE(std::string(e.what()).find("invertible transform"), std::string::npos) << e.what();
  }
}
