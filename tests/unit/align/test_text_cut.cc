// SPDX-License-Identifier: LGPL-2.1-or-later
// decideTextCut: where held audio is cut by timed texts (buffers of 100
// samples here; every case the element meets, one decision at a time).
#include <gtest/gtest.h>

#include "align/text_cut.h"

namespace {

using miketalk::decideTextCut;
using miketalk::TextCut;
using miketalk::TextCutInput;

// `n` held buffers of 100 samples from `begin`.
TextCutInput held(int64_t begin, int n) {
  TextCutInput in;
  for (int k = 0; k < n; ++k) in.buffer_starts.push_back(begin + 100 * k);
  in.end = begin + 100 * n;
  in.max_hold = 1000;
  in.live = true;
  return in;
}

TEST(TextCut, LiveAudioWithNoTextWaitsUpToMaxHoldThenGoesAtRest) {
  TextCutInput in = held(0, 9);
  EXPECT_EQ(decideTextCut(in).kind, TextCut::Kind::kHold);
  in = held(0, 10);
  TextCut c = decideTextCut(in);
  EXPECT_EQ(c.kind, TextCut::Kind::kNeutral);
  EXPECT_EQ(c.cut, 1000);
  EXPECT_FALSE(c.no_text_warning);  // quiet: no news
  in.has_speech = true;
  EXPECT_TRUE(decideTextCut(in).no_text_warning);
}

TEST(TextCut, NonLiveOrEndedTextsSendAudioWithNoTextAtOnce) {
  TextCutInput in = held(0, 3);
  in.live = false;  // the element waited: no text starts in it
  EXPECT_EQ(decideTextCut(in).kind, TextCut::Kind::kNeutral);
  in = held(0, 3);
  in.text_ended = true;
  EXPECT_EQ(decideTextCut(in).kind, TextCut::Kind::kNeutral);
}

TEST(TextCut, TheGapBeforeATextGoesAtRestUpToTheBufferHoldingItsStart) {
  TextCutInput in = held(0, 5);
  in.front_start = 250;  // inside the buffer from 200
  TextCut c = decideTextCut(in);
  EXPECT_EQ(c.kind, TextCut::Kind::kNeutral);
  EXPECT_EQ(c.cut, 200);
  in = held(0, 5);
  in.front_start = 700;  // after the held audio
  c = decideTextCut(in);
  EXPECT_EQ(c.kind, TextCut::Kind::kNeutral);
  EXPECT_EQ(c.cut, 500);
}

TEST(TextCut, AnOwnedPieceIsAlignedAtAPauseAtMaxHoldOrAtTheNextText) {
  TextCutInput in = held(200, 5);
  in.front_start = 250;
  EXPECT_EQ(decideTextCut(in).kind, TextCut::Kind::kHold);
  in.ends_in_pause = true;
  TextCut c = decideTextCut(in);
  EXPECT_EQ(c.kind, TextCut::Kind::kAlignPrefix);
  EXPECT_EQ(c.cut, 700);
  in = held(200, 10);
  in.front_start = 200;
  EXPECT_EQ(decideTextCut(in).kind, TextCut::Kind::kAlignPrefix);  // max-hold
  in = held(200, 5);
  in.front_start = 200;
  in.next_start = 555;
  c = decideTextCut(in);
  EXPECT_EQ(c.kind, TextCut::Kind::kAlignAll);
  EXPECT_EQ(c.cut, 500);
  in = held(200, 5);
  in.front_start = 200;
  in.audio_ended = true;
  c = decideTextCut(in);
  EXPECT_EQ(c.kind, TextCut::Kind::kAlignAll);
  EXPECT_EQ(c.cut, 700);
}

TEST(TextCut, AFinishedTextGivesWayToTheNext) {
  TextCutInput in = held(200, 5);
  in.front_start = 0;
  in.front_done = true;
  in.next_start = 420;
  TextCut c = decideTextCut(in);
  EXPECT_EQ(c.kind, TextCut::Kind::kNeutral);  // what followed its words, at rest
  EXPECT_EQ(c.cut, 400);
  in.next_start = 250;  // the next starts in the first held buffer
  EXPECT_EQ(decideTextCut(in).kind, TextCut::Kind::kDropFront);
  // An unfinished text whose successor starts in the first held buffer: dropped too.
  in.front_done = false;
  EXPECT_EQ(decideTextCut(in).kind, TextCut::Kind::kDropFront);
}

}  // namespace
