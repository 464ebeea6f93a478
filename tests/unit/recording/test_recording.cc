// SPDX-License-Identifier: LGPL-2.1-or-later
// lib/recording: candidate times, script coverage and its message, the
// medoid, face finding and head registration against a known motion.
#include <gtest/gtest.h>

#include <cmath>

#include <opencv2/imgproc.hpp>

#include "align/sphinx_aligner.h"
#include "common/data_dir.h"
#include "common/error.h"
#include "recording/exemplar_choice.h"
#include "recording/face_layout.h"
#include "recording/head_registration.h"
#include "recording/script_coverage.h"
#include "recording/static_plate.h"
#include "recording/still_mouth.h"
#include "recording/viseme_candidates.h"
#include "synth/recorded_take.h"
#include "synth/synthetic_face.h"

using namespace miketalk;

namespace {

PhoneMap radio() { return PhoneMap::load(phoneMapPath("radio")); }

}  // namespace

TEST(VisemeCandidates, PhoneCentresAndDiphthongHalves) {
  const PhoneMap map = radio();
  UtteranceTimeline t;
  t.phones = {{"pau", 0, 100}, {"b", 100, 200}, {"ow", 200, 600}, {"pau", 600, 1000}};
  const auto c = visemeCandidates(t, map);
  ASSERT_EQ(c.size(), 5u);
  EXPECT_EQ(c[0].time_ns, 50);
  EXPECT_EQ(c[0].viseme, map.visemeIndex("#"));
  EXPECT_EQ(c[1].time_ns, 150);
  EXPECT_EQ(c[1].viseme, map.visemeIndex("p"));
  EXPECT_EQ(c[2].time_ns, 300);  // ow = o-ou;u: centres of its halves
  EXPECT_EQ(c[2].viseme, map.visemeIndex("o-ou"));
  EXPECT_EQ(c[3].time_ns, 500);
  EXPECT_EQ(c[3].viseme, map.visemeIndex("u"));
  EXPECT_EQ(c[3].phone, 2u);
  EXPECT_EQ(c[4].time_ns, 800);
  // The span each target stands for: its phone, or its half of a diphthong.
  EXPECT_EQ(c[1].start_ns, 100);
  EXPECT_EQ(c[1].end_ns, 200);
  EXPECT_EQ(c[2].start_ns, 200);
  EXPECT_EQ(c[2].end_ns, 400);
  EXPECT_EQ(c[3].start_ns, 400);
  EXPECT_EQ(c[3].end_ns, 600);
}

TEST(VisemeCandidates, SpanFramesStayInsideThePhone) {
  // 25 fps: frame k shows k * 40 ms. A phone from 130 to 290 ms, centre 210 ms (frame 5).
  VisemeCandidate c{0, 210'000'000, 0, 130'000'000, 290'000'000};
  EXPECT_EQ(frameAt(c.time_ns, 25), 5);
  EXPECT_EQ(spanFrames(c, 25, 2), (std::vector<int>{4, 5, 6, 7}));  // 120 ms is before the phone
  EXPECT_EQ(spanFrames(c, 25, 1), (std::vector<int>{4, 5, 6}));
  EXPECT_EQ(spanFrames(c, 25, 0), (std::vector<int>{5}));
  // A phone shorter than a frame still gives the frame nearest its centre.
  VisemeCandidate s{0, 221'000'000, 0, 212'000'000, 230'000'000};
  EXPECT_EQ(spanFrames(s, 25, 2), (std::vector<int>{6}));
  // No frame before the first.
  VisemeCandidate z{0, 20'000'000, 0, 0, 40'000'000};
  EXPECT_EQ(spanFrames(z, 25, 2), (std::vector<int>{0, 1}));
}

TEST(VisemeCandidates, UnknownPhoneIsNamed) {
  UtteranceTimeline t;
  t.phones = {{"qq", 0, 100}};
  try {
    visemeCandidates(t, radio());
    FAIL();
  } catch (const Error& e) {
    EXPECT_EQ(e.describe(),
              "qq: the phone 'qq' is not in the phone map; give a map that covers the aligner's phones");
  }
}

TEST(ScriptCoverage, MissingVisemesAreListedWithWords) {
  const PhoneMap map = radio();
  SphinxAligner dict(16000);
  const auto words = SphinxAligner::transcriptWords("Bob sees a red cat.");
  const ScriptCoverage c = scriptCoverage(
      words, [&](const std::string& w) { return dict.pronunciation(w); }, map);
  EXPECT_TRUE(c.unknown_words.empty());
  EXPECT_EQ(c.counts[size_t(map.visemeIndex("p"))], 2);                                 // b, b
  EXPECT_EQ(c.counts[size_t(map.visemeIndex("e"))], 2);                                 // eh, ae
  const std::vector<std::string> expected{"f", "ch", "@@", "oo", "u", "w-au", "o-ou"};  // aa: bob, w: red
  EXPECT_EQ(c.missing, expected);
  EXPECT_EQ(
      missingVisemesMessage({"f", "u"}),
      "the script never shows the viseme(s) 'f' (words with it: five, fever, off), 'u' (words with it: "
      "boot, book, food); add such words to the script and read them (docs/recording.md has a script that "
      "covers all 16)");
}

TEST(ScriptCoverage, UnknownWordsAreNamedOnce) {
  const PhoneMap map = radio();
  auto pron = [](const std::string& w) {
    return w == "zqxv" ? std::vector<std::string>{} : std::vector<std::string>{"p"};
  };
  const ScriptCoverage c = scriptCoverage({"pa", "zqxv", "pa", "zqxv"}, pron, map);
  EXPECT_EQ(c.unknown_words, std::vector<std::string>{"zqxv"});
  EXPECT_EQ(c.counts[size_t(map.visemeIndex("p"))], 2);
}

// Every suggested word shows its viseme in the CMU dictionary the aligner uses.
TEST(ScriptCoverage, SuggestedWordsShowTheirViseme) {
  const PhoneMap map = radio();
  SphinxAligner dict(16000);
  for (const auto& v : map.visemes()) {
    if (v == "#") continue;
    const auto& words = wordsShowing(v);
    ASSERT_EQ(words.size(), 3u) << v;
    for (const auto& w : words) {
      const ScriptCoverage c = scriptCoverage(
          {w}, [&](const std::string& x) { return dict.pronunciation(x); }, map);
      EXPECT_GT(c.counts[size_t(map.visemeIndex(v))], 0) << w << " for " << v;
    }
  }
}

TEST(ExemplarChoice, MedoidIgnoresTheOutlier) {
  std::vector<cv::Mat> m;
  for (int v : {10, 12, 11, 200, 13}) m.push_back(cv::Mat(4, 4, CV_8UC3, cv::Scalar::all(v)));
  EXPECT_EQ(medoidIndex(m), 1);  // 12: the smallest summed distance (192 against 193 for 11 and 13)
  EXPECT_EQ(medoidIndex({}), -1);
  EXPECT_EQ(medoidIndex({m[3]}), 0);
}

TEST(ExemplarChoice, MeanImage) {
  const cv::Mat m = meanImage(
      {cv::Mat(2, 3, CV_8UC3, cv::Scalar(10, 20, 30)), cv::Mat(2, 3, CV_8UC3, cv::Scalar(11, 20, 0))});
  ASSERT_EQ(m.type(), CV_32FC3);
  EXPECT_EQ(m.at<cv::Vec3f>(1, 2), cv::Vec3f(10.5f, 20.0f, 15.0f));
}

TEST(ExemplarChoice, MostDistinctIsFurthestAlongTheViseme) {
  // One-pixel two-channel "mouths": the recording's average at (0, 0), the
  // viseme's typical frame at (10, 0). Coarticulated frames lie between the
  // average and the viseme; (14, 0) is the clearest. (3, 40) is far from the
  // average, but not towards the viseme (along 3), so it loses.
  auto px = [](float a, float b) { return cv::Mat(1, 1, CV_32FC2, cv::Scalar(a, b)); };
  const cv::Mat mean = px(0, 0), typical = px(10, 0);
  EXPECT_EQ(mostDistinctIndex({px(6, 0), px(14, 0), px(3, 40), px(10, 1)}, typical, mean), 1);
  EXPECT_EQ(mostDistinctIndex({px(-20, 0), px(2, 0)}, typical, mean), 1);  // the other way from the viseme
  EXPECT_EQ(mostDistinctIndex({px(7, 0), px(7, 5)}, typical, mean), 0);    // ties: the lower index
  EXPECT_EQ(mostDistinctIndex({}, typical, mean), -1);
  // The typical frame at the average: no direction, the medoid (5 and 6 tie at 8: the lower index).
  EXPECT_EQ(mostDistinctIndex({px(0, 0), px(5, 0), px(6, 0), px(7, 0)}, mean, mean), 1);
  // 8-bit mouths against a float mean: channels summed in the projection.
  const std::vector<cv::Mat> u8 = {cv::Mat(1, 1, CV_8UC3, cv::Scalar(100, 100, 100)),
                                   cv::Mat(1, 1, CV_8UC3, cv::Scalar(120, 100, 100))};
  EXPECT_EQ(mostDistinctIndex(u8, u8[1], cv::Mat(1, 1, CV_32FC3, cv::Scalar(110, 100, 90))), 1);
  EXPECT_EQ(mostDistinctIndex(u8, u8[0], cv::Mat(1, 1, CV_32FC3, cv::Scalar(110, 100, 90))), 0);
}

TEST(ExemplarChoice, ImagesReadWhenAskedEachOnce) {
  // from-video reads its mouths from disk through an ImageAt: the mean and
  // the most distinct frame read each image once, and choose as the vector
  // forms do over the same images (random 8-bit mouths, fixed seed).
  cv::RNG rng(7);
  std::vector<cv::Mat> pool;
  for (int k = 0; k < 9; ++k) {
    cv::Mat m(5, 4, CV_8UC3);
    rng.fill(m, cv::RNG::UNIFORM, 0, 256);
    pool.push_back(m);
  }
  std::vector<int> reads(pool.size(), 0);
  const ImageAt at = [&](size_t k) {
    ++reads[k];
    return pool[k].clone();
  };
  const cv::Mat mean = meanImage(pool.size(), at);
  EXPECT_EQ(reads, std::vector<int>(pool.size(), 1));
  const cv::Mat expected = meanImage(pool);
  ASSERT_EQ(mean.type(), expected.type());
  EXPECT_EQ(cv::norm(mean, expected, cv::NORM_INF), 0.0);
  const cv::Mat typical = meanImage({pool[2], pool[5]});
  reads.assign(pool.size(), 0);
  EXPECT_EQ(mostDistinctIndex(pool.size(), at, typical, mean), mostDistinctIndex(pool, typical, mean));
  EXPECT_EQ(reads, std::vector<int>(pool.size(), 1));
  EXPECT_EQ(medoidIndex(pool.size(), at), medoidIndex(pool));
  EXPECT_EQ(mostDistinctIndex(0, at, typical, mean), -1);
  EXPECT_EQ(medoidIndex(0, at), -1);
}

TEST(StillMouth, SearchOverMouthsOfferedOneAtATime) {
  auto grey = [](int v) { return cv::Mat(2, 2, CV_8UC3, cv::Scalar::all(v)); };
  // Differences 1, 2, 1, 3, 2, 1, 9 (ids 10..16): nearest first, ties in the
  // order offered, at most `limit`; 9 is over the noise.
  const std::vector<int> values = {11, 12, 9, 13, 8, 11, 19};
  std::vector<cv::Mat> others;
  for (int v : values) others.push_back(grey(v));
  for (size_t limit : {0, 1, 2, 3, 4, 6, 8}) {
    SameMouthSearch search(grey(10), 3.5, limit);
    for (size_t k = 0; k < others.size(); ++k) search.offer(others[k], 10 + k);
    std::vector<size_t> expected;
    for (size_t k : sameMouthFrames(grey(10), others, 3.5, limit)) expected.push_back(10 + k);
    EXPECT_EQ(search.found(), expected) << "limit " << limit;
  }
  SameMouthSearch four(grey(10), 3.5, 4);
  for (size_t k = 0; k < others.size(); ++k) four.offer(others[k], 10 + k);
  EXPECT_EQ(four.found(), (std::vector<size_t>{10, 12, 15, 11}));
  SameMouthSearch all(grey(10), 3.5, 8);
  for (size_t k = 0; k < others.size(); ++k) all.offer(others[k], 10 + k);
  EXPECT_EQ(all.found(), (std::vector<size_t>{10, 12, 15, 11, 14, 13}));
}

TEST(StillMouth, FramesWithinTheNoiseNearestFirst) {
  auto grey = [](int v) { return cv::Mat(2, 2, CV_8UC3, cv::Scalar::all(v)); };
  EXPECT_DOUBLE_EQ(rmsDifference(grey(10), grey(13)), 3.0);
  cv::Mat half = grey(10);
  half.row(0).setTo(cv::Scalar::all(14));  // 4 on half the values: RMS sqrt(8)
  EXPECT_DOUBLE_EQ(rmsDifference(grey(10), half), std::sqrt(8.0));
  const std::vector<cv::Mat> others = {grey(14), grey(11), grey(30), grey(8), half};
  EXPECT_EQ(sameMouthFrames(grey(10), others, 3.0, 8), (std::vector<size_t>{1, 3, 4}));
  EXPECT_EQ(sameMouthFrames(grey(10), others, 4.0, 2), (std::vector<size_t>{1, 3}));
  EXPECT_TRUE(sameMouthFrames(grey(10), others, 0.5, 8).empty());
}

TEST(FaceLayout, FindsTheSyntheticFaceAndNotATestCard) {
  synth::SyntheticFace face;
  cv::Mat img;
  face.render(synth::visemeArticulation("#"), img);
  const auto box = detectFace(img);
  ASSERT_TRUE(box.has_value());
  // The cascade's box is about the brows to the upper lip of the 384x480 face.
  EXPECT_NEAR(box->x + box->width / 2.0, 192, 8);
  EXPECT_NEAR(box->width, 266, 20);
  // A test card: colour bars and a grey ramp.
  cv::Mat card(480, 640, CV_8UC3);
  const cv::Scalar bars[] = {{255, 255, 255}, {0, 255, 255}, {255, 255, 0}, {0, 255, 0},
                             {255, 0, 255},   {0, 0, 255},   {255, 0, 0}};
  for (int k = 0; k < 7; ++k) card(cv::Rect(k * 640 / 7, 0, 640 / 7 + 1, 320)).setTo(bars[k]);
  for (int x = 0; x < 640; ++x) card(cv::Rect(x, 320, 1, 160)).setTo(cv::Scalar::all(x * 255 / 639));
  EXPECT_FALSE(detectFace(card).has_value());
}

TEST(FaceLayout, CropIsEvenAndHoldsTheMouth) {
  const FaceLayout l = faceLayout(cv::Rect(54, 109, 266, 266), cv::Size(384, 480), 480);
  EXPECT_EQ(l.crop.height, 480);
  EXPECT_EQ(l.crop.width % 2, 0);
  EXPECT_TRUE((cv::Rect(cv::Point(), l.crop.size()) & l.mouth) == l.mouth);
  // The mouth (y = 327 in the 384x480 render) is inside the mouth box.
  const cv::Point2d m = l.toWorking({192, 327});
  EXPECT_TRUE(l.mouth.contains(cv::Point(int(m.x) - l.crop.x, int(m.y) - l.crop.y)));
  EXPECT_FALSE(l.stable.contains(cv::Point(int(m.x), int(m.y))));
}

// A known rigid motion and gain: ECC recovers it to a small fraction of a pixel.
TEST(HeadRegistration, RecoversAKnownPose) {
  synth::SyntheticFace face;
  cv::Mat ref_img, img;
  face.render(synth::visemeArticulation("#"), ref_img);
  face.render(synth::visemeArticulation("aa"), img);  // the mouth moves; the stable region does not
  const FaceLayout l = faceLayout(*detectFace(ref_img), ref_img.size(), 480);
  HeadRegistrar reg(l.working_image(ref_img), l);
  synth::CameraPose pose;
  pose.rotation_deg = 2.5, pose.tx = -8, pose.ty = 6, pose.gain = 0.9;
  pose.centre = {192, 288};
  synth::TakeSettings s;
  s.noise_sigma = 0;
  cv::Mat frame;
  synth::cameraFrame(img, pose, s, 0, frame);
  const HeadRegistration r = reg.estimate(l.working_image(frame));
  EXPECT_TRUE(r.converged);
  const cv::Matx23d est = toFramePixels(r.warp, l), tru = pose.matrix();
  double worst = 0;
  for (cv::Point2d p :
       {cv::Point2d(150, 300), cv::Point2d(240, 300), cv::Point2d(192, 400), cv::Point2d(192, 200)}) {
    const double ex = est(0, 0) * p.x + est(0, 1) * p.y + est(0, 2),
                 ey = est(1, 0) * p.x + est(1, 1) * p.y + est(1, 2);
    const double tx = tru(0, 0) * p.x + tru(0, 1) * p.y + tru(0, 2),
                 ty = tru(1, 0) * p.x + tru(1, 1) * p.y + tru(1, 2);
    worst = std::max(worst, std::hypot(ex - tx, ey - ty));
  }
  EXPECT_LT(worst, 0.1);
  for (int c = 0; c < 3; ++c) EXPECT_NEAR(r.gain[c], 1 / 0.9, 0.01);
  // The registered image matches the reference outside the mouth.
  const cv::Mat out = reg.registered(l.working_image(frame), r), expect = l.working_image(img)(l.crop);
  cv::Mat mask = cv::Mat::zeros(out.size(), CV_8U);
  mask((l.stable - l.crop.tl()) & cv::Rect(cv::Point(), out.size())).setTo(255);
  EXPECT_LT(cv::norm(out, expect, cv::NORM_L1, mask) / cv::countNonZero(mask) / 3, 2.0);
}

TEST(StillFace, MedianMaskAndBlend) {
  std::vector<cv::Mat> frames;
  for (int v : {30, 10, 200, 20, 25}) frames.push_back(cv::Mat(6, 8, CV_8UC3, cv::Scalar(v, v + 1, v + 2)));
  frames[2].at<cv::Vec3b>(1, 1) = cv::Vec3b(0, 0, 0);  // a blink in one frame is voted out
  const cv::Mat plate = medianImage(frames);
  EXPECT_EQ(plate.at<cv::Vec3b>(0, 0), cv::Vec3b(25, 26, 27));
  EXPECT_EQ(plate.at<cv::Vec3b>(1, 1), cv::Vec3b(20, 21, 22));  // median of 30, 10, 0, 20, 25: not the 0

  const cv::Mat mask = speechMask(cv::Size(100, 100), cv::Rect(40, 40, 20, 20), 8);
  EXPECT_NEAR(mask.at<float>(50, 50), 1.0, 1e-3);
  EXPECT_NEAR(mask.at<float>(40, 40), 1.0, 0.05);  // the region itself stays at (nearly) full weight
  EXPECT_EQ(mask.at<float>(5, 5), 0.0f);
  EXPECT_GT(mask.at<float>(50, 33), 0.0f);  // feathered outside
  EXPECT_LT(mask.at<float>(50, 33), 1.0f);

  const cv::Mat frame(100, 100, CV_8UC3, cv::Scalar(200, 100, 50)),
      still(100, 100, CV_8UC3, cv::Scalar(0, 0, 0));
  const cv::Mat out = onPlate(frame, still, mask);
  EXPECT_EQ(out.at<cv::Vec3b>(50, 50), cv::Vec3b(200, 100, 50));
  EXPECT_EQ(out.at<cv::Vec3b>(5, 5), cv::Vec3b(0, 0, 0));
}
