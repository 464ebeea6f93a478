// SPDX-License-Identifier: LGPL-2.1-or-later
// PauseFinder: where a long recording may be cut (10 ms frames, quiet under
// a tenth of the loud frames' level, never above -60 dBFS counted as quiet
// when the audio is that faint).
#include "align/pause_finder.h"

#include <gtest/gtest.h>

#include <cmath>
#include <vector>

namespace {

constexpr int kRate = 16000;

// `ms` of a 200 Hz tone at `amplitude`.
std::vector<int16_t> tone(int ms, double amplitude) {
  std::vector<int16_t> s(static_cast<size_t>(kRate / 1000 * ms));
  for (size_t i = 0; i < s.size(); ++i)
    s[i] = static_cast<int16_t>(amplitude * std::sin(2 * M_PI * 200 * static_cast<double>(i) / kRate));
  return s;
}

void add(miketalk::PauseFinder& f, const std::vector<int16_t>& s) {
  f.add(s.data(), static_cast<int64_t>(s.size()));
}

TEST(PauseFinder, QuietAfterSpeechIsAPause) {
  miketalk::PauseFinder f(kRate);
  add(f, tone(1000, 10000));
  EXPECT_FALSE(f.endsInPause(300));
  add(f, tone(290, 500));  // -26 dB under the speech: quiet, but 290 ms only
  EXPECT_FALSE(f.endsInPause(300));
  add(f, tone(10, 500));
  EXPECT_TRUE(f.endsInPause(300));
  add(f, tone(10, 10000));  // speech again
  EXPECT_FALSE(f.endsInPause(300));
}

TEST(PauseFinder, HasSpeechWhenAFrameIsNotQuiet) {
  miketalk::PauseFinder f(kRate);
  EXPECT_FALSE(f.hasSpeech());
  add(f, std::vector<int16_t>(8000, 0));  // silence
  EXPECT_FALSE(f.hasSpeech());
  add(f, tone(500, 20));  // under -60 dBFS: still no speech
  EXPECT_FALSE(f.hasSpeech());
  add(f, tone(100, 5000));
  EXPECT_TRUE(f.hasSpeech());
  f.reset();
  EXPECT_FALSE(f.hasSpeech());
}

TEST(PauseFinder, TheThresholdIsATenthOfTheLoudFrames) {
  miketalk::PauseFinder f(kRate);
  add(f, tone(1000, 10000));
  add(f, tone(300, 1500));  // -16.5 dB: not quiet enough
  EXPECT_FALSE(f.endsInPause(300));
  add(f, tone(300, 900));  // -21 dB
  EXPECT_TRUE(f.endsInPause(300));
}

TEST(PauseFinder, FaintAudioIsNeverAllQuietAboveTheFloor) {
  // A whisper at -50 dBFS: its own 95th percentile is its level, so no
  // stretch of it is a pause; silence under -60 dBFS always is.
  miketalk::PauseFinder f(kRate);
  add(f, tone(1000, 100));
  EXPECT_FALSE(f.endsInPause(300));
  add(f, std::vector<int16_t>(kRate * 3 / 10, 0));
  EXPECT_TRUE(f.endsInPause(300));
}

TEST(PauseFinder, ResetForgetsTheLevels) {
  miketalk::PauseFinder f(kRate);
  add(f, tone(1000, 10000));
  f.reset();
  EXPECT_FALSE(f.endsInPause(300));  // nothing since the reset
  add(f, tone(300, 500));
  EXPECT_FALSE(f.endsInPause(300));  // 500 is now the loud level
}

}  // namespace
