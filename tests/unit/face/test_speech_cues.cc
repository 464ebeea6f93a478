// SPDX-License-Identifier: LGPL-2.1-or-later
// What the face takes from an utterance (lib/face/speech_cues.h): pauses,
// the sentence's end and one accent cue per accented word, in output time.
#include <gtest/gtest.h>

#include "face/speech_cues.h"

namespace miketalk::face {
namespace {

constexpr int64_t kMs = 1000000;

UtteranceTimeline utterance() {
  UtteranceTimeline u;
  u.sample_rate = 16000;
  u.samples = 16000 * 2;  // 2 s
  u.phones = {{"pau", 0, 200 * kMs},         {"hh", 200 * kMs, 300 * kMs},   {"ax", 300 * kMs, 400 * kMs},
              {"pau", 400 * kMs, 450 * kMs}, {"l", 450 * kMs, 600 * kMs},    {"pau", 600 * kMs, 900 * kMs},
              {"ow", 900 * kMs, 1500 * kMs}, {"pau", 1500 * kMs, 2000 * kMs}};
  u.words = {{"hello", 200 * kMs, 600 * kMs}, {"oh", 900 * kMs, 1500 * kMs}};
  u.accents = {
      {"H*", 0, 200 * kMs, 400 * kMs}, {"H*", 0, 450 * kMs, 600 * kMs}, {"L+H*", 1, 900 * kMs, 1500 * kMs}};
  return u;
}

TEST(SpeechCues, PausesSentenceEndAndOneAccentPerWord) {
  const SpeechCues c = speechCues(
      utterance(), [](const std::string& p) { return p == "pau"; }, [](int64_t t) { return t + 1000; });
  EXPECT_EQ(c.start_ns, 1000);
  EXPECT_EQ(c.end_ns, 2000 * kMs + 1000);
  // The leading pause is no pause, the 50 ms one too short, the last the end.
  EXPECT_EQ(c.pauses_ns, std::vector<int64_t>{600 * kMs + 1000});
  EXPECT_EQ(c.sentence_end_ns, 1500 * kMs + 1000);
  ASSERT_EQ(c.accents.size(), 2u);
  EXPECT_EQ(c.accents[0].word_start_ns, 200 * kMs + 1000);
  EXPECT_EQ(c.accents[0].word_end_ns, 600 * kMs + 1000);
  EXPECT_EQ(c.accents[0].syllable_ns, 200 * kMs + 1000);
  EXPECT_EQ(c.accents[1].syllable_ns, 900 * kMs + 1000);
}

TEST(SpeechCues, AccentNamingAWordThatIsNotThereIsSkipped) {
  UtteranceTimeline u = utterance();
  u.accents = {{"H*", 5, 0, 100 * kMs}, {"H*", -1, 0, 100 * kMs}};
  const SpeechCues c = speechCues(
      u, [](const std::string& p) { return p == "pau"; }, [](int64_t t) { return t; });
  EXPECT_TRUE(c.accents.empty());
}

TEST(SpeechCues, OutputTimeFollowsThePlansStretch) {
  FramePlan plan;
  plan.sample_rate = 1000;
  plan.input_samples = 300;
  plan.output_samples = 400;
  PlanSegment a, b;
  a.in_start = 0, a.in_samples = 100, a.out_start = 0, a.out_samples = 200;  // stretched 2x
  b.in_start = 100, b.in_samples = 200, b.out_start = 200, b.out_samples = 200;
  plan.segments = {a, b};
  EXPECT_EQ(planOutputNs(plan, 5, 0), 5);
  EXPECT_EQ(planOutputNs(plan, 5, 50 * kMs), 5 + 100 * kMs);
  EXPECT_EQ(planOutputNs(plan, 5, 100 * kMs), 5 + 200 * kMs);
  EXPECT_EQ(planOutputNs(plan, 5, 250 * kMs), 5 + 350 * kMs);
  EXPECT_EQ(planOutputNs(plan, 5, 300 * kMs), 5 + 400 * kMs);
  EXPECT_EQ(planOutputNs(plan, 5, 900 * kMs), 5 + 400 * kMs);  // clamped to the end
}

}  // namespace
}  // namespace miketalk::face
