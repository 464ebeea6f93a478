// SPDX-License-Identifier: LGPL-2.1-or-later
// One frame grid for the whole stream: a plan placed at start_ns owns the grid
// frames in its output, stamped as gst_util_uint64_scale stamps them, and
// consecutive utterances share no frame and miss none.
#include <gtest/gtest.h>

#include <random>

#include "plan_test_util.h"
#include "timeline/frame_grid.h"

using namespace plan_test;
using miketalk::FramePlan;

TEST(FrameGrid, StampsAndOwnership) {
  EXPECT_EQ(miketalk::gridFrameNs(1, 30, 1), 33333333);
  EXPECT_EQ(miketalk::gridFrameNs(3, 30000, 1001), 100100000);
  EXPECT_EQ(miketalk::gridFrameAtOrAfter(0, 30, 1), 0);
  EXPECT_EQ(miketalk::gridFrameAtOrAfter(1, 30, 1), 1);
  EXPECT_EQ(miketalk::gridFrameAtOrAfter(33333333, 30, 1), 1);  // 1/30 s is after 33333333 ns
  EXPECT_EQ(miketalk::gridFrameAtOrAfter(33333334, 30, 1), 2);
  EXPECT_EQ(miketalk::gridFrameAtOrAfter(100000000, 30, 1), 3);
}

// 1000 Hz, 10 fps (a frame every 100 ms): an utterance of 250 ms placed at
// 1.03 s owns grid frames 11 and 12 (1.1 and 1.2 s), 70 and 170 ms into it;
// each lasts 100 ms, the last past the utterance's end (1.3 s is the next
// run's).
TEST(FrameGrid, PlanPlacedOnTheGrid) {
  auto s = settings(10, 1, 0.0);
  s.start_ns = 1030000000;
  const FramePlan plan = planFrames(timeline({{"sil", 100}, {"A", 50}, {"sil", 100}}), toyMap(), nullptr, s);
  EXPECT_EQ(plan.first_grid_frame, 11);
  ASSERT_EQ(plan.frames.size(), 2u);
  EXPECT_EQ(plan.frameTimeNs(0), 70000000);
  EXPECT_EQ(plan.frameTimeNs(1), 170000000);
  EXPECT_EQ(plan.frameDurationNs(1), 100000000);
  EXPECT_EQ(plan.frameSample(0), 70);
  // Targets at 50 (sil), 125 (A), 200 (sil): frame 1 at 170 ms is in the
  // transition A -> sil, 45 of its 75 samples in.
  EXPECT_EQ(plan.frames[1].from_viseme, kA);
  EXPECT_DOUBLE_EQ(plan.frames[1].alpha, 45.0 / 75.0);
}

TEST(FrameGrid, ConsecutiveUtterancesTileTheGrid) {
  std::mt19937 rng(915);
  const auto map = toyMap();
  for (int iteration = 0; iteration < 500; ++iteration) {
    SCOPED_TRACE("iteration " + std::to_string(iteration));
    int64_t start_ns = 0;
    int64_t next_frame = 0;
    const int fps[][2] = {{30, 1}, {25, 1}, {30000, 1001}, {60, 1}};
    const auto& f = fps[iteration % 4];
    for (int u = 0; u < 4; ++u) {
      Case c = randomCase(rng);
      c.settings.fps_n = f[0];
      c.settings.fps_d = f[1];
      c.settings.start_ns = start_ns;
      const FramePlan plan = planFrames(
          c.utterance, map, [c](int i, int j) { return c.displacement[i][j]; }, c.settings);
      ASSERT_EQ(plan.first_grid_frame, next_frame) << "utterance " << u;
      for (size_t k = 0; k < plan.frames.size(); ++k) {
        const int64_t n = plan.first_grid_frame + static_cast<int64_t>(k);
        ASSERT_EQ(start_ns + plan.frameTimeNs(static_cast<int64_t>(k)), miketalk::gridFrameNs(n, f[0], f[1]));
        ASSERT_EQ(plan.frameTimeNs(static_cast<int64_t>(k)) + plan.frameDurationNs(static_cast<int64_t>(k)),
                  miketalk::gridFrameNs(n + 1, f[0], f[1]) - start_ns);
        ASSERT_LT(plan.frameTimeNs(static_cast<int64_t>(k)), plan.outputDurationNs());
      }
      next_frame = plan.first_grid_frame + static_cast<int64_t>(plan.frames.size());
      start_ns += plan.outputDurationNs();
      ASSERT_EQ(next_frame, miketalk::gridFrameAtOrAfter(start_ns, f[0], f[1]));
    }
  }
}

TEST(FrameGrid, NegativeStartIsRejected) {
  auto s = settings(30, 1, 0.0);
  s.start_ns = -1;
  EXPECT_EQ(
      errorOf([&] {
        planFrames(timeline({{"sil", 100}}), toyMap(), nullptr, s);
      }),
      "frame plan settings: the utterance's start on the frame grid is -1 ns; it must be >= 0 (the grid "
      "starts at the segment start)");
}
