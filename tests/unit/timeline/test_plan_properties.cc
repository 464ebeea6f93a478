// SPDX-License-Identifier: LGPL-2.1-or-later
// Invariants of the frame plan over many generated utterances (fixed seed):
// contiguity, exact counts, the motion bound that defines oversampling, and
// the closed-lip frames.
#include <gtest/gtest.h>

#include <random>

#include "plan_test_util.h"

using namespace plan_test;
using miketalk::FramePlan;

namespace {

// Largest move of any pixel between two frames, along the path of
// transitions the plan runs through (the triangle inequality makes this an
// upper bound of the true move).
double pathMotion(const FramePlan& plan, const miketalk::PlannedFrame& a, const miketalk::PlannedFrame& b) {
  auto disp = [&](int i) { return plan.segments[static_cast<size_t>(i)].max_displacement; };
  if (a.segment == b.segment) return disp(a.segment) * (b.alpha - a.alpha);
  double motion = disp(a.segment) * (1.0 - a.alpha) + disp(b.segment) * b.alpha;
  for (int i = a.segment + 1; i < b.segment; ++i) motion += disp(i);
  return motion;
}

class PlanProperties : public ::testing::Test {
 protected:
  void SetUp() override { rng_.seed(20261214); }
  std::mt19937 rng_;
};

}  // namespace

TEST_F(PlanProperties, SegmentsAndFramesAddUp) {
  const auto map = toyMap();
  for (int iteration = 0; iteration < 3000; ++iteration) {
    const Case c = randomCase(rng_);
    const auto plan = planFrames(
        c.utterance, map, [&](int i, int j) { return c.displacement[i][j]; }, c.settings);
    SCOPED_TRACE("iteration " + std::to_string(iteration));
    int64_t in = 0, out = 0;
    for (const auto& s : plan.segments) {
      ASSERT_EQ(s.in_start, in);
      ASSERT_EQ(s.out_start, out);
      ASSERT_GT(s.in_samples, 0);
      ASSERT_GE(s.out_samples, s.in_samples);
      ASSERT_EQ(s.oversampled, s.out_samples > s.in_samples);
      if (c.settings.max_displacement == 0.0) {
        ASSERT_EQ(s.out_samples, s.in_samples);
      }
      in += s.in_samples;
      out += s.out_samples;
    }
    ASSERT_EQ(in, c.utterance.samples);
    ASSERT_EQ(out, plan.output_samples);

    // Frame count: every frame starts before the end (the output's duration
    // in whole ns, where the stream's next run starts), the next would not.
    const int64_t step_num = static_cast<int64_t>(plan.sample_rate) * plan.fps_d;
    const int64_t frames = static_cast<int64_t>(plan.frames.size());
    const __int128 end = static_cast<__int128>(plan.outputDurationNs()) * plan.fps_n;
    ASSERT_LT(static_cast<__int128>(frames - 1) * plan.fps_d * 1000000000, end);
    ASSERT_GE(static_cast<__int128>(frames) * plan.fps_d * 1000000000, end);
    int64_t counted = 0;
    for (const auto& s : plan.segments) counted += s.frame_count;
    ASSERT_EQ(counted, frames);
    for (int64_t k = 0; k < frames; ++k) {
      const auto& f = plan.frames[static_cast<size_t>(k)];
      const auto& s = plan.segments[static_cast<size_t>(f.segment)];
      ASSERT_GE(k, s.first_frame);
      ASSERT_LT(k, s.first_frame + s.frame_count);
      ASSERT_GE(f.alpha, 0.0);
      ASSERT_LE(f.alpha, 1.0);
      if (!f.closed_lip && s.from_viseme != s.to_viseme) {
        // eq. 10 recomputed here in long double from the exact positions.
        const long double t = static_cast<long double>(k) * step_num / plan.fps_n;
        const long double expected = (t - s.out_start) / s.out_samples;
        ASSERT_NEAR(f.alpha, static_cast<double>(expected), 1e-12);
      }
    }
  }
}

TEST_F(PlanProperties, NoFrameMovesMoreThanMaxDisplacement) {
  const auto map = toyMap();
  int oversampled = 0;
  for (int iteration = 0; iteration < 3000; ++iteration) {
    Case c = randomCase(rng_);
    if (c.settings.max_displacement == 0.0) c.settings.max_displacement = 2.5;
    const auto plan = planFrames(
        c.utterance, map, [&](int i, int j) { return c.displacement[i][j]; }, c.settings);
    SCOPED_TRACE("iteration " + std::to_string(iteration));
    const double frame_samples = static_cast<double>(plan.sample_rate) * plan.fps_d / plan.fps_n;
    for (const auto& s : plan.segments) {
      // The definition: the alpha step of one frame, frame_samples / out,
      // times the transition's displacement stays under the limit.
      ASSERT_LE(s.max_displacement * frame_samples / static_cast<double>(s.out_samples),
                c.settings.max_displacement * (1 + 1e-12));
      oversampled += s.oversampled ? 1 : 0;
    }
    // And so does the move between any two consecutive frames, across
    // segment joins too; a closed-lip snap adds less than one sample's worth.
    const double limit = c.settings.max_displacement * (1.0 + 1.0 / frame_samples) + 1e-9;
    for (size_t k = 1; k < plan.frames.size(); ++k) {
      ASSERT_LE(pathMotion(plan, plan.frames[k - 1], plan.frames[k]), limit)
          << "frames " << k - 1 << ", " << k;
    }
  }
  EXPECT_GT(oversampled, 1000);  // the generator does exercise the rule
}

TEST_F(PlanProperties, EveryClosureIsShownByAFrame) {
  const auto map = toyMap();
  int snapped = 0, aligned = 0;
  for (int iteration = 0; iteration < 3000; ++iteration) {
    const Case c = randomCase(rng_);
    const auto plan = planFrames(
        c.utterance, map, [&](int i, int j) { return c.displacement[i][j]; }, c.settings);
    SCOPED_TRACE("iteration " + std::to_string(iteration));
    const double frame_samples = static_cast<double>(plan.sample_rate) * plan.fps_d / plan.fps_n;
    const auto& targets = plan.targets;
    for (size_t j = 0; j < targets.size(); ++j) {
      if (targets[j].viseme != kP) continue;
      const int64_t k = targets[j].frame;
      ASSERT_GE(k, 0) << "target " << j;
      ASSERT_TRUE(plan.frames[static_cast<size_t>(k)].renders(kP)) << "target " << j;
      // A closure of one target between other visemes is a single instant:
      // its frame is the nearest one (at most half a frame away), or, where
      // the audio may change, within one sample of it.
      const bool alone =
          j > 0 && j + 1 < targets.size() && targets[j - 1].viseme != kP && targets[j + 1].viseme != kP;
      if (!alone) continue;
      const double frame_start = static_cast<double>(k) * frame_samples;
      const double distance = std::abs(frame_start - static_cast<double>(targets[j].out_sample));
      if (c.settings.max_displacement > 0.0) {
        ASSERT_LT(distance, 1.0 + 1e-9) << "target " << j;
      } else if (k + 1 < static_cast<int64_t>(plan.frames.size()) ||
                 frame_start >= static_cast<double>(targets[j].out_sample)) {
        // (Near the end the frame after may not exist: then the last frame
        // shows the closure, however far.)
        ASSERT_LE(distance, frame_samples / 2 + 1e-9) << "target " << j;
      }
    }
    for (const auto& f : plan.frames) snapped += f.closed_lip ? 1 : 0;
    for (const auto& s : plan.segments) aligned += s.closure_samples > 0 ? 1 : 0;
  }
  EXPECT_GT(snapped, 500);
  EXPECT_GT(aligned, 500);
}
