// SPDX-License-Identifier: LGPL-2.1-or-later
// The expression compositor's fast path (lib/morph/expression_compositor.h,
// head_composite.h) is its plain path, byte for byte: the vectorised head
// rows against the plain rows on random images, and the compositor with its
// caches over runs of frames as vismorph makes them against the same
// compositor made plain (setPlain) on the same frames.
#include <gtest/gtest.h>

#include <cstdio>
#include <cstring>
#include <random>
#include <vector>

#include <opencv2/core/utility.hpp>

#include "common/data_dir.h"
#include "face/behaviour.h"
#include "morph/expression_compositor.h"
#include "morph/head_composite.h"
#include "morph/head_warp.h"
#include "morph/mask_blend.h"
#include "morph/morpher.h"

using namespace miketalk;

namespace {

std::shared_ptr<const FaceModel> model() {
  static const auto m = FaceModel::load(defaultModelDir());
  return m;
}

bool sameBytes(const cv::Mat& a, const cv::Mat& b) {
  if (a.size() != b.size() || a.type() != b.type()) return false;
  for (int y = 0; y < a.rows; ++y)
    if (std::memcmp(a.ptr(y), b.ptr(y), size_t(a.cols) * a.elemSize()) != 0) return false;
  return true;
}

// Random images whose pixels hit the formulas' every case: mask 0, 255 and
// partial; frame equal to, near (within the 24-level ramp) and far from the
// background; channels at 0 and 255.
void randomHeadInputs(std::mt19937& rng, cv::Size size, cv::Mat& frame, cv::Mat& mask, cv::Mat& background) {
  frame.create(size, CV_8UC3);
  mask.create(size, CV_8U);
  background.create(size, CV_8UC3);
  std::uniform_int_distribution<int> byte(0, 255), kind(0, 5), small(-30, 30);
  for (int y = 0; y < size.height; ++y) {
    uint8_t* f = frame.ptr<uint8_t>(y);
    uint8_t* m = mask.ptr<uint8_t>(y);
    uint8_t* b = background.ptr<uint8_t>(y);
    for (int x = 0; x < size.width; ++x) {
      const int k = kind(rng);
      m[x] = uint8_t(k == 0 ? 0 : k == 1 ? 255 : byte(rng));
      for (int c = 0; c < 3; ++c) {
        const int bg = kind(rng) == 0 ? 255 * (byte(rng) & 1) : byte(rng);
        b[3 * x + c] = uint8_t(bg);
        const int g = kind(rng);
        f[3 * x + c] = uint8_t(g <= 1 ? bg : g <= 3 ? std::clamp(bg + small(rng), 0, 255) : byte(rng));
      }
    }
  }
}

}  // namespace

TEST(HeadComposite, VectorisedRowsAreThePlainRows) {
  std::mt19937 rng(11);
  // Widths below, at and beyond a vector's lanes, so the scalar tails run too.
  for (const cv::Size size : {cv::Size(1, 3), cv::Size(15, 5), cv::Size(16, 4), cv::Size(33, 40),
                              cv::Size(64, 70), cv::Size(301, 97)}) {
    for (bool parallel : {false, true}) {
      SCOPED_TRACE(std::to_string(size.width) + "x" + std::to_string(size.height) +
                   (parallel ? " parallel" : " serial"));
      cv::Mat frame, mask, background;
      randomHeadInputs(rng, size, frame, mask, background);
      cv::Mat head, behind, head_plain, behind_plain;
      morph::premultiplyHead(frame, mask, background, head, behind, parallel);
      morph::premultiplyHeadPlain(frame, mask, background, head_plain, behind_plain);
      EXPECT_TRUE(sameBytes(head, head_plain));
      EXPECT_TRUE(sameBytes(behind, behind_plain));
      // Composite random warped heads (any 4-channel bytes) over a random background.
      cv::Mat warped(size, CV_8UC4), warped_behind(size, CV_8UC3);
      cv::randu(warped, 0, 256);
      cv::randu(warped_behind, 0, 256);
      // Half of the pixels as a warp gives them: the colour, its matte and what is behind it.
      head(cv::Rect(0, 0, size.width, size.height / 2))
          .copyTo(warped(cv::Rect(0, 0, size.width, size.height / 2)));
      behind(cv::Rect(0, 0, size.width, size.height / 2))
          .copyTo(warped_behind(cv::Rect(0, 0, size.width, size.height / 2)));
      cv::Mat over = background.clone(), over_plain = background.clone();
      morph::compositeHeadOver(warped, warped_behind, over, parallel);
      morph::compositeHeadOverPlain(warped, warped_behind, over_plain);
      EXPECT_TRUE(sameBytes(over, over_plain));
    }
  }
}

TEST(HeadComposite, RampAndRoundingAtEveryValue) {
  // Every difference from the background 0..255 at every mask value, over backgrounds 0, 1, 128 and 255.
  cv::Mat frame(256, 256, CV_8UC3), mask(256, 256, CV_8U), background(256, 256, CV_8UC3);
  for (int bg : {0, 1, 128, 255}) {
    for (int y = 0; y < 256; ++y)
      for (int x = 0; x < 256; ++x) {
        mask.at<uint8_t>(y, x) = uint8_t(y);
        background.at<cv::Vec3b>(y, x) = cv::Vec3b(uint8_t(bg), uint8_t(255 - bg), uint8_t(bg / 2));
        const int d = x;
        frame.at<cv::Vec3b>(y, x) =
            cv::Vec3b(uint8_t(bg >= 128 ? bg - d * bg / 255 : bg + d * (255 - bg) / 255), uint8_t(255 - bg),
                      uint8_t(bg / 2));
      }
    cv::Mat head, behind, head_plain, behind_plain;
    morph::premultiplyHead(frame, mask, background, head, behind, false);
    morph::premultiplyHeadPlain(frame, mask, background, head_plain, behind_plain);
    EXPECT_TRUE(sameBytes(head, head_plain)) << "background " << bg;
    EXPECT_TRUE(sameBytes(behind, behind_plain)) << "background " << bg;
    // Every matte over every output value: composite rows whose matte is the row and output the column.
    cv::Mat warped(256, 256, CV_8UC4), warped_behind(256, 256, CV_8UC3), over(256, 256, CV_8UC3);
    for (int y = 0; y < 256; ++y)
      for (int x = 0; x < 256; ++x) {
        warped.at<cv::Vec4b>(y, x) = cv::Vec4b(uint8_t(x), uint8_t(255 - x), uint8_t(bg), uint8_t(y));
        warped_behind.at<cv::Vec3b>(y, x) = cv::Vec3b(uint8_t(bg), uint8_t(x / 2), uint8_t(255 - y));
        over.at<cv::Vec3b>(y, x) = cv::Vec3b(uint8_t(x), uint8_t(y), uint8_t(bg));
      }
    cv::Mat over_plain = over.clone();
    morph::compositeHeadOver(warped, warped_behind, over, false);
    morph::compositeHeadOverPlain(warped, warped_behind, over_plain);
    EXPECT_TRUE(sameBytes(over, over_plain)) << "background " << bg;
  }
}

// The vectorised class counts continue a row's counts as the plain ones do,
// from 0 or from the count so far (a row whose rest changed).
TEST(HeadWarp, VectorisedClassCountsAreThePlainCounts) {
  std::mt19937 rng(3);
  for (const int n : {1, 15, 16, 17, 64, 301}) {
    cv::Mat frame, mask, background, head, behind;
    randomHeadInputs(rng, cv::Size(n, 8), frame, mask, background);
    morph::premultiplyHeadPlain(frame, mask, background, head, behind);
    for (int y = 0; y < 8; ++y) {
      std::vector<int32_t> c(size_t(n) + 1), s(size_t(n) + 1), cp(size_t(n) + 1), sp(size_t(n) + 1);
      c[0] = cp[0] = y == 0 ? 0 : 1000 * y;
      s[0] = sp[0] = y == 0 ? 0 : 7 * y;
      morph::headClassRow(head.ptr<uint8_t>(y), background.ptr<uint8_t>(y), n, c.data(), s.data());
      morph::headClassRowPlain(head.ptr<uint8_t>(y), background.ptr<uint8_t>(y), n, cp.data(), sp.data());
      EXPECT_EQ(c, cp) << "width " << n << " row " << y;
      EXPECT_EQ(s, sp) << "width " << n << " row " << y;
      // The plain counts are what they say: pixels not clear (matte > 0 or
      // colour != background) and not solid (matte < 255).
      int not_clear = 0, not_solid = 0;
      for (int x = 0; x < n; ++x) {
        const uint8_t* h = head.ptr<uint8_t>(y) + 4 * x;
        const uint8_t* b = background.ptr<uint8_t>(y) + 3 * x;
        not_clear += !(h[3] == 0 && h[0] == b[0] && h[1] == b[1] && h[2] == b[2]);
        not_solid += h[3] != 255;
      }
      EXPECT_EQ(cp[size_t(n)] - cp[0], not_clear);
      EXPECT_EQ(sp[size_t(n)] - sp[0], not_solid);
    }
  }
}

// The vectorised mask blend at every mask value over every pair of values
// that matter (0, 1, 127, 128, 254, 255 and random), and over random images
// of widths below, at and beyond a vector's lanes.
TEST(MaskBlend, VectorisedIsThePlainBlend) {
  cv::Mat a(256, 256 * 6, CV_8UC3), b(256, 256 * 6, CV_8UC3), mask(256, 256 * 6, CV_8U);
  const int values[6] = {0, 1, 127, 128, 254, 255};
  for (int y = 0; y < 256; ++y)
    for (int x = 0; x < 256 * 6; ++x) {
      mask.at<uint8_t>(y, x) = uint8_t(x % 256);
      a.at<cv::Vec3b>(y, x) = cv::Vec3b(uint8_t(y), uint8_t(values[x / 256]), uint8_t(255 - y));
      b.at<cv::Vec3b>(y, x) = cv::Vec3b(uint8_t(values[x / 256]), uint8_t(y), uint8_t(y / 2));
    }
  cv::Mat fast = b.clone(), plain = b.clone();
  morph::blendThroughMask(a, mask, fast);
  morph::blendThroughMaskPlain(a, mask, plain);
  EXPECT_TRUE(sameBytes(fast, plain));
  // The formula itself at a few points: m = 0 keeps b, m = 255 gives a.
  EXPECT_EQ(plain.at<cv::Vec3b>(10, 0), b.at<cv::Vec3b>(10, 0));
  EXPECT_EQ(plain.at<cv::Vec3b>(10, 255), a.at<cv::Vec3b>(10, 255));
  EXPECT_EQ(plain.at<cv::Vec3b>(200, 128)[0], uint8_t((200 * 128 + 0 * 127 + 127) / 255));
  std::mt19937 rng(8);
  for (const int n : {1, 15, 16, 33, 97}) {
    cv::Mat ra(7, n, CV_8UC3), rb(7, n, CV_8UC3), rm(7, n, CV_8U);
    cv::randu(ra, 0, 256);
    cv::randu(rb, 0, 256);
    cv::randu(rm, 0, 256);
    rm(cv::Rect(0, 0, n, 3)).setTo(0);  // rows outside the mask: the skipped vectors
    cv::Mat f = rb.clone(), p = rb.clone();
    morph::blendThroughMask(ra, rm, f);
    morph::blendThroughMaskPlain(ra, rm, p);
    EXPECT_TRUE(sameBytes(f, p)) << "width " << n;
  }
}

// Frames as vismorph makes them: the mouth moves through transitions and
// holds, the face follows FaceBehaviour's plan at 30 fps (blinks, glances,
// brows on "accents", the sway and nods); the compositor that keeps its
// caches from frame to frame gives the plain compositor's bytes on every
// frame, in place or not, on one thread or split over several.
TEST(ExpressionCompositorFastPath, SameBytesAsThePlainPathOverARunOfFrames) {
  const auto m = model();
  for (uint32_t seed : {0u, 5u}) {
    for (bool parallel : {false, true}) {
      SCOPED_TRACE("seed " + std::to_string(seed) + (parallel ? " parallel" : " serial"));
      Morpher morpher(m);
      ExpressionCompositor fast(m), plain(m);
      fast.setParallel(parallel);
      plain.setParallel(parallel);
      plain.setPlain(true);
      face::BehaviourSettings settings;
      settings.seed = seed;
      settings.image_height = m->size().height;
      face::FaceBehaviour behaviour(settings, 0);
      // Accented words every 1.2 s, so brow raises and nods come too.
      face::SpeechCues cues;
      cues.start_ns = 0;
      cues.end_ns = 10000000000LL;
      cues.sentence_end_ns = cues.end_ns;
      for (int w = 0; w < 8; ++w) {
        face::AccentCue word;
        word.word_start_ns = 300000000LL + w * 1200000000LL;
        word.word_end_ns = word.word_start_ns + 400000000LL;
        word.syllable_ns = word.word_start_ns;
        cues.accents.push_back(word);
        cues.pauses_ns.push_back(word.word_end_ns + 200000000LL);
      }
      behaviour.addSpeech(cues);
      const std::vector<std::string> phrase = {"#", "p", "aa", "aa", "i", "oo", "f", "e", "e", "#", "#"};
      cv::Mat mouth, out_fast, out_plain, in_place;
      int moved = 0, eyes = 0, frames = 0, blinks = 0, glances = 0, stacked = 0, held = 0;
      face::FaceState before;
      // 150 frames, the face sampled every 1/15 s: 10 s of its plan, several blinks and glances.
      for (int n = 0; n < 150; ++n) {
        const size_t t = size_t(n / 5) % (phrase.size() - 1);
        morpher.render(m->visemeIndex(phrase[t]), m->visemeIndex(phrase[t + 1]), (n % 5) / 5.0, mouth);
        const face::FaceState s = behaviour.stateAt(int64_t(n) * 1000000000 / 15);
        fast.compose(mouth, s, out_fast);
        plain.compose(mouth, s, out_plain);
        ASSERT_TRUE(sameBytes(out_fast, out_plain)) << "frame " << n;
        // In place, every third frame (the way vismorph calls it), on the same fast compositor.
        if (n % 3 == 0) {
          mouth.copyTo(in_place);
          fast.compose(in_place, s, in_place);
          ASSERT_TRUE(sameBytes(in_place, out_plain)) << "frame " << n << " in place";
        }
        moved += s.head_angle_deg != 0 || s.head_dy_px != 0;
        eyes += s.blink > 0 || s.brow > 0 || s.gaze != 0;
        blinks += s.blink > 0;
        glances += s.gaze != 0;
        stacked += (s.blink > 0 || s.brow > 0) && s.gaze != 0;
        // A layer held at the amount of the frame before: its kept result.
        held += (s.brow > 0 && s.brow == before.brow) || (s.gaze != 0 && s.gaze == before.gaze) ||
                (s.blink > 0 && s.blink == before.blink);
        before = s;
        ++frames;
      }
      // The run covered what the caches reuse: the head moved on every frame, the eyes on many.
      EXPECT_EQ(moved, frames);
      EXPECT_GT(eyes, 30);
      EXPECT_GT(blinks, 0);
      EXPECT_GT(glances, 0);
      EXPECT_GT(stacked, 0);  // a layer over another: the kept pair
      EXPECT_GT(held, 0);     // a layer held: the kept result
      std::printf("seed %u: %d frames, eyes moved on %d (blink %d, glance %d, stacked %d, held %d)\n", seed,
                  frames, eyes, blinks, glances, stacked, held);
    }
  }
}
