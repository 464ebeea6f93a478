// SPDX-License-Identifier: LGPL-2.1-or-later
// Where vismorph's runs land on the output (lib/timeline/output_clock.h).
#include <gtest/gtest.h>

#include "timeline/output_clock.h"

using miketalk::OutputClock;

TEST(OutputClock, StretchedRunsPushLaterRunsBackAndLeadSaysByHowMuch) {
  OutputClock c;
  EXPECT_EQ(c.begin(1000, 0), 1000);  // the first run starts on its input time
  c.end(500, 800);                    // stretched by 300
  EXPECT_EQ(c.lead(), 300);
  EXPECT_EQ(c.begin(1500, 0), 1800);  // contiguous input: right after the stretched output
  c.end(100, 100);
  EXPECT_EQ(c.lead(), 300);
  EXPECT_EQ(c.begin(2000, 0), 2300);  // a real gap of 400 in the input is kept
  c.end(1000, 700);                   // a run that gives back 300 (live silence)
  EXPECT_EQ(c.lead(), 0);
  EXPECT_EQ(c.outputEnd(), c.inputEnd());
  EXPECT_EQ(c.begin(-1, 0), 3000);  // unknown input time: right after the last run
}

TEST(OutputClock, GapsWithinTheToleranceCountAsContiguous) {
  OutputClock c;
  c.begin(0, 0);
  c.end(1000, 1000);
  EXPECT_EQ(c.begin(1001, 1), 1000);  // rounding of a timestamp
  c.end(10, 10);
  EXPECT_EQ(c.begin(1012, 1), 1012);  // a gap of 2 is real
  c.reset();
  EXPECT_FALSE(c.started());
  EXPECT_EQ(c.begin(77, 0), 77);
}
