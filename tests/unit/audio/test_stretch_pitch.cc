// SPDX-License-Identifier: LGPL-2.1-or-later
// Pitch is kept: the fundamental of a stretched voiced segment stays within
// 2% of the original's, on a synthetic vowel and on real synthetic speech
// made by Festival's text2wave at test time.
#include <gtest/gtest.h>
#include <glib.h>

#include "audio/segment_stretcher.h"
#include "audio_test_util.h"

using miketalk::SegmentStretcher;

namespace {

// Stretches x[begin, begin + n) to m samples (the rest passes through) and
// returns the pitch of the original segment and of its stretched version,
// each measured over the middle of the segment (away from the fades).
std::pair<double, double> pitchBeforeAfter(const std::vector<int16_t>& x, int rate, int64_t begin, int64_t n,
                                           int64_t m) {
  SegmentStretcher stretcher(rate);
  std::vector<int16_t> out;
  const int64_t after = static_cast<int64_t>(x.size()) - begin - n;
  stretcher.stretch(x, {{begin, begin}, {n, m}, {after, after}}, out);
  const int64_t guard = rate / 50;  // 20 ms from each end
  const double before = audio_test::estimatePitch(x, begin + guard, begin + n - guard, rate);
  const double stretched = audio_test::estimatePitch(out, begin + guard, begin + m - guard, rate);
  return {before, stretched};
}

}  // namespace

TEST(StretchPitch, SyntheticVowelKeepsItsPitch) {
  for (int rate : {16000, 48000}) {
    for (double f0 : {95.0, 130.0, 220.0}) {
      const auto x = audio_test::harmonicVowel(rate, f0, 0.8);
      for (double factor : {1.1, 1.5, 2.0, 3.0}) {
        const int64_t n = rate / 5;  // a 200 ms vowel
        const auto [before, after] = pitchBeforeAfter(x, rate, rate / 5, n, static_cast<int64_t>(n * factor));
        SCOPED_TRACE("rate " + std::to_string(rate) + ", f0 " + std::to_string(f0) + ", x" +
                     std::to_string(factor));
        EXPECT_NEAR(before, f0, f0 * 0.005);
        EXPECT_NEAR(after, before, before * 0.02);
      }
    }
  }
}

TEST(StretchPitch, FestivalSpeechKeepsItsPitch) {
  gchar* text2wave = g_find_program_in_path("text2wave");
  if (text2wave == nullptr) GTEST_SKIP() << "text2wave (Debian package festival) is not installed";
  // The build tree (the test's working directory) holds the text and the wave.
  const std::string text_path = "test-stretch-pitch.txt", wave_path = "test-stretch-pitch.wav";
  ASSERT_TRUE(g_file_set_contents(text_path.c_str(), "Maybe you were all alone in a room.\n", -1, nullptr));
  gchar* argv[] = {text2wave, const_cast<gchar*>(text_path.c_str()), const_cast<gchar*>("-o"),
                   const_cast<gchar*>(wave_path.c_str()), nullptr};
  gint status = -1;
  GError* error = nullptr;
  const gboolean ran = g_spawn_sync(nullptr, argv, nullptr, G_SPAWN_DEFAULT, nullptr, nullptr, nullptr,
                                    nullptr, &status, &error);
  g_free(text2wave);
  ASSERT_TRUE(ran) << (error ? error->message : "");
  ASSERT_TRUE(g_spawn_check_wait_status(status, nullptr)) << "text2wave failed";
  int rate = 0;
  const auto x = audio_test::readWav16(wave_path, &rate);
  ASSERT_GT(x.size(), 8000u);

  // The most periodic 150 ms windows of the sentence are its vowels; test
  // the best few (non-overlapping).
  const int64_t n = rate * 15 / 100;
  std::vector<std::pair<double, int64_t>> windows;
  for (int64_t begin = rate / 10; begin + n + rate / 10 < static_cast<int64_t>(x.size());
       begin += rate / 100) {
    const double f = audio_test::estimatePitch(x, begin, begin + n, rate);
    if (f <= 0.0) continue;
    // Score periodicity as agreement of the pitch of both halves.
    const double f1 = audio_test::estimatePitch(x, begin, begin + n / 2 + rate / 60, rate);
    const double f2 = audio_test::estimatePitch(x, begin + n / 2 - rate / 60, begin + n, rate);
    if (f1 > 0 && f2 > 0) windows.push_back({std::abs(f1 - f2) / f, begin});
  }
  std::sort(windows.begin(), windows.end());
  std::vector<int64_t> chosen;
  for (const auto& [score, begin] : windows) {
    bool apart = true;
    for (int64_t c : chosen) apart = apart && std::abs(c - begin) >= n;
    if (apart && score < 0.02) chosen.push_back(begin);
    if (chosen.size() == 3) break;
  }
  ASSERT_EQ(chosen.size(), 3u) << "no three steady voiced stretches found in the Festival sentence";
  for (int64_t begin : chosen) {
    for (double factor : {1.3, 2.0}) {
      const auto [before, after] = pitchBeforeAfter(x, rate, begin, n, static_cast<int64_t>(n * factor));
      SCOPED_TRACE("window at " + std::to_string(begin) + ", x" + std::to_string(factor));
      ASSERT_GT(before, 60.0);
      EXPECT_NEAR(after, before, before * 0.02);
    }
  }
}
