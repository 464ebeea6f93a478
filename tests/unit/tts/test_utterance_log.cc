// SPDX-License-Identifier: LGPL-2.1-or-later
#include <gtest/gtest.h>

#include "tts/utterance_log.h"

TEST(UtteranceLog, RestartsAtTheUtteranceHoldingTheTargetAndForgetsTheRest) {
  miketalk::UtteranceLog log;
  log.record(0, 0, 100);
  log.record(2, 100, 50);  // id 1 had no audio
  log.record(3, 150, 70);
  log.record(2, 100, 50);  // seen again: ignored
  ASSERT_EQ(log.utterances().size(), 3u);
  miketalk::RestartPoint p = log.restartAt(120);
  EXPECT_EQ(p.skip, 2u);
  EXPECT_EQ(p.start, 100);
  EXPECT_EQ(log.utterances().size(), 1u);  // 2 and 3 will be seen again
  log.record(2, 100, 50);
  log.record(3, 150, 70);
  // Exactly at an utterance's first sample, and at the first sample after the known end.
  EXPECT_EQ(log.restartAt(150).skip, 3u);
  log.record(3, 150, 70);
  p = log.restartAt(220);
  EXPECT_EQ(p.skip, 4u);
  EXPECT_EQ(p.start, 220);
  EXPECT_EQ(log.utterances().size(), 3u);
  p = log.restartAt(0);
  EXPECT_EQ(p.skip, 0u);
  EXPECT_EQ(p.start, 0);
  EXPECT_TRUE(log.utterances().empty());
  EXPECT_EQ(log.restartAt(std::nullopt).skip, 0u);
}
