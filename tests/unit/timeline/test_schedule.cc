// SPDX-License-Identifier: LGPL-2.1-or-later
// The monotone cubic alpha schedule over generated utterances (fixed seed):
// targets hit to the sample, pixel speed continuous at every target where the
// mouth keeps moving, at rest next to holds, alpha monotone in [0, 1], and
// every closure still shown by a frame that renders the closed-lip viseme.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "plan_test_util.h"
#include "timeline/alpha_schedule.h"

using namespace plan_test;
using miketalk::AlphaSchedule;
using miketalk::FramePlan;

namespace {

class Schedule : public ::testing::Test {
 protected:
  void SetUp() override { rng_.seed(20261215); }
  FramePlan randomPlan(int iteration) {
    Case c = randomCase(rng_);
    c.settings.schedule = AlphaSchedule::kMonotoneCubic;
    if (iteration % 3 == 0) c.settings.start_ns = static_cast<int64_t>(rng_() % 1000000000);
    return planFrames(
        c.utterance, map_, [c](int i, int j) { return c.displacement[i][j]; }, c.settings);
  }
  std::mt19937 rng_;
  miketalk::PhoneMap map_ = toyMap();
};

// px per output sample at the start and end of segment i.
double speedIn(const FramePlan& p, size_t i, double s) {
  const auto& seg = p.segments[i];
  if (seg.from_viseme == seg.to_viseme) return 0.0;
  return seg.max_displacement / static_cast<double>(seg.out_samples) * seg.slopeAt(s);
}

}  // namespace

TEST(HermiteAlpha, EndsAndLinearCaseAreExact) {
  for (double m0 : {0.0, 0.5, 1.0, 2.0, 3.0}) {
    for (double m1 : {0.0, 1.0, 3.0}) {
      EXPECT_EQ(miketalk::hermiteAlpha(0.0, m0, m1), 0.0);
      EXPECT_EQ(miketalk::hermiteAlpha(1.0, m0, m1), 1.0);
      EXPECT_NEAR(miketalk::hermiteSlope(0.0, m0, m1), m0, 1e-15);
      EXPECT_NEAR(miketalk::hermiteSlope(1.0, m0, m1), m1, 1e-15);
    }
  }
  for (double s : {0.0, 0.1, 0.37, 0.5, 0.999}) EXPECT_EQ(miketalk::hermiteAlpha(s, 1.0, 1.0), s);
}

// Three transitions of 10, 20, 10 px over 100, 100, 200 samples between
// holds: the PCHIP tangents at the joins are weighted harmonic means of the
// secants, 0 at the holds.
TEST(MonotoneCubic, TangentsOfAKnownPath) {
  std::vector<miketalk::PlanSegment> segs(5);
  const int64_t lengths[] = {50, 100, 100, 200, 50};
  const double px[] = {0, 10, 20, 10, 0};
  int64_t at = 0;
  for (size_t i = 0; i < 5; ++i) {
    segs[i].from_viseme = static_cast<int>(i);
    segs[i].to_viseme = i == 0 || i == 4 ? static_cast<int>(i) : static_cast<int>(i + 1);
    segs[i].out_start = at;
    segs[i].out_samples = lengths[i];
    segs[i].max_displacement = px[i];
    at += lengths[i];
  }
  miketalk::applySchedule(AlphaSchedule::kMonotoneCubic, true, segs);
  EXPECT_EQ(segs[0].slope_start, 0.0);
  EXPECT_EQ(segs[1].slope_start, 0.0);  // leaves the hold at rest
  // Join 1|2: secants 0.1 and 0.2 px/sample, h 100 and 100: w1 = w2 = 300,
  // tangent = 600 / (3000 + 1500) = 2/15 px/sample.
  EXPECT_NEAR(segs[1].slope_end, (2.0 / 15) / 0.1, 1e-12);
  EXPECT_NEAR(segs[2].slope_start, (2.0 / 15) / 0.2, 1e-12);
  // Join 2|3: secants 0.2 and 0.05, h 100 and 200: w1 = 500, w2 = 400,
  // tangent = 900 / (2500 + 8000).
  EXPECT_NEAR(segs[2].slope_end, (900.0 / 10500) / 0.2, 1e-12);
  EXPECT_NEAR(segs[3].slope_start, (900.0 / 10500) / 0.05, 1e-12);
  EXPECT_EQ(segs[3].slope_end, 0.0);  // stops at rest for the hold
  EXPECT_EQ(segs[3].path_start, 30.0);
  EXPECT_EQ(segs[4].path_start, 40.0);
}

TEST_F(Schedule, TargetsAreHitToTheSample) {
  int exact = 0;
  for (int iteration = 0; iteration < 2000; ++iteration) {
    const FramePlan plan = randomPlan(iteration);
    SCOPED_TRACE("iteration " + std::to_string(iteration));
    for (size_t k = 0; k < plan.frames.size(); ++k) {
      const auto& f = plan.frames[k];
      const auto& s = plan.segments[static_cast<size_t>(f.segment)];
      // A frame exactly at a segment's start (a target) renders its viseme
      // (unless a closure took the frame).
      if (!f.closed_lip && plan.framePosition(static_cast<int64_t>(k)) == static_cast<double>(s.out_start) &&
          plan.frameSample(static_cast<int64_t>(k)) == s.out_start) {
        ASSERT_TRUE(f.renders(s.from_viseme)) << "frame " << k;
        ++exact;
      }
    }
    for (const auto& s : plan.segments) ASSERT_EQ(s.alphaAt(0.0), 0.0);
  }
  EXPECT_GT(exact, 1000);
}

TEST_F(Schedule, SpeedIsContinuousAtTargetsAndZeroAtHolds) {
  int joins = 0;
  for (int iteration = 0; iteration < 2000; ++iteration) {
    const FramePlan plan = randomPlan(iteration);
    SCOPED_TRACE("iteration " + std::to_string(iteration));
    for (size_t i = 0; i < plan.segments.size(); ++i) {
      const auto& s = plan.segments[i];
      const bool moving = s.from_viseme != s.to_viseme && s.max_displacement > 0.0;
      if (!moving) continue;
      ASSERT_GE(s.slope_start, 0.0);
      ASSERT_LE(s.slope_start, 3.0);
      ASSERT_GE(s.slope_end, 0.0);
      ASSERT_LE(s.slope_end, 3.0);
      const double before = i == 0 ? 0.0 : speedIn(plan, i - 1, 1.0);
      const double after = speedIn(plan, i, 0.0);
      ASSERT_NEAR(before, after, 1e-9 * std::max(1.0, after)) << "join before segment " << i;
      const double next = i + 1 < plan.segments.size() ? speedIn(plan, i + 1, 0.0) : 0.0;
      ASSERT_NEAR(speedIn(plan, i, 1.0), next, 1e-9 * std::max(1.0, next)) << "join after segment " << i;
      if (i == 0 || plan.segments[i - 1].from_viseme == plan.segments[i - 1].to_viseme) {
        ASSERT_EQ(s.slope_start, 0.0);  // a hold ends at rest
      }
      if (i + 1 == plan.segments.size() ||
          plan.segments[i + 1].from_viseme == plan.segments[i + 1].to_viseme) {
        ASSERT_EQ(s.slope_end, 0.0);  // and the next begins at rest
      }
      joins += after > 0.0 ? 1 : 0;
    }
  }
  EXPECT_GT(joins, 5000);
}

TEST_F(Schedule, AlphaIsMonotoneInsideEachTransition) {
  for (int iteration = 0; iteration < 2000; ++iteration) {
    const FramePlan plan = randomPlan(iteration);
    SCOPED_TRACE("iteration " + std::to_string(iteration));
    for (size_t k = 0; k < plan.frames.size(); ++k) {
      const auto& f = plan.frames[k];
      ASSERT_GE(f.alpha, 0.0);
      ASSERT_LE(f.alpha, 1.0);
      if (k == 0 || f.closed_lip || plan.frames[k - 1].closed_lip) continue;
      if (plan.frames[k - 1].segment == f.segment) {
        ASSERT_GE(f.alpha, plan.frames[k - 1].alpha) << "frame " << k;
      }
    }
    for (const auto& s : plan.segments) {
      double last = 0.0;
      for (int i = 1; i <= 64; ++i) {
        const double a = s.alphaAt(i / 64.0);
        ASSERT_GE(a, last);
        last = a;
      }
    }
  }
}

TEST_F(Schedule, EveryClosureIsShownByAFrame) {
  int closures = 0;
  for (int iteration = 0; iteration < 2000; ++iteration) {
    const FramePlan plan = randomPlan(iteration);
    SCOPED_TRACE("iteration " + std::to_string(iteration));
    for (size_t j = 0; j < plan.targets.size(); ++j) {
      if (plan.targets[j].viseme != kP) continue;
      const int64_t k = plan.targets[j].frame;
      if (plan.frames.empty()) continue;  // an utterance shorter than the grid's gap owns no frame
      ASSERT_GE(k, 0) << "target " << j;
      ASSERT_TRUE(plan.frames[static_cast<size_t>(k)].renders(kP)) << "target " << j;
      ++closures;
    }
  }
  EXPECT_GT(closures, 1000);
}
