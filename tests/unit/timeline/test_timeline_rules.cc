// SPDX-License-Identifier: LGPL-2.1-or-later
// timelineShapeProblem, the one rule of a well-formed timeline, on its
// boundaries (exact messages), and checkTimeline() applying it unchanged.
#include <gtest/gtest.h>

#include "plan_test_util.h"
#include "timeline/timeline_rules.h"
#include "timeline/viseme_targets.h"

using miketalk::timelineShapeProblem;
using miketalk::UtteranceTimeline;

namespace {

// 0.5 s at 16 kHz (8000 samples): sil 0-100 ms, A 100-500 ms. Half a sample
// is 31250 ns.
UtteranceTimeline half() {
  UtteranceTimeline t;
  t.id = 3;
  t.sample_rate = 16000;
  t.samples = 8000;
  t.phones = {{"sil", 0, 100000000}, {"A", 100000000, 500000000}};
  t.words = {{"a", 100000000, 500000000}};
  return t;
}

// What checkTimeline says of `t`: its message without the "utterance N: "
// prefix, or "" when it takes it.
std::string plannerProblem(const UtteranceTimeline& t) {
  try {
    miketalk::checkTimeline(t, plan_test::toyMap());
  } catch (const miketalk::Error& e) {
    return e.what();
  }
  return "";
}

}  // namespace

TEST(TimelineRules, LastPhoneEndsWithinHalfASampleOfTheAudiosEnd) {
  struct Case {
    int64_t end;
    const char* problem;
  };
  const Case cases[] = {
      {500000000, ""},
      {500031249, ""},  // sample 8000.49998: 8000
      {500031250, "phone 1 ('A') ends at 500031250 ns, after the audio's end at 500000000 ns (sample 8000)"},
      {499968750, ""},  // sample 7999.5: halves round up, 8000
      {499968749,
       "the last phone ('A') ends at 499968749 ns (sample 7999) but the audio has 8000 samples (500000000 ns "
       "at "
       "16000 Hz); the phones must cover the audio exactly"},
  };
  for (const Case& c : cases) {
    UtteranceTimeline t = half();
    t.phones[1].end_ns = c.end;
    t.words[0].end_ns = std::min<int64_t>(c.end, 500000000);
    EXPECT_EQ(timelineShapeProblem(t), c.problem) << c.end;
    EXPECT_EQ(plannerProblem(t), c.problem) << "checkTimeline at " << c.end;
  }
}

TEST(TimelineRules, WordEndsWithinHalfASampleOfTheAudiosEnd) {
  UtteranceTimeline t = half();
  t.words[0].end_ns = 500031249;
  EXPECT_EQ(timelineShapeProblem(t), "");
  t.words[0].end_ns = 500031250;
  EXPECT_EQ(timelineShapeProblem(t),
            "word 0 ('a') ends at 500031250 ns, after the audio's end at 500000000 ns (sample 8000)");
  EXPECT_EQ(plannerProblem(t), timelineShapeProblem(t));
  t = half();
  t.words = {{"a", 100000000, 200000000}, {"b", 99999999, 300000000}};
  EXPECT_EQ(timelineShapeProblem(t),
            "word 1 ('b') starts at 99999999 ns, before the word before it (100000000 ns)");
  t.words = {{"a", -1, 200000000}};
  EXPECT_EQ(timelineShapeProblem(t), "word 0 ('a') starts at -1 ns, before the utterance");
  t.words = {{"a", 200000000, 199999999}};
  EXPECT_EQ(timelineShapeProblem(t), "word 0 ('a') ends at 199999999 ns, before its start at 200000000 ns");
}

TEST(TimelineRules, SampleRateFromOneToAMillion) {
  UtteranceTimeline t;
  t.samples = 0;
  for (int rate : {1, 1000000}) {
    t.sample_rate = rate;
    EXPECT_EQ(timelineShapeProblem(t), "") << rate;
  }
  t.sample_rate = 1000001;
  EXPECT_EQ(timelineShapeProblem(t), "the utterance's sample rate is 1000001 Hz; it must be 1 to 1000000 Hz");
  t.sample_rate = 0;
  EXPECT_EQ(timelineShapeProblem(t), "the utterance's sample rate is 0 Hz; it must be 1 to 1000000 Hz");
}

TEST(TimelineRules, SampleCounts) {
  UtteranceTimeline t;
  t.sample_rate = 16000;
  t.samples = -1;
  EXPECT_EQ(timelineShapeProblem(t), "the utterance has -1 samples; it cannot be negative");
  t.samples = 16000LL * 1000000000LL + 1;
  EXPECT_EQ(timelineShapeProblem(t),
            "the utterance claims 16000000000001 samples at 16000 Hz, more time than nanoseconds can count");
  // No audio: no phones needed (an utterance with nothing to say), but
  // nothing for a frame plan either.
  t.samples = 0;
  EXPECT_EQ(timelineShapeProblem(t), "");
  t.id = 3;
  EXPECT_EQ(plannerProblem(t),
            "the utterance has no audio (0 samples); a frame plan needs at least one sample");
  t.samples = 1;
  EXPECT_EQ(timelineShapeProblem(t),
            "the utterance has no phones; its timeline must cover the audio with phones");
}

TEST(TimelineRules, PhonesAreContiguousFromZeroToTheNanosecond) {
  UtteranceTimeline t = half();
  t.phones.insert(t.phones.begin() + 1, {"A", 100000000, 100000000});  // zero length: allowed
  EXPECT_EQ(timelineShapeProblem(t), "");
  t = half();
  t.phones[0].start_ns = 1;
  EXPECT_EQ(timelineShapeProblem(t), "phone 0 ('sil') starts at 1 ns; the first phone must start at 0");
  t = half();
  t.phones[1].start_ns = 100000001;
  EXPECT_EQ(
      timelineShapeProblem(t),
      "phone 1 ('A') starts at 100000001 ns but phone 0 ('sil') ends at 100000000 ns: a gap of 1 ns; phones "
      "must be contiguous");
  t.phones[1].start_ns = 99999999;
  EXPECT_EQ(
      timelineShapeProblem(t),
      "phone 1 ('A') starts at 99999999 ns but phone 0 ('sil') ends at 100000000 ns: an overlap of 1 ns; "
      "phones must be contiguous");
  t = half();
  t.phones[0].name = "";
  EXPECT_EQ(timelineShapeProblem(t), "phone 0 has an empty name");
}
