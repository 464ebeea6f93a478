// SPDX-License-Identifier: LGPL-2.1-or-later
// The DTW aligner: on constructed signals (a "reference" of tones whose
// times are known, a "recording" of the same tones stretched and squeezed,
// at another sample rate and level) every boundary comes back within
// the tolerance the test states; Festival's rendering aligned to itself
// gives back Festival's own timeline to the nanosecond; real speech
// (goforward.raw) comes out with its words in order; bad input is named.
#include "align/dtw_aligner.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <fstream>
#include <string>
#include <vector>

#include "common/error.h"
#include "timeline/integer_time.h"

namespace {

struct Tone {
  const char* phone;
  double hz;  // 0: silence
  double seconds;
};

// The tones one after another at `rate`, amplitude `level`, and their
// timeline (phones named by the tones; words: one per two tones).
miketalk::DtwReference tones(const std::vector<Tone>& list, int rate, double level) {
  miketalk::DtwReference r;
  r.timeline.sample_rate = rate;
  r.timeline.phone_set = "radio";
  r.timeline.voice = "tones";
  double phase = 0;
  for (const auto& t : list) {
    const auto n = static_cast<int64_t>(std::llround(t.seconds * rate));
    const int64_t start = static_cast<int64_t>(r.samples.size());
    for (int64_t i = 0; i < n; ++i) {
      phase += 2 * M_PI * t.hz / rate;
      r.samples.push_back(static_cast<int16_t>(t.hz > 0 ? level * std::sin(phase) : 0));
    }
    r.timeline.phones.push_back(
        {t.phone, miketalk::samplesToNs(start, rate), miketalk::samplesToNs(start + n, rate)});
  }
  r.timeline.samples = static_cast<int64_t>(r.samples.size());
  return r;
}

const std::vector<Tone> kReference = {{"pau", 0, 0.20},   {"aa", 300, 0.12}, {"b", 1200, 0.08},
                                      {"iy", 2500, 0.15}, {"d", 700, 0.06},  {"pau", 0, 0.10},
                                      {"ow", 450, 0.20},  {"k", 3400, 0.09}, {"pau", 0, 0.25}};
// The same tones, each lasting another time (0.5x to 2x), as a recording.
const std::vector<Tone> kRecording = {{"pau", 0, 0.35},   {"aa", 300, 0.20}, {"b", 1200, 0.05},
                                      {"iy", 2500, 0.30}, {"d", 700, 0.04},  {"pau", 0, 0.18},
                                      {"ow", 450, 0.13},  {"k", 3400, 0.14}, {"pau", 0, 0.40}};

TEST(DtwAligner, ConstructedSignalsComeBackWithinTenMilliseconds) {
  miketalk::DtwReference ref = tones(kReference, 32000, 8000);
  ref.timeline.words = {{"ab", ref.timeline.phones[1].start_ns, ref.timeline.phones[2].end_ns},
                        {"ee", ref.timeline.phones[3].start_ns, ref.timeline.phones[4].end_ns},
                        {"10", ref.timeline.phones[6].start_ns, ref.timeline.phones[7].end_ns}};
  // Festival's words are grouped onto the transcript's: "ten" below stands
  // for a transcript word Festival says differently.
  ref.timeline.words[2].text = "ten";
  const miketalk::DtwReference rec = tones(kRecording, 16000, 20000);
  const miketalk::DtwAlignment a = miketalk::dtwAlignToReference(
      rec.samples.data(), static_cast<int64_t>(rec.samples.size()), 16000, ref, {"ab", "ee", "10"}, 7, false);
  const miketalk::UtteranceTimeline& t = a.timeline;
  EXPECT_EQ(t.id, 7u);
  EXPECT_EQ(t.sample_rate, 16000);
  EXPECT_EQ(t.samples, rec.timeline.samples);
  ASSERT_EQ(t.phones.size(), rec.timeline.phones.size());
  for (size_t i = 0; i < t.phones.size(); ++i) {
    EXPECT_EQ(t.phones[i].name, rec.timeline.phones[i].name);
    EXPECT_LE(std::llabs(t.phones[i].start_ns - rec.timeline.phones[i].start_ns), 10000000) << "phone " << i;
  }
  EXPECT_EQ(t.phones.front().start_ns, 0);
  EXPECT_EQ(t.phones.back().end_ns, t.duration_ns());
  ASSERT_EQ(t.words.size(), 3u);
  EXPECT_EQ(t.words[2].text, "10");
  EXPECT_EQ(t.words[0].start_ns, t.phones[1].start_ns);
  EXPECT_EQ(t.words[2].end_ns, t.phones[7].end_ns);
}

TEST(DtwAligner, APrefixTakesTheWordsTheRecordingHolds) {
  miketalk::DtwReference ref = tones(kReference, 32000, 8000);
  ref.timeline.words = {{"ab", ref.timeline.phones[1].start_ns, ref.timeline.phones[2].end_ns},
                        {"ee", ref.timeline.phones[3].start_ns, ref.timeline.phones[4].end_ns},
                        {"ok", ref.timeline.phones[6].start_ns, ref.timeline.phones[7].end_ns}};
  // The recording stops after "ee" and its pause.
  const std::vector<Tone> part(kRecording.begin(), kRecording.begin() + 6);
  const miketalk::DtwReference rec = tones(part, 16000, 20000);
  const miketalk::DtwAlignment a = miketalk::dtwAlignToReference(
      rec.samples.data(), static_cast<int64_t>(rec.samples.size()), 16000, ref, {"ab", "ee", "ok"}, 0, true);
  ASSERT_EQ(a.timeline.words.size(), 2u);
  EXPECT_EQ(a.timeline.words[1].text, "ee");
  EXPECT_EQ(a.timeline.phones.back().name, "pau");
  EXPECT_EQ(a.timeline.phones.back().end_ns, a.timeline.duration_ns());
}

TEST(DtwAligner, FestivalsRenderingAlignedToItselfIsFestivalsTimeline) {
  miketalk::DtwAligner aligner(16000, "kal_diphone");
  const std::vector<std::string> words = {"go", "forward", "ten", "meters"};
  const miketalk::DtwReference ref = aligner.render(words);
  ASSERT_EQ(ref.timeline.sample_rate, 16000);
  const miketalk::DtwAlignment a =
      aligner.align(ref.samples.data(), static_cast<int64_t>(ref.samples.size()), words, 3);
  EXPECT_EQ(a.mean_cost, 0.0);
  EXPECT_EQ(a.reference_voice, "kal_diphone");
  ASSERT_EQ(a.timeline.phones.size(), ref.timeline.phones.size());
  for (size_t i = 0; i < a.timeline.phones.size(); ++i) {
    EXPECT_EQ(a.timeline.phones[i].name, ref.timeline.phones[i].name);
    EXPECT_EQ(a.timeline.phones[i].start_ns, ref.timeline.phones[i].start_ns) << i;
    EXPECT_EQ(a.timeline.phones[i].end_ns, ref.timeline.phones[i].end_ns) << i;
  }
  ASSERT_EQ(a.timeline.words.size(), 4u);
  for (size_t i = 0; i < 4; ++i) {
    EXPECT_EQ(a.timeline.words[i].text, words[i]);
    EXPECT_EQ(a.timeline.words[i].start_ns, ref.timeline.words[i].start_ns);
    EXPECT_EQ(a.timeline.words[i].end_ns, ref.timeline.words[i].end_ns);
  }
}

std::vector<int16_t> goForward() {
  std::ifstream f("/usr/share/pocketsphinx/test/data/goforward.raw", std::ios::binary | std::ios::ate);
  EXPECT_TRUE(f.good()) << "install pocketsphinx-testdata";
  std::vector<int16_t> s(static_cast<size_t>(f.tellg()) / 2);
  f.seekg(0);
  f.read(reinterpret_cast<char*>(s.data()), static_cast<std::streamsize>(s.size() * 2));
  return s;
}

TEST(DtwAligner, RealSpeechComesOutWithItsWordsInOrder) {
  const std::vector<int16_t> audio = goForward();
  miketalk::DtwAligner aligner(16000, "kal_diphone");
  const miketalk::DtwAlignment a =
      aligner.align(audio.data(), static_cast<int64_t>(audio.size()), {"go", "forward", "10", "meters"}, 0);
  ASSERT_EQ(a.timeline.words.size(), 4u);
  EXPECT_EQ(a.timeline.words[2].text, "10");
  for (size_t i = 0; i < 4; ++i) {
    EXPECT_LT(a.timeline.words[i].start_ns, a.timeline.words[i].end_ns) << i;
    if (i > 0) {
      EXPECT_LE(a.timeline.words[i - 1].end_ns, a.timeline.words[i].start_ns) << i;
    }
  }
}

TEST(DtwAligner, SilenceNoWordsAndTooManyWordsAreRefused) {
  miketalk::DtwAligner aligner(16000, "kal_diphone");
  const std::vector<int16_t> silence(32000, 0);
  try {
    aligner.align(silence.data(), 32000, {"hello"}, 0);
    FAIL();
  } catch (const miketalk::Error& e) {
    EXPECT_EQ(
        std::string(e.what()),
        "the audio is silent (no sample above -60 dBFS): there is no speech to align the transcript to");
  }
  // 2 s of speech cannot hold 33 words (8 a second plus 16): refused
  // before Festival renders them.
  const std::vector<int16_t> tone(32000, 1000);
  try {
    aligner.align(tone.data(), 32000, std::vector<std::string>(33, "word"), 0);
    FAIL();
  } catch (const miketalk::Error& e) {
    EXPECT_EQ(std::string(e.what()),
              "the transcript has 33 words for 2.000 s of audio, more than anyone says in it (32); is it the "
              "transcript of this recording?");
  }
  try {
    aligner.align(silence.data(), 32000, {}, 0);
    FAIL();
  } catch (const miketalk::Error& e) {
    EXPECT_EQ(std::string(e.what()),
              "the transcript has no words to align (it is empty or only punctuation)");
  }
}

}  // namespace
