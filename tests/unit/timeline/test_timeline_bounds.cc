// SPDX-License-Identifier: LGPL-2.1-or-later
// What a timeline may ask for, bounded by the audio it covers.
#include <gtest/gtest.h>

#include "timeline/timeline_bounds.h"

namespace miketalk {
namespace {

UtteranceTimeline timeline(int64_t samples, int64_t phones, int rate = 16000) {
  UtteranceTimeline u;
  u.id = 3;
  u.sample_rate = rate;
  u.samples = samples;
  const int64_t end = u.duration_ns();
  for (int64_t i = 0; i < phones; ++i) u.phones.push_back({"pau", end * i / phones, end * (i + 1) / phones});
  return u;
}

TEST(TimelineBounds, TenMinutesIsTheLongestUtterance) {
  EXPECT_EQ(timelineDemandProblem(timeline(600 * 16000, 1)), "");
  EXPECT_EQ(
      timelineDemandProblem(timeline(600 * 16000 + 1, 1)),
      "it claims 9600001 samples at 16000 Hz, more than the 600 s (9600000 samples) an utterance may last; "
      "split the speech into shorter utterances");
  EXPECT_NE(timelineDemandProblem(timeline(3000000000, 1)), "");
}

TEST(TimelineBounds, FiftyPhonesPerSecondPlusSlack) {
  EXPECT_EQ(timelineDemandProblem(timeline(16000, 66)), "");  // 50 + 16
  EXPECT_EQ(
      timelineDemandProblem(timeline(16000, 67)),
      "it has 67 phones over 16000 samples at 16000 Hz, more than the 66 (50 per second + 16) that audio "
      "can carry");
  // Rounded up: 1 sample carries 1 + 16 phones.
  EXPECT_EQ(timelineDemandProblem(timeline(1, 17)), "");
  EXPECT_NE(timelineDemandProblem(timeline(1, 18)), "");
  EXPECT_NE(timelineDemandProblem(timeline(16000, 100000)), "");
}

TEST(TimelineBounds, WordsAreBoundedLikePhones) {
  UtteranceTimeline u = timeline(16000, 10);
  for (int i = 0; i < 67; ++i) u.words.push_back({"w", 0, 0});
  EXPECT_EQ(timelineDemandProblem(u),
            "it has 67 words over 16000 samples, more than the 66 that audio can carry");
}

TEST(TimelineBounds, PlanOutputIsBoundedByItsInput) {
  UtteranceTimeline u = timeline(16000, 10);
  FramePlan plan;
  plan.output_samples = 20 * 16000 + 16000;
  EXPECT_EQ(planDemandProblem(plan, u), "");
  plan.output_samples += 1;
  EXPECT_EQ(
      planDemandProblem(plan, u),
      "its frame plan would lengthen 16000 samples to 336001, more than 20 times the input plus one second");
}

}  // namespace
}  // namespace miketalk
