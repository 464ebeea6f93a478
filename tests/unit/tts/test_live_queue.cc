// SPDX-License-Identifier: LGPL-2.1-or-later
// LiveQueue: the live festivalsrc's text queue (ids, order, due times, cancel).
#include <gtest/gtest.h>

#include "tts/live_queue.h"

using miketalk::LiveQueue;

TEST(LiveQueue, IdsCountFromOneInOrderAndBlankTextIsNotQueued) {
  LiveQueue q;
  EXPECT_EQ(q.push(""), 0u);
  EXPECT_EQ(q.push(" \t\n"), 0u);
  EXPECT_EQ(q.push("One."), 1u);
  EXPECT_EQ(q.push("Two."), 2u);
  EXPECT_EQ(q.size(), 2u);
  EXPECT_EQ(q.waitingBytes(), 8u);
  auto a = q.takeDue(0);
  ASSERT_TRUE(a);
  EXPECT_EQ(a->id, 1u);
  EXPECT_EQ(a->text, "One.");
  auto b = q.takeDue(0);
  ASSERT_TRUE(b);
  EXPECT_EQ(b->id, 2u);
  EXPECT_FALSE(q.takeDue(0));
  EXPECT_EQ(q.size(), 0u);
  EXPECT_EQ(q.waitingBytes(), 0u);
}

TEST(LiveQueue, TimedItemWaitsForItsTimeAndHoldsThoseBehindIt) {
  LiveQueue q;
  q.push("Later.", 5000000000);
  q.push("After it.");
  EXPECT_FALSE(q.takeDue(4999999999));
  EXPECT_EQ(q.size(), 2u);
  auto a = q.takeDue(5000000000);
  ASSERT_TRUE(a);
  EXPECT_EQ(a->text, "Later.");
  EXPECT_EQ(*a->at_ns, 5000000000);
  auto b = q.takeDue(0);
  ASSERT_TRUE(b);
  EXPECT_EQ(b->text, "After it.");
  EXPECT_FALSE(b->at_ns);
}

TEST(LiveQueue, CancelDropsEverythingWaitingAndIdsGoOn) {
  LiveQueue q;
  for (int i = 0; i < 1000; ++i) q.push("Sentence number " + std::to_string(i) + ".");
  EXPECT_EQ(q.size(), 1000u);
  EXPECT_EQ(q.cancel(), 1000u);
  EXPECT_EQ(q.size(), 0u);
  EXPECT_EQ(q.waitingBytes(), 0u);
  EXPECT_FALSE(q.takeDue(0));
  EXPECT_EQ(q.push("Next."), 1001u);
}
