// SPDX-License-Identifier: LGPL-2.1-or-later
// remainingTimeline: the part of an utterance after a seek into it, exactly.
#include <gtest/gtest.h>

#include "common/error.h"
#include "timeline/timeline_remainder.h"

using namespace miketalk;

namespace {

// 1 s at 16 kHz: pau 0-200 ms, hh 200-300, ow 300-700, pau 700-1000; words
// "hello" 200-700 and an empty word at 700.
UtteranceTimeline hello() {
  UtteranceTimeline t;
  t.id = 7;
  t.voice = "kal_diphone";
  t.phone_set = "radio";
  t.sample_rate = 16000;
  t.samples = 16000;
  t.phones = {{"pau", 0, 200000000},
              {"hh", 200000000, 300000000},
              {"ow", 300000000, 700000000},
              {"pau", 700000000, 1000000000}};
  t.words = {{"hello", 200000000, 700000000}, {"", 700000000, 700000000}};
  return t;
}

}  // namespace

TEST(RemainingTimeline, CutsThePhoneTheSeekFallsInAndMovesTheRestBack) {
  // Sample 4000 = 250 ms, inside hh.
  const UtteranceTimeline r = remainingTimeline(hello(), 4000);
  EXPECT_EQ(r.id, 7u);
  EXPECT_EQ(r.voice, "kal_diphone");
  EXPECT_EQ(r.phone_set, "radio");
  EXPECT_EQ(r.sample_rate, 16000);
  EXPECT_EQ(r.samples, 12000);
  ASSERT_EQ(r.phones.size(), 3u);
  EXPECT_EQ(r.phones[0].name, "hh");
  EXPECT_EQ(r.phones[0].start_ns, 0);
  EXPECT_EQ(r.phones[0].end_ns, 50000000);
  EXPECT_EQ(r.phones[1].name, "ow");
  EXPECT_EQ(r.phones[1].start_ns, 50000000);
  EXPECT_EQ(r.phones[1].end_ns, 450000000);
  EXPECT_EQ(r.phones[2].name, "pau");
  EXPECT_EQ(r.phones[2].start_ns, 450000000);
  EXPECT_EQ(r.phones[2].end_ns, 750000000);
  ASSERT_EQ(r.words.size(), 2u);
  EXPECT_EQ(r.words[0].text, "hello");
  EXPECT_EQ(r.words[0].start_ns, 0);
  EXPECT_EQ(r.words[0].end_ns, 450000000);
  EXPECT_EQ(r.words[1].start_ns, 450000000);
  EXPECT_EQ(r.words[1].end_ns, 450000000);
}

TEST(RemainingTimeline, ACutOnABoundaryDropsThePhoneThatEndsThere) {
  // Sample 3200 = 200 ms: pau ends there, hh starts there.
  const UtteranceTimeline r = remainingTimeline(hello(), 3200);
  ASSERT_EQ(r.phones.size(), 3u);
  EXPECT_EQ(r.phones[0].name, "hh");
  EXPECT_EQ(r.phones[0].start_ns, 0);
  EXPECT_EQ(r.phones[0].end_ns, 100000000);
  EXPECT_EQ(r.phones.back().end_ns, r.duration_ns());
  EXPECT_EQ(r.duration_ns(), 800000000);
}

TEST(RemainingTimeline, CutAfterTheLastWordKeepsNoWords) {
  const UtteranceTimeline r = remainingTimeline(hello(), 12800);  // 800 ms
  ASSERT_EQ(r.phones.size(), 1u);
  EXPECT_EQ(r.phones[0].name, "pau");
  EXPECT_EQ(r.phones[0].end_ns, 200000000);
  EXPECT_TRUE(r.words.empty());
}

TEST(RemainingTimeline, EndsExactlyAtTheNewDurationWhenTheFloorsDiffer) {
  // 22050 Hz: the cut's floor and the remainder's floor differ by 1 ns.
  UtteranceTimeline t;
  t.sample_rate = 22050;
  t.samples = 7718;
  const int64_t end = t.duration_ns();  // 350022675
  t.phones = {{"pau", 0, 100000000}, {"aa", 100000000, end}};
  // Cut at sample 2: floor(2e9 / 22050) = 90702, and 350022675 - 90702 is
  // 349931973, one past the remainder's floor(7716e9 / 22050) = 349931972.
  const UtteranceTimeline r = remainingTimeline(t, 2);
  EXPECT_EQ(r.samples, 7716);
  EXPECT_EQ(r.duration_ns(), 349931972);
  ASSERT_EQ(r.phones.size(), 2u);
  EXPECT_EQ(r.phones[0].end_ns, 100000000 - 90702);
  EXPECT_EQ(r.phones[1].start_ns, r.phones[0].end_ns);
  EXPECT_EQ(r.phones[1].end_ns, 349931972);
}

TEST(RemainingTimeline, RefusesACutOutsideTheAudio) {
  EXPECT_THROW(remainingTimeline(hello(), 0), Error);
  EXPECT_THROW(remainingTimeline(hello(), 16000), Error);
  try {
    remainingTimeline(hello(), -3);
    FAIL();
  } catch (const Error& e) {
    EXPECT_EQ(e.describe(), "utterance 7: sample -3 is not inside the utterance's 16000 samples");
  }
}
