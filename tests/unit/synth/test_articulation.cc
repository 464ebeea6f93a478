// SPDX-License-Identifier: LGPL-2.1-or-later
// Viseme table and articulation arithmetic of the synthetic subject.
#include <gtest/gtest.h>

#include "common/error.h"
#include "synth/synthetic_face.h"

namespace synth = miketalk::synth;

TEST(SynthArticulation, SixteenVisemesInPhoneMapOrder) {
  const std::vector<std::string> expected = {"p",  "f",  "t",  "w",  "ch", "k",    "i",    "e",
                                             "aa", "uh", "@@", "oo", "u",  "w-au", "o-ou", "#"};
  EXPECT_EQ(synth::visemeNames(), expected);
  for (const auto& n : expected) EXPECT_NO_THROW(synth::visemeArticulation(n));
}
