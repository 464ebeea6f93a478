// SPDX-License-Identifier: LGPL-2.1-or-later
// SphinxAligner on pocketsphinx-testdata's goforward.raw ("go forward ten
// meters", 16 kHz): one decoder aligns again and again with the same result,
// a prefix alignment takes the words the audio holds, radio phones the model
// lacks map to its phones.
#include "align/sphinx_aligner.h"

#include <gtest/gtest.h>

#include <fstream>
#include <string>
#include <vector>

#include "common/error.h"

namespace {

std::vector<int16_t> goForward() {
  std::ifstream f("/usr/share/pocketsphinx/test/data/goforward.raw", std::ios::binary | std::ios::ate);
  EXPECT_TRUE(f.good()) << "install pocketsphinx-testdata";
  std::vector<int16_t> s(static_cast<size_t>(f.tellg()) / 2);
  f.seekg(0);
  f.read(reinterpret_cast<char*>(s.data()), static_cast<std::streamsize>(s.size() * 2));
  return s;
}

std::vector<std::string> names(const miketalk::UtteranceTimeline& t) {
  std::vector<std::string> out;
  for (const auto& p : t.phones) out.push_back(p.name + "@" + std::to_string(p.start_ns / 1000000));
  return out;
}

TEST(SphinxAligner, OneDecoderAlignsAgainWithTheSameResult) {
  const std::vector<int16_t> audio = goForward();
  miketalk::SphinxAligner a(16000);
  miketalk::SphinxAlignment first =
      a.align(audio.data(), static_cast<int64_t>(audio.size()), "go forward ten meters", 0);
  // Another utterance in between (another transcript, part of the audio).
  a.align(audio.data(), static_cast<int64_t>(audio.size() / 2), "go forward", 1);
  miketalk::SphinxAlignment again =
      a.align(audio.data(), static_cast<int64_t>(audio.size()), "go forward ten meters", 2);
  EXPECT_EQ(names(first.timeline), names(again.timeline));
  EXPECT_EQ(first.confidence, again.confidence);
  EXPECT_EQ(first.timeline.words.size(), 4u);
  EXPECT_EQ(first.timeline.phones[1].name, "g");
  // The first phone after the leading pause: frame 47 (PocketSphinx's
  // segmentation of this file with the VAD off), sample 7520.
  EXPECT_EQ(first.timeline.phones[1].start_ns, 470000000);
}

TEST(SphinxAligner, APrefixAlignmentTakesTheWordsTheAudioHolds) {
  const std::vector<int16_t> audio = goForward();
  miketalk::SphinxAligner a(16000);
  miketalk::SphinxAlignment r = a.alignPrefix(audio.data(), static_cast<int64_t>(audio.size()),
                                              {"go", "forward", "ten", "meters", "he", "was", "not"}, 0);
  std::vector<std::string> words;
  for (const auto& w : r.timeline.words) words.push_back(w.text);
  EXPECT_EQ(words, (std::vector<std::string>{"go", "forward", "ten", "meters"}));
  EXPECT_GT(r.confidence, 0.5);
}

TEST(SphinxAligner, FallbackPronunciationsInRadioPhones) {
  const std::vector<int16_t> audio = goForward();
  miketalk::SphinxAligner a(16000);
  EXPECT_EQ(a.missingWords("go forwrd ten meters forwrd"), (std::vector<std::string>{"forwrd"}));
  // ax is no phone of the model: it is aligned as AH and named ax.
  miketalk::SphinxAlignment r = a.align(audio.data(), static_cast<int64_t>(audio.size()),
                                        "go forwrd ten meters", 0, {{"forwrd", {"f", "ax", "r", "d"}}});
  EXPECT_EQ(r.festival_words, (std::vector<std::string>{"forwrd"}));
  std::vector<std::string> phones;
  for (const auto& p : r.timeline.phones) phones.push_back(p.name);
  EXPECT_EQ(phones, (std::vector<std::string>{"pau", "g", "ow", "f", "ax", "r", "d", "t", "eh", "n", "m",
                                              "iy", "t", "er", "z", "pau"}));
  try {
    a.align(audio.data(), static_cast<int64_t>(audio.size()), "go forwrd ten meters", 1,
            {{"forwrd", {"pau"}}});
    ADD_FAILURE() << "a word of no phones aligned";
  } catch (const miketalk::Error& e) {
    EXPECT_EQ(
        std::string(e.what()),
        "the pronunciation dictionary lacks 'forwrd' (and Festival's lexicon and letter-to-sound rules give "
        "no phones); spell the word(s) out or use a label file");
  }
}

TEST(SphinxAligner, ModelPhones) {
  using V = std::vector<std::string>;
  EXPECT_EQ(miketalk::SphinxAligner::modelPhones("aa"), V{"AA"});
  EXPECT_EQ(miketalk::SphinxAligner::modelPhones("ax"), V{"AH"});
  EXPECT_EQ(miketalk::SphinxAligner::modelPhones("axr"), V{"ER"});
  EXPECT_EQ(miketalk::SphinxAligner::modelPhones("el"), (V{"AH", "L"}));
  EXPECT_EQ(miketalk::SphinxAligner::modelPhones("pau"), V{});
  EXPECT_EQ(miketalk::SphinxAligner::modelPhones("h#"), V{});
}

TEST(SphinxAligner, AccentedSpellingsOfDictionaryWords) {
  miketalk::SphinxAligner a(16000);
  EXPECT_EQ(a.pronunciation("caf\xc3\xa9"), (std::vector<std::string>{"k", "ah", "f", "ey"}));
  EXPECT_TRUE(a.pronunciation("\xe6\x97\xa5\xe6\x9c\xac").empty());
}

}  // namespace

namespace {

TEST(SphinxAligner, ScoringItsOwnTimelineGivesItsOwnConfidence) {
  // scoreTimeline (the DTW aligner's confidence) is the same measure as
  // align()'s, read from the timeline's ns instead of the decoder's frames:
  // on PocketSphinx's own alignment it gives the same figures (its phone
  // times are whole 10 ms frames, so the frames are the same).
  const std::vector<int16_t> audio = goForward();
  miketalk::SphinxAligner a(16000);
  miketalk::SphinxAlignment r =
      a.align(audio.data(), static_cast<int64_t>(audio.size()), "go forward ten meters", 0);
  std::vector<double> words;
  EXPECT_DOUBLE_EQ(a.scoreTimeline(audio.data(), static_cast<int64_t>(audio.size()), r.timeline, &words),
                   r.confidence);
  ASSERT_EQ(words.size(), r.word_confidence.size());
  for (size_t i = 0; i < words.size(); ++i) EXPECT_DOUBLE_EQ(words[i], r.word_confidence[i]) << i;
}

}  // namespace
