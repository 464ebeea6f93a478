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

#include <opencv2/core/utility.hpp>

#include "common/data_dir.h"
#include "face/behaviour.h"
#include "morph/expression_compositor.h"
#include "morph/head_composite.h"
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
      int moved = 0, eyes = 0, frames = 0, blinks = 0, glances = 0, stacked = 0;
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
        ++frames;
      }
      // The run covered what the caches reuse: the head moved on every frame, the eyes on many.
      EXPECT_EQ(moved, frames);
      EXPECT_GT(eyes, 30);
      EXPECT_GT(blinks, 0);
      EXPECT_GT(glances, 0);
      EXPECT_GT(stacked, 0);  // a layer over another: the kept pair
      std::printf("seed %u: %d frames, eyes moved on %d (blink %d, glance %d, stacked %d)\n", seed, frames,
                  eyes, blinks, glances, stacked);
    }
  }
}
