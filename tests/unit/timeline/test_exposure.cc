// SPDX-License-Identifier: LGPL-2.1-or-later
// The shutter's sub-frame samples: equal time steps over the exposure, no more
// than spacing_px apart along the mouth's path, a sharp frame where nothing
// moves that far, closures always sharp; and the motion no exposure covers.
#include <gtest/gtest.h>

#include <random>

#include "plan_test_util.h"
#include "timeline/exposure.h"

using namespace plan_test;
using miketalk::ExposureSettings;
using miketalk::FramePlan;

namespace {

// 1000 Hz, 10 fps: targets sil 50, A 250, sil 450 (a transition of 200
// samples, 20 px each way), linear schedule: 0.1 px a sample.
FramePlan straightPlan() {
  return planFrames(timeline({{"sil", 100}, {"A", 300}, {"sil", 100}}), toyMap(), constantDisplacement(20.0),
                    settings(10, 1, 0.0));
}

}  // namespace

TEST(Exposure, SamplesOfAMovingFrame) {
  const FramePlan plan = straightPlan();
  ExposureSettings s;
  s.shutter = 0.5;  // 50 samples around frame 1 (100): [75, 125), 0.1 px a sample -> 5 px, 5 samples
  const auto samples = miketalk::exposureSamples(plan, 1, s);
  ASSERT_EQ(samples.size(), 5u);
  for (size_t i = 0; i < 5; ++i) {
    EXPECT_EQ(samples[i].from_viseme, kSil);
    EXPECT_EQ(samples[i].to_viseme, kA);
    EXPECT_DOUBLE_EQ(samples[i].alpha, (80.0 + 10.0 * static_cast<double>(i) - 50.0) / 200.0);
  }
  const auto e = miketalk::exposureOf(plan, 1, 0.5);
  EXPECT_DOUBLE_EQ(e.begin, 75.0);
  EXPECT_DOUBLE_EQ(e.end, 125.0);
  // 2.5 px spacing: 2 samples; shutter 0: the frame itself.
  s.spacing_px = 2.5;
  EXPECT_EQ(miketalk::exposureSamples(plan, 1, s).size(), 2u);
  s.shutter = 0.0;
  const auto sharp = miketalk::exposureSamples(plan, 1, s);
  ASSERT_EQ(sharp.size(), 1u);
  EXPECT_DOUBLE_EQ(sharp[0].alpha, plan.frames[1].alpha);
}

TEST(Exposure, StillFramesAndClosuresStaySharp) {
  const FramePlan plan = straightPlan();
  ExposureSettings s;
  s.shutter = 1.0;
  EXPECT_EQ(miketalk::exposureSamples(plan, 0, s).size(), 1u);  // 0 .. 50: a hold, still
  // A closure m between two A: its frame shows 'p' exactly, without blur.
  const FramePlan closure =
      planFrames(timeline({{"sil", 50}, {"A", 100}, {"m", 100}, {"A", 100}, {"sil", 50}}), toyMap(),
                 constantDisplacement(30.0), settings(10, 1, 0.0));
  for (const auto& t : closure.targets) {
    if (t.viseme != kP) continue;
    const auto samples = miketalk::exposureSamples(closure, t.frame, s);
    ASSERT_EQ(samples.size(), 1u);
    EXPECT_TRUE(samples[0].renders(kP));
  }
}

TEST(Exposure, UncoveredMotion) {
  const FramePlan plan = straightPlan();
  // Frames 1 and 2 (100, 200) with shutter 0.5: exposures end at 125 and
  // start at 175: 50 samples of 0.1 px uncovered; shutter 0: a frame's 10 px.
  EXPECT_NEAR(miketalk::uncoveredMotion(plan, 1, 0.5), 5.0, 1e-12);
  EXPECT_NEAR(miketalk::uncoveredMotion(plan, 1, 0.0), 10.0, 1e-12);
  EXPECT_EQ(miketalk::uncoveredMotion(plan, 1, 1.0), 0.0);
  EXPECT_EQ(miketalk::uncoveredMotion(plan, static_cast<int64_t>(plan.frames.size()) - 1, 0.5), 0.0);
}

TEST(Exposure, SpacingHoldsOverGeneratedUtterances) {
  std::mt19937 rng(1215);
  const auto map = toyMap();
  int blurred = 0;
  for (int iteration = 0; iteration < 500; ++iteration) {
    Case c = randomCase(rng);
    c.settings.schedule =
        iteration % 2 ? miketalk::AlphaSchedule::kMonotoneCubic : miketalk::AlphaSchedule::kLinear;
    const FramePlan plan = planFrames(
        c.utterance, map, [c](int i, int j) { return c.displacement[i][j]; }, c.settings);
    ExposureSettings s;
    s.shutter = 0.5;
    s.max_samples = 1000;
    SCOPED_TRACE("iteration " + std::to_string(iteration));
    for (int64_t k = 0; k < static_cast<int64_t>(plan.frames.size()); ++k) {
      const auto samples = miketalk::exposureSamples(plan, k, s);
      if (samples.size() < 2) continue;
      ++blurred;
      // (At the cap, a generated 40 px in one sample, the spacing is not met.)
      if (samples.size() == static_cast<size_t>(s.max_samples)) continue;
      const auto e = miketalk::exposureOf(plan, k, s.shutter);
      const double step = (e.end - e.begin) / static_cast<double>(samples.size());
      // Consecutive samples at most 1 px apart along the path (and the
      // half steps at the ends too).
      double prev = plan.pathAt(e.begin);
      for (size_t i = 0; i < samples.size(); ++i) {
        const double at = plan.pathAt(e.begin + (static_cast<double>(i) + 0.5) * step);
        if (i > 0) {
          ASSERT_LE(at - prev, 1.0 + 1e-9) << "frame " << k << " of " << samples.size() << " samples";
        }
        prev = at;
      }
    }
  }
  EXPECT_GT(blurred, 1000);
}

TEST(Exposure, BadSettingsAreRejected) {
  ExposureSettings s;
  s.shutter = 1.5;
  EXPECT_EQ(
      errorOf([&] { miketalk::checkExposureSettings(s); }),
      "exposure settings: shutter 1.500000 is not a fraction of the frame period in [0, 1] (0: sharp frames, "
      "0.5: film's 180 degrees)");
}
