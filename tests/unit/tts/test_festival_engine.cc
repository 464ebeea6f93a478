// SPDX-License-Identifier: LGPL-2.1-or-later
// FestivalEngine against Festival itself: the voices this machine installs
// (scripts/debian-packages.txt: festvox-kallpc16k, festvox-us-slt-hts).
// Most tests use kal_diphone, the faster voice (about 50x real time).
#include <gtest/gtest.h>

#include <glib.h>
#include <glib/gstdio.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <fstream>
#include <set>
#include <string>
#include <vector>

#include "common/data_dir.h"
#include "common/error.h"
#include "phones/phone_map.h"
#include "tts/festival_engine.h"

using miketalk::Error;
using miketalk::FestivalEngine;
using miketalk::SynthesisJob;
using miketalk::SynthesisRequest;
using miketalk::SynthesizedUtterance;
using miketalk::TimedAccent;
using miketalk::TimedWord;
using miketalk::UtteranceTimeline;

namespace {

struct JobRun {
  std::vector<SynthesizedUtterance> utterances;
  std::vector<std::string> warnings;
  SynthesisJob::Next last = SynthesisJob::Next::kEnd;
};

JobRun runAll(const std::string& text, const std::string& voice = "kal_diphone", double rate = 1.0,
              uint64_t skip = 0) {
  SynthesisRequest request;
  request.text = text;
  request.voice = voice;
  request.rate = rate;
  request.skip_utterances = skip;
  std::shared_ptr<SynthesisJob> job = FestivalEngine::instance().submit(request);
  JobRun run;
  for (;;) {
    SynthesizedUtterance u;
    run.last = job->next(&u);
    for (std::string& w : job->takeWarnings()) run.warnings.push_back(w);
    if (run.last != SynthesisJob::Next::kUtterance) break;
    run.utterances.push_back(std::move(u));
  }
  return run;
}

std::vector<std::string> wordsOf(const JobRun& run) {
  std::vector<std::string> words;
  for (const SynthesizedUtterance& u : run.utterances)
    for (const miketalk::TimedWord& w : u.timeline.words) words.push_back(w.text);
  return words;
}

std::vector<int16_t> allSamples(const JobRun& run) {
  std::vector<int16_t> all;
  for (const SynthesizedUtterance& u : run.utterances)
    all.insert(all.end(), u.samples.begin(), u.samples.end());
  return all;
}

void expectExactCoverage(const SynthesizedUtterance& u) {
  const miketalk::UtteranceTimeline& t = u.timeline;
  ASSERT_EQ(t.samples, static_cast<int64_t>(u.samples.size()));
  ASSERT_FALSE(t.phones.empty());
  EXPECT_EQ(t.phones.front().start_ns, 0);
  for (size_t i = 1; i < t.phones.size(); ++i) EXPECT_EQ(t.phones[i].start_ns, t.phones[i - 1].end_ns);
  for (const miketalk::TimedPhone& p : t.phones) {
    EXPECT_LE(p.start_ns, p.end_ns);
    // Every boundary is a sample boundary.
    int64_t sample = (static_cast<__int128>(p.end_ns) * t.sample_rate + 999999999) / 1000000000;
    EXPECT_EQ(p.end_ns, static_cast<int64_t>((static_cast<__int128>(sample) * 1000000000) / t.sample_rate));
  }
  EXPECT_EQ(t.phones.back().end_ns, t.duration_ns());
}

std::string uniqueTempPath(const char* stem) {
  gchar* dir = g_dir_make_tmp("miketalk-tts-XXXXXX", nullptr);
  std::string path = std::string(dir) + "/" + stem;
  g_free(dir);
  return path;
}

// Samples of a WAV file Festival's text2wave wrote (16-bit mono PCM).
std::vector<int16_t> readWav(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  size_t pos = 12;
  while (pos + 8 <= bytes.size()) {
    uint32_t size = 0;
    std::memcpy(&size, bytes.data() + pos + 4, 4);
    if (bytes.compare(pos, 4, "data") == 0) {
      std::vector<int16_t> samples(std::min<size_t>(size, bytes.size() - pos - 8) / 2);
      std::memcpy(samples.data(), bytes.data() + pos + 8, samples.size() * 2);
      return samples;
    }
    pos += 8 + size;
  }
  return {};
}

// What Festival's own text-to-speech (text2wave: tts_file, its chunking and
// hooks) makes of `text`; test-only command with fixed arguments.
std::vector<int16_t> text2wave(const std::string& text, const std::string& voice) {
  std::string dir = uniqueTempPath("");
  std::string in = dir + "in.txt", out = dir + "out.wav";
  g_file_set_contents(in.c_str(), text.data(), static_cast<gssize>(text.size()), nullptr);
  std::string eval = "(voice_" + voice + ")";
  const gchar* argv[] = {"text2wave", "-eval", eval.c_str(), in.c_str(), "-o", out.c_str(), nullptr};
  gint status = -1;
  EXPECT_TRUE(g_spawn_sync(
      nullptr, const_cast<gchar**>(argv), nullptr,
      static_cast<GSpawnFlags>(G_SPAWN_SEARCH_PATH | G_SPAWN_STDOUT_TO_DEV_NULL | G_SPAWN_STDERR_TO_DEV_NULL),
      nullptr, nullptr, nullptr, nullptr, &status, nullptr));
  EXPECT_EQ(status, 0);
  std::vector<int16_t> samples = readWav(out);
  g_remove(in.c_str());
  g_remove(out.c_str());
  g_rmdir(dir.c_str());
  return samples;
}

}  // namespace

TEST(FestivalEngine, ListsTheInstalledVoicesAndPicksTheUsHtsVoice) {
  std::vector<std::string> voices = FestivalEngine::instance().voices();
  EXPECT_NE(std::find(voices.begin(), voices.end(), "kal_diphone"), voices.end());
  EXPECT_NE(std::find(voices.begin(), voices.end(), "cmu_us_slt_arctic_hts"), voices.end());
  EXPECT_EQ(FestivalEngine::instance().defaultVoice(), "cmu_us_slt_arctic_hts");
}

TEST(FestivalEngine, RefusesUnknownAndSchemeVoiceNamesListingTheInstalledOnes) {
  auto message = [](const std::string& voice) {
    try {
      FestivalEngine::instance().checkVoice(voice);
    } catch (const Error& e) {
      return std::string(e.what());
    }
    return std::string("(no error)");
  };
  EXPECT_EQ(
      message("nope"),
      "Unknown voice \"nope\". Installed voices: cmu_us_slt_arctic_hts, kal_diphone. Set the voice to one "
      "of them.");
  EXPECT_EQ(
      message("kal_diphone) (system \"touch /tmp/x\")"),
      "Unknown voice \"kal_diphone) (system \"touch /tmp/x\")\". Installed voices: cmu_us_slt_arctic_hts, "
      "kal_diphone. Set the voice to one of them.");
  EXPECT_EQ(message("kal_diphone"), "(no error)");
  SynthesisRequest request{"Hello.", "voice_kal_diphone", 1.0, 0};
  EXPECT_THROW(FestivalEngine::instance().submit(request), Error);
}

TEST(FestivalEngine, RefusesRatesOutsideTheRangeWithTheRange) {
  auto message = [](double rate) {
    try {
      FestivalEngine::checkRate(rate);
    } catch (const Error& e) {
      return e.describe();
    }
    return std::string("(no error)");
  };
  EXPECT_EQ(message(5),
            "rate: Speaking rate 5 is out of range; use a factor from 0.25 to 4 (1 is the voice's own).");
  EXPECT_EQ(message(0.1),
            "rate: Speaking rate 0.1 is out of range; use a factor from 0.25 to 4 (1 is the voice's own).");
  EXPECT_EQ(message(std::nan("")),
            "rate: Speaking rate nan is out of range; use a factor from 0.25 to 4 (1 is the voice's own).");
  EXPECT_EQ(message(0.25), "(no error)");
  EXPECT_EQ(message(4), "(no error)");
}

TEST(FestivalEngine, HelloWorldHasItsPhonesAndWordsCoveringTheAudioExactly) {
  JobRun run = runAll("Hello world.");
  ASSERT_EQ(run.last, SynthesisJob::Next::kEnd);
  ASSERT_EQ(run.utterances.size(), 1u);
  const SynthesizedUtterance& u = run.utterances[0];
  EXPECT_EQ(u.timeline.id, 0u);
  EXPECT_EQ(u.timeline.sample_rate, 16000);
  EXPECT_EQ(u.timeline.voice, "kal_diphone");
  EXPECT_EQ(u.timeline.phone_set, "radio");
  std::vector<std::string> phones;
  for (const auto& p : u.timeline.phones) phones.push_back(p.name);
  EXPECT_EQ(phones, (std::vector<std::string>{"pau", "hh", "ax", "l", "ow", "w", "er", "l", "d", "pau"}));
  EXPECT_EQ(wordsOf(run), (std::vector<std::string>{"Hello", "world"}));
  // "hello" runs from hh to ow, "world" from w to d.
  EXPECT_EQ(u.timeline.words[0].start_ns, u.timeline.phones[1].start_ns);
  EXPECT_EQ(u.timeline.words[0].end_ns, u.timeline.phones[4].end_ns);
  EXPECT_EQ(u.timeline.words[1].start_ns, u.timeline.phones[5].start_ns);
  EXPECT_EQ(u.timeline.words[1].end_ns, u.timeline.phones[8].end_ns);
  expectExactCoverage(u);
}

TEST(FestivalEngine, AccentsAreFestivalsIntonationRelation) {
  // Festival's own tobi_accent feature for kal_diphone on this text accents
  // the syllables of "I", the first of "really" and "you" (H*); "apples"
  // carries only a boundary tone.
  JobRun run = runAll("I really like green apples, and you?");
  ASSERT_EQ(run.utterances.size(), 1u);
  const UtteranceTimeline& t = run.utterances[0].timeline;
  ASSERT_EQ(t.accents.size(), 3u);
  EXPECT_EQ(t.accents[0].word, 0);
  EXPECT_EQ(t.accents[1].word, 1);
  EXPECT_EQ(t.accents[2].word, 6);
  for (const TimedAccent& a : t.accents) {
    EXPECT_EQ(a.label, "H*");
    const TimedWord& w = t.words[static_cast<size_t>(a.word)];
    EXPECT_GE(a.start_ns, w.start_ns);
    EXPECT_LE(a.end_ns, w.end_ns);
    EXPECT_LT(a.start_ns, a.end_ns);
  }
  EXPECT_EQ(t.accents[1].start_ns, t.words[1].start_ns);  // "really": its first syllable
  EXPECT_LT(t.accents[1].end_ns, t.words[1].end_ns);
}

TEST(FestivalEngine, MatchesFestivalsOwnTextToSpeechSampleForSample) {
  // Several utterances and a paragraph break; over 4 KiB so that the text is
  // fed to the chunker in more than one piece.
  std::string text;
  for (int i = 0; i < 80; ++i)
    text += "The quick brown fox jumps over the lazy dog number " + std::to_string(i) + ". ";
  text += "\n\nA new paragraph begins here without a full stop";
  ASSERT_GT(text.size(), 4096u);
  JobRun run = runAll(text);
  ASSERT_EQ(run.last, SynthesisJob::Next::kEnd);
  EXPECT_EQ(run.utterances.size(), 81u);
  for (size_t i = 0; i < run.utterances.size(); ++i) {
    EXPECT_EQ(run.utterances[i].timeline.id, i);
    expectExactCoverage(run.utterances[i]);
  }
  std::vector<int16_t> ours = allSamples(run);
  std::vector<int16_t> festival = text2wave(text, "kal_diphone");
  ASSERT_EQ(ours.size(), festival.size());
  EXPECT_TRUE(ours == festival);
}

TEST(FestivalEngine, HtsVoiceMatchesFestivalAndHasPhonesOnItsSamples) {
  JobRun run = runAll("Hello world.", "cmu_us_slt_arctic_hts");
  ASSERT_EQ(run.utterances.size(), 1u);
  EXPECT_EQ(run.utterances[0].timeline.sample_rate, 32000);
  EXPECT_EQ(run.utterances[0].timeline.phone_set, "radio");
  expectExactCoverage(run.utterances[0]);
  EXPECT_TRUE(allSamples(run) == text2wave("Hello world.", "cmu_us_slt_arctic_hts"));
}

TEST(FestivalEngine, SchemeInTheTextIsSpokenNeverEvaluated) {
  const std::string marker = uniqueTempPath("pwned");
  const std::vector<std::string> texts = {
      "\") (system \"touch " + marker + "\") (\"",
      "(system \"touch " + marker + "\")",
      "\")) (system \"touch " + marker + "\") ((\"",
      "\\\") (system \\\"touch " + marker + "\\\") (\\\"",
      "'(system \"touch " + marker + "\") `(system \"touch " + marker + "\")",
      std::string("\0(system \"touch ", 17) + marker + "\")",
      "(((((((( \"\"\"\" )))) \\\\ ;; #t #f",
      "(set! voice_kal_diphone nil) (quit)",
  };
  for (const std::string& text : texts) {
    JobRun run = runAll(text);
    EXPECT_EQ(run.last, SynthesisJob::Next::kEnd) << text;
    EXPECT_FALSE(g_file_test(marker.c_str(), G_FILE_TEST_EXISTS)) << text;
    std::vector<std::string> words = wordsOf(run);
    if (text.find("system") != std::string::npos) {
      EXPECT_NE(std::find(words.begin(), words.end(), "system"), words.end()) << text;
    }
  }
  // The engine still works (nothing was redefined).
  EXPECT_EQ(wordsOf(runAll("Still fine.")), (std::vector<std::string>{"Still", "fine"}));
  EXPECT_FALSE(g_file_test(marker.c_str(), G_FILE_TEST_EXISTS));
}

TEST(FestivalEngine, EmptyAndWhitespaceTextEndWithoutUtterancesOrWarnings) {
  for (const std::string text : {"", " ", "\n\n\t  \r\n"}) {
    JobRun run = runAll(text);
    EXPECT_EQ(run.last, SynthesisJob::Next::kEnd);
    EXPECT_TRUE(run.utterances.empty());
    EXPECT_TRUE(run.warnings.empty());
  }
}

TEST(FestivalEngine, InvalidUtf8IsReportedAndTheValidPartSpoken) {
  JobRun run = runAll("Hello \xff\xfe world.");
  ASSERT_EQ(run.warnings.size(), 1u);
  EXPECT_EQ(
      run.warnings[0],
      "The text is not valid UTF-8: 2 invalid byte(s), the first at byte 6; they were replaced by spaces and "
      "the rest is spoken. Pass UTF-8 text.");
  EXPECT_EQ(wordsOf(run), (std::vector<std::string>{"Hello", "world"}));
}

TEST(FestivalEngine, NulIsASpace) {
  JobRun run = runAll(std::string("Hello\0world.", 12));
  EXPECT_EQ(wordsOf(run), (std::vector<std::string>{"Hello", "world"}));
}

TEST(FestivalEngine, RateScalesTheDuration) {
  for (const char* voice : {"kal_diphone", "cmu_us_slt_arctic_hts"}) {
    const std::string text = "This sentence is spoken at three different rates.";
    double normal = static_cast<double>(allSamples(runAll(text, voice, 1.0)).size());
    double fast = static_cast<double>(allSamples(runAll(text, voice, 2.0)).size());
    double slow = static_cast<double>(allSamples(runAll(text, voice, 0.5)).size());
    // Pauses and diphone joins do not scale exactly: within 15%.
    EXPECT_NEAR(fast / normal, 0.5, 0.075) << voice;
    EXPECT_NEAR(slow / normal, 2.0, 0.3) << voice;
  }
}

TEST(FestivalEngine, SkippingUtterancesGivesTheSameLaterUtterances) {
  const std::string text = "First sentence here. Second sentence here. Third and last sentence.";
  JobRun all = runAll(text);
  JobRun skipped = runAll(text, "kal_diphone", 1.0, 1);
  ASSERT_EQ(all.utterances.size(), 3u);
  ASSERT_EQ(skipped.utterances.size(), 2u);
  for (size_t i = 0; i < 2; ++i) {
    EXPECT_EQ(skipped.utterances[i].timeline.id, i + 1);
    EXPECT_TRUE(skipped.utterances[i].samples == all.utterances[i + 1].samples);
    EXPECT_EQ(skipped.utterances[i].timeline.phones.size(), all.utterances[i + 1].timeline.phones.size());
  }
}

TEST(FestivalEngine, LongTextStreamsAndCancellingItFreesTheWorker) {
  std::string text;
  while (text.size() < (1u << 20)) text += "This is a long text that nobody will ever listen to the end of. ";
  SynthesisRequest big{text, "kal_diphone", 1.0, 0};
  std::shared_ptr<SynthesisJob> job = FestivalEngine::instance().submit(big);
  SynthesizedUtterance u;
  ASSERT_EQ(job->next(&u), SynthesisJob::Next::kUtterance);  // the first utterance comes before the text ends
  EXPECT_EQ(u.timeline.id, 0u);
  EXPECT_FALSE(job->totalSamples().has_value());
  job->cancel();
  EXPECT_EQ(job->next(&u), SynthesisJob::Next::kEnd);
  // The worker is free: a new request completes (it would wait hours behind
  // the cancelled one otherwise).
  EXPECT_EQ(wordsOf(runAll("Next.")), (std::vector<std::string>{"Next"}));
}

TEST(FestivalEngine, InterruptWakesAWaitingCallerWithoutLosingTheJob) {
  SynthesisRequest request{"The first sentence is here. The second sentence is here.", "kal_diphone", 1.0, 0};
  std::shared_ptr<SynthesisJob> job = FestivalEngine::instance().submit(request);
  job->interrupt();
  SynthesizedUtterance u;
  EXPECT_EQ(job->next(&u), SynthesisJob::Next::kInterrupted);
  job->resume();
  EXPECT_EQ(job->next(&u), SynthesisJob::Next::kUtterance);
  EXPECT_EQ(u.timeline.words[1].text, "first");
  EXPECT_EQ(job->next(&u), SynthesisJob::Next::kUtterance);
  EXPECT_EQ(u.timeline.words[1].text, "second");
  EXPECT_EQ(job->next(&u), SynthesisJob::Next::kEnd);
  EXPECT_EQ(job->totalSamples().value_or(-1) > 0, true);
}

TEST(FestivalEngine, EveryPhoneOfEachVoicesPhoneSetMapsToAViseme) {
  miketalk::PhoneMap map = miketalk::PhoneMap::load(miketalk::phoneMapPath("radio"));
  for (const std::string& voice : FestivalEngine::instance().voices()) {
    std::string set;
    std::vector<std::string> phones = FestivalEngine::instance().phoneSetPhones(voice, &set);
    EXPECT_EQ(set, map.phoneSet()) << voice;
    EXPECT_EQ(phones.size(), 50u) << voice;
    EXPECT_EQ(map.unmappedPhones(phones), std::vector<std::string>()) << voice;
    // The lib's copy of the radio set is Festival's.
    EXPECT_EQ(std::set<std::string>(phones.begin(), phones.end()),
              std::set<std::string>(miketalk::PhoneMap::radioPhones().begin(),
                                    miketalk::PhoneMap::radioPhones().end()))
        << voice;
  }
}

TEST(FestivalEngine, PronunciationsComeFromTheLexiconAndLetterToSoundRules) {
  using V = std::vector<std::string>;
  auto& engine = miketalk::FestivalEngine::instance();
  // "hello" from the CMU lexicon, "forwrd" from the letter-to-sound rules,
  // Scheme as a word (data, never evaluated), and a word Festival cannot say.
  std::vector<V> got =
      engine.pronunciations("kal_diphone", {"hello", "forwrd", "(quit)", "\xe6\x97\xa5\xe6\x9c\xac"});
  ASSERT_EQ(got.size(), 4u);
  EXPECT_EQ(got[0], (V{"hh", "ax", "l", "ow"}));
  EXPECT_EQ(got[1], (V{"f", "ao", "er", "d"}));
  EXPECT_TRUE(got[2].empty());  // no phones for the brackets; and Festival did not quit:
  EXPECT_EQ(engine.pronunciations("kal_diphone", {"hello"})[0], (V{"hh", "ax", "l", "ow"}));
  EXPECT_TRUE(got[3].empty());
  EXPECT_THROW(engine.pronunciations("no_such_voice", {"hello"}), miketalk::Error);
}
