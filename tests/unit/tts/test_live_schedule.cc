// SPDX-License-Identifier: LGPL-2.1-or-later
// LiveSchedule (the live festivalsrc's scheduling) on a fake clock, with
// scripted synthesis jobs: every PTS, offset, id, notice time and the clock
// time at which each text was submitted, exactly. No sleeps, no Festival.
#include <gtest/gtest.h>

#include <map>
#include <memory>
#include <string>
#include <vector>

#include "common/error.h"
#include "tts/live_schedule.h"

using miketalk::LiveBuffer;
using miketalk::LiveNotice;
using miketalk::LiveQueue;
using miketalk::LiveSchedule;
using miketalk::LiveScheduleConfig;
using miketalk::LiveStep;
using miketalk::LiveWarning;
using miketalk::SynthesisJob;
using miketalk::SynthesizedUtterance;

namespace {

constexpr int kRate = 16000;             // kal_diphone's: a sample is 62 500 ns
constexpr int64_t kSample = 62500;       // ns
constexpr int64_t kMs = 1000000;         // ns
constexpr int64_t kOrigin = 1000 * kMs;  // running time of stream sample 0
constexpr int64_t kLatency = 100 * kMs;
constexpr int64_t kBlock = 320;  // 20 ms at 16 kHz

// An utterance of Festival's shape: a leading pause of `pause` samples, then
// one phone over `speech` samples; sample i holds (i % 1000) + 1, so the
// samples that go out tell where in the utterance they came from.
SynthesizedUtterance utterance(int64_t pause, int64_t speech, int rate = kRate) {
  SynthesizedUtterance u;
  u.timeline.sample_rate = rate;
  u.timeline.samples = pause + speech;
  u.timeline.voice = "kal_diphone";
  u.timeline.phone_set = "radio";
  const int64_t split = miketalk::samplesToNs(pause, rate);
  u.timeline.phones = {{"pau", 0, split}, {"hh", split, u.timeline.duration_ns()}};
  u.timeline.words = {{"hi", split, u.timeline.duration_ns()}};
  for (int64_t i = 0; i < pause + speech; ++i) u.samples.push_back(static_cast<int16_t>(i % 1000 + 1));
  return u;
}

// What Festival does with one text, in fake-clock time after its submit.
struct Script {
  std::vector<std::pair<int64_t, SynthesizedUtterance>> utterances;  // (ready after, utterance)
  int64_t ends_after = 0;             // kEnd (or kError) once this long after the submit and all utterances
  std::string error;                  // kError with this
  std::vector<std::string> warnings;  // given with the first poll
};

struct FakeFestival {
  int64_t now = 0;  // the fake pipeline clock, in running time
  std::map<std::string, Script> scripts;
  std::vector<std::pair<std::string, int64_t>> submitted;  // (text, clock at submit)
  std::vector<std::string> cancelled;                      // texts whose job was cancelled
};

class ScriptedJob : public miketalk::LiveJob {
 public:
  ScriptedJob(FakeFestival* f, std::string text, Script script)
      : f_(f), text_(std::move(text)), script_(std::move(script)), at_(f->now) {}

  SynthesisJob::Next poll(SynthesizedUtterance* out) override {
    if (cancelled_) return SynthesisJob::Next::kEnd;
    if (next_ < script_.utterances.size()) {
      if (f_->now < at_ + script_.utterances[next_].first) return SynthesisJob::Next::kPending;
      *out = script_.utterances[next_++].second;
      return SynthesisJob::Next::kUtterance;
    }
    if (f_->now < at_ + script_.ends_after) return SynthesisJob::Next::kPending;
    return script_.error.empty() ? SynthesisJob::Next::kEnd : SynthesisJob::Next::kError;
  }
  void cancel() override {
    if (!cancelled_) f_->cancelled.push_back(text_);
    cancelled_ = true;
  }
  bool cancelled() const override { return cancelled_; }
  std::vector<std::string> takeWarnings() override { return std::move(script_.warnings); }
  std::string error() const override { return next_ >= script_.utterances.size() ? script_.error : ""; }

 private:
  FakeFestival* f_;
  std::string text_;
  Script script_;
  int64_t at_;  // clock at submit
  size_t next_ = 0;
  bool cancelled_ = false;
};

class LiveScheduleTest : public ::testing::Test {
 protected:
  LiveScheduleTest() {
    LiveScheduleConfig config;
    config.sample_rate = kRate;
    config.voice = "kal_diphone";
    config.phone_set = "radio";
    schedule = std::make_unique<LiveSchedule>(config, &queue, [this](const std::string& text) {
      auto it = festival.scripts.find(text);
      if (it == festival.scripts.end()) throw miketalk::Error("No voice for \"" + text + "\".");
      festival.submitted.push_back({text, festival.now});
      return std::make_unique<ScriptedJob>(&festival, text, it->second);
    });
    schedule->setOrigin(kOrigin);
  }

  // What festivalsrc's create() does: wait on the clock for nextPts() plus
  // the latency unless speech is ready, then decide the buffer.
  LiveStep step() {
    if (!schedule->speaking()) festival.now = std::max(festival.now, schedule->nextPts() + kLatency);
    LiveStep s = schedule->next(kLatency);
    EXPECT_TRUE(s.error.empty()) << s.error;
    EXPECT_TRUE(s.buffer.has_value());
    return s;
  }

  // Steps while the buffers are silence; returns the first speech step.
  LiveStep stepToSpeech(int max_steps = 1000) {
    for (int i = 0; i < max_steps; ++i) {
      LiveStep s = step();
      if (s.buffer && s.buffer->data) return s;
    }
    ADD_FAILURE() << "no speech in " << max_steps << " buffers";
    return {};
  }

  FakeFestival festival;
  LiveQueue queue;
  std::unique_ptr<LiveSchedule> schedule;
};

int64_t ptsOf(int64_t offset) { return kOrigin + offset * kSample; }

void expectSilence(const LiveStep& s, int64_t offset, int64_t samples, uint64_t id) {
  ASSERT_TRUE(s.buffer);
  const LiveBuffer& b = *s.buffer;
  EXPECT_EQ(b.data, nullptr);
  EXPECT_EQ(b.offset, offset);
  EXPECT_EQ(b.samples, samples);
  EXPECT_EQ(b.pts_ns, ptsOf(offset));
  EXPECT_EQ(b.duration_ns, samples * kSample);
  ASSERT_TRUE(b.timeline);
  EXPECT_EQ(b.timeline->id, id);
  EXPECT_EQ(b.timeline->samples, samples);
  EXPECT_EQ(b.timeline->sample_rate, kRate);
  EXPECT_EQ(b.timeline->voice, "kal_diphone");
  EXPECT_EQ(b.timeline->phone_set, "radio");
  ASSERT_EQ(b.timeline->phones.size(), 1u);
  EXPECT_EQ(b.timeline->phones[0].name, "pau");
  EXPECT_EQ(b.timeline->phones[0].start_ns, 0);
  EXPECT_EQ(b.timeline->phones[0].end_ns, samples * kSample);
  EXPECT_TRUE(b.timeline->words.empty());
}

}  // namespace

TEST_F(LiveScheduleTest, NothingToSayIsSilenceDecidedAtItsPtsPlusTheLatencyEachWithItsOwnTimeline) {
  for (int64_t k = 0; k < 3; ++k) {
    LiveStep s = step();
    EXPECT_EQ(festival.now, kOrigin + k * 20 * kMs + kLatency);
    expectSilence(s, k * kBlock, kBlock, static_cast<uint64_t>(k));
    EXPECT_TRUE(s.notices.empty());
    EXPECT_TRUE(s.warnings.empty());
  }
  EXPECT_EQ(schedule->nextOffset(), 3 * kBlock);
  EXPECT_EQ(schedule->nextPts(), kOrigin + 60 * kMs);
}

TEST_F(LiveScheduleTest,
       SpeechStartsAtTheFirstUndecidedSampleWithItsLeadingPauseCutAndGoesOutAheadOfTheClock) {
  for (int i = 0; i < 5; ++i) step();  // silence 0..1599
  EXPECT_EQ(festival.now, kOrigin + 80 * kMs + kLatency);
  // 200 ms of leading pause, 100 ms of speech; Festival needs 10 ms.
  festival.scripts["Hello."] = {{{10 * kMs, utterance(3200, 1600)}}, 0, "", {}};
  EXPECT_EQ(queue.push("Hello."), 1u);

  // Taken at the next decision (clock 1.2 s); not made yet: silence.
  LiveStep s = step();
  ASSERT_EQ(festival.submitted.size(), 1u);
  EXPECT_EQ(festival.submitted[0].second, kOrigin + 100 * kMs + kLatency);
  expectSilence(s, 1600, kBlock, 5);
  EXPECT_EQ(queue.pending(), 1u);  // in hand

  // Made by the next decision: it starts at stream sample 1920.
  s = step();
  EXPECT_EQ(festival.now, kOrigin + 120 * kMs + kLatency);
  ASSERT_TRUE(s.buffer);
  EXPECT_EQ(s.buffer->offset, 1920);
  EXPECT_EQ(s.buffer->pts_ns, ptsOf(1920));
  EXPECT_EQ(s.buffer->samples, kBlock);
  EXPECT_EQ(s.buffer->speak_id, 1u);
  ASSERT_EQ(s.notices.size(), 1u);
  EXPECT_EQ(s.notices[0].kind, LiveNotice::Kind::kSpeakStart);
  EXPECT_EQ(s.notices[0].id, 1u);
  EXPECT_EQ(s.notices[0].running_time_ns, ptsOf(1920));
  // The timeline: the pause cut to 20 ms (320 samples), every boundary moved.
  ASSERT_TRUE(s.buffer->timeline);
  const miketalk::UtteranceTimeline& t = *s.buffer->timeline;
  EXPECT_EQ(t.id, 6u);
  EXPECT_EQ(t.samples, 320 + 1600);
  ASSERT_EQ(t.phones.size(), 2u);
  EXPECT_EQ(t.phones[0].end_ns, 20 * kMs);
  EXPECT_EQ(t.phones[1].start_ns, 20 * kMs);
  EXPECT_EQ(t.phones[1].end_ns, 120 * kMs);
  ASSERT_EQ(t.words.size(), 1u);
  EXPECT_EQ(t.words[0].start_ns, 20 * kMs);
  // The samples are the utterance's from sample 2880 on (3200 - 320 cut).
  EXPECT_EQ(s.buffer->data[0], static_cast<int16_t>(2880 % 1000 + 1));
  EXPECT_EQ(s.buffer->data[319], static_cast<int16_t>(3199 % 1000 + 1));

  // The other five buffers follow at once: the clock does not move.
  const int64_t clock = festival.now;
  for (int64_t k = 1; k < 6; ++k) {
    EXPECT_TRUE(schedule->speaking());
    s = step();
    EXPECT_EQ(festival.now, clock);
    ASSERT_TRUE(s.buffer);
    EXPECT_EQ(s.buffer->offset, 1920 + k * kBlock);
    EXPECT_EQ(s.buffer->pts_ns, ptsOf(1920 + k * kBlock));
    EXPECT_FALSE(s.buffer->timeline);
    EXPECT_EQ(s.buffer->data[0], static_cast<int16_t>((2880 + k * kBlock) % 1000 + 1));
    EXPECT_TRUE(s.notices.empty());
  }
  EXPECT_FALSE(schedule->speaking());

  // Then the text ends: its speak-end at the end of its last sample, and
  // silence again, decided on the clock.
  s = step();
  EXPECT_EQ(festival.now, ptsOf(3840) + kLatency);
  expectSilence(s, 3840, kBlock, 7);
  ASSERT_EQ(s.notices.size(), 1u);
  EXPECT_EQ(s.notices[0].kind, LiveNotice::Kind::kSpeakEnd);
  EXPECT_EQ(s.notices[0].id, 1u);
  EXPECT_EQ(s.notices[0].running_time_ns, ptsOf(3840));
  EXPECT_FALSE(s.notices[0].cancelled);
  EXPECT_EQ(queue.pending(), 0u);
  EXPECT_TRUE(s.warnings.empty());
}

TEST_F(LiveScheduleTest, TimedTextStartsOnTheFirstSampleNotBeforeItsTimeWhenFestivalMakesItInTheBudget) {
  // Due at 1.500030 s: between stream samples 8000 (1.5 s) and 8001.
  const int64_t at = kOrigin + 500 * kMs + 30000;
  festival.scripts["Timed."] = {{{50 * kMs, utterance(0, 1000)}}, 0, "", {}};
  EXPECT_EQ(queue.push("Timed.", at), 1u);
  LiveStep s;
  for (int64_t k = 0; k < 25; ++k) {  // full silence blocks up to sample 8000
    s = step();
    expectSilence(s, k * kBlock, kBlock, static_cast<uint64_t>(k));
  }
  // Taken when it came within latency + one block of the next buffer: at
  // the decision of the buffer at 1.40 s (1.40 + 0.12 >= 1.50003).
  ASSERT_EQ(festival.submitted.size(), 1u);
  EXPECT_EQ(festival.submitted[0].second, kOrigin + 400 * kMs + kLatency);
  // One sample of silence, cut short to the due sample.
  s = step();
  expectSilence(s, 8000, 1, 25);
  s = step();
  ASSERT_TRUE(s.buffer && s.buffer->data);
  EXPECT_EQ(s.buffer->offset, 8001);
  EXPECT_EQ(s.buffer->pts_ns, kOrigin + 8001 * kSample);
  EXPECT_GE(s.buffer->pts_ns, at);
  EXPECT_LT(s.buffer->pts_ns - kSample, at);
  ASSERT_EQ(s.notices.size(), 1u);
  EXPECT_EQ(s.notices[0].running_time_ns, kOrigin + 8001 * kSample);
  EXPECT_TRUE(s.warnings.empty());
  EXPECT_EQ(s.buffer->timeline->id, 26u);
}

TEST_F(LiveScheduleTest, TimedTextFestivalMakesLateStartsWhenMadeWithTheLateWarning) {
  const int64_t at = kOrigin + 500 * kMs + 30000;
  festival.scripts["Slow."] = {{{300 * kMs, utterance(0, 1000)}}, 0, "", {}};
  queue.push("Slow.", at);
  LiveStep s = stepToSpeech();
  // Submitted at clock 1.5 s, made at 1.8 s: the first buffer decided at or
  // after 1.8 s is the one at 1.7000625 s (one sample, then 10 blocks on).
  EXPECT_EQ(festival.submitted[0].second, kOrigin + 500 * kMs);
  ASSERT_TRUE(s.buffer);
  EXPECT_EQ(s.buffer->offset, 8001 + 10 * kBlock);
  EXPECT_EQ(s.buffer->pts_ns, kOrigin + (8001 + 10 * kBlock) * kSample);
  ASSERT_EQ(s.warnings.size(), 1u);
  EXPECT_EQ(s.warnings[0].kind, LiveWarning::Kind::kLate);
  EXPECT_EQ(s.warnings[0].id, 1u);
  EXPECT_EQ(s.warnings[0].due_ns, at);
  EXPECT_EQ(s.warnings[0].start_ns, s.buffer->pts_ns);
}

TEST_F(LiveScheduleTest, TimedTextInTheFutureHoldsTheTextsBehindIt) {
  festival.scripts["Later."] = {{{0, utterance(0, 320)}}, 0, "", {}};
  festival.scripts["Now."] = {{{0, utterance(0, 320)}}, 0, "", {}};
  queue.push("Later.", kOrigin + 200 * kMs);
  queue.push("Now.");
  LiveStep s = stepToSpeech();
  EXPECT_EQ(s.buffer->offset, 3200);  // 200 ms: on the block grid
  EXPECT_EQ(s.buffer->speak_id, 1u);
  s = step();
  // "Now." was taken while "Later." spoke, and follows it with no gap.
  ASSERT_EQ(festival.submitted.size(), 2u);
  EXPECT_EQ(festival.submitted[1].first, "Now.");
  ASSERT_TRUE(s.buffer && s.buffer->data);
  EXPECT_EQ(s.buffer->offset, 3520);
  EXPECT_EQ(s.buffer->speak_id, 2u);
  ASSERT_EQ(s.notices.size(), 2u);
  EXPECT_EQ(s.notices[0].kind, LiveNotice::Kind::kSpeakEnd);
  EXPECT_EQ(s.notices[0].id, 1u);
  EXPECT_EQ(s.notices[0].running_time_ns, ptsOf(3520));
  EXPECT_EQ(s.notices[1].kind, LiveNotice::Kind::kSpeakStart);
  EXPECT_EQ(s.notices[1].id, 2u);
  EXPECT_EQ(s.notices[1].running_time_ns, ptsOf(3520));
}

TEST_F(LiveScheduleTest, TheNextTextSynthesisesWhileOneSpeaksAndFollowsItWithoutSilence) {
  // Two utterances for the first text, the second made 150 ms after submit.
  festival.scripts["One. Two."] = {{{0, utterance(0, 640)}, {150 * kMs, utterance(0, 640)}}, 0, "", {}};
  festival.scripts["Three."] = {{{30 * kMs, utterance(0, 320)}}, 0, "", {}};
  queue.push("One. Two.");
  queue.push("Three.");
  LiveStep s = step();  // clock 1.1 s: taken and made at once
  ASSERT_TRUE(s.buffer && s.buffer->data);
  EXPECT_EQ(s.buffer->offset, 0);
  EXPECT_EQ(s.buffer->timeline->id, 0u);
  EXPECT_EQ(festival.submitted.size(), 1u);
  s = step();  // speech ready: no clock wait, nothing taken
  EXPECT_EQ(s.buffer->offset, 320);
  EXPECT_EQ(festival.now, kOrigin + kLatency);
  EXPECT_EQ(queue.size(), 1u);
  // Once its first utterance is out, the next text is taken and
  // synthesises while the first text's second utterance is made (1.25 s).
  s = step();
  EXPECT_EQ(festival.now, ptsOf(640) + kLatency);
  ASSERT_EQ(festival.submitted.size(), 2u);
  EXPECT_EQ(festival.submitted[1].first, "Three.");
  EXPECT_EQ(festival.submitted[1].second, ptsOf(640) + kLatency);
  EXPECT_EQ(queue.size(), 0u);
  EXPECT_EQ(queue.pending(), 2u);
  expectSilence(s, 640, kBlock, 1);
  s = step();
  expectSilence(s, 960, kBlock, 2);
  s = step();
  expectSilence(s, 1280, kBlock, 3);
  s = step();
  EXPECT_EQ(festival.now, ptsOf(1600) + kLatency);  // 1.2 s: not made yet
  expectSilence(s, 1600, kBlock, 4);
  s = step();  // 1.22 s
  expectSilence(s, 1920, kBlock, 5);
  s = step();  // 1.24 s
  expectSilence(s, 2240, kBlock, 6);
  s = step();  // 1.26 s: made
  ASSERT_TRUE(s.buffer && s.buffer->data);
  EXPECT_EQ(s.buffer->offset, 2560);
  EXPECT_EQ(s.buffer->timeline->id, 7u);
  EXPECT_EQ(s.buffer->speak_id, 1u);
  EXPECT_TRUE(s.notices.empty());  // the same text: no speak-start
  s = step();
  EXPECT_EQ(s.buffer->offset, 2880);
  // "Three." was made long ago: it follows the last sample of "One. Two.".
  s = step();
  ASSERT_TRUE(s.buffer && s.buffer->data);
  EXPECT_EQ(s.buffer->offset, 3200);
  EXPECT_EQ(s.buffer->speak_id, 2u);
  EXPECT_EQ(s.buffer->timeline->id, 8u);
  ASSERT_EQ(s.notices.size(), 2u);
  EXPECT_EQ(s.notices[0].kind, LiveNotice::Kind::kSpeakEnd);
  EXPECT_EQ(s.notices[0].id, 1u);
  EXPECT_EQ(s.notices[0].running_time_ns, ptsOf(3200));
  EXPECT_EQ(s.notices[1].kind, LiveNotice::Kind::kSpeakStart);
  EXPECT_EQ(s.notices[1].running_time_ns, ptsOf(3200));
}

TEST_F(LiveScheduleTest, CancelDropsTheQueuedTextsAndTheSpokenSentenceEndsWhereItIsDueTo) {
  festival.scripts["One. Two."] = {{{0, utterance(0, 640)}, {0, utterance(0, 640)}}, 0, "", {}};
  festival.scripts["Waiting."] = {{{0, utterance(0, 320)}}, 0, "", {}};
  queue.push("One. Two.");
  queue.push("Waiting.");
  LiveStep s = step();
  ASSERT_TRUE(s.buffer && s.buffer->data);
  EXPECT_EQ(queue.cancel(), 1u);
  EXPECT_EQ(queue.pending(), 1u);
  // The sentence being spoken goes on to its end.
  s = step();
  ASSERT_TRUE(s.buffer && s.buffer->data);
  EXPECT_EQ(s.buffer->offset, 320);
  EXPECT_TRUE(s.notices.empty());
  EXPECT_EQ(festival.cancelled, (std::vector<std::string>{"One. Two."}));
  // Its second sentence never goes out: silence, and its cancelled speak-end.
  s = step();
  expectSilence(s, 640, kBlock, 1);
  ASSERT_EQ(s.notices.size(), 1u);
  EXPECT_EQ(s.notices[0].kind, LiveNotice::Kind::kSpeakEnd);
  EXPECT_EQ(s.notices[0].id, 1u);
  EXPECT_EQ(s.notices[0].running_time_ns, ptsOf(640));
  EXPECT_TRUE(s.notices[0].cancelled);
  EXPECT_EQ(queue.pending(), 0u);
  EXPECT_EQ(festival.submitted.size(), 1u);  // "Waiting." never reached Festival
  // The next text is spoken as usual.
  festival.scripts["After."] = {{{0, utterance(0, 320)}}, 0, "", {}};
  EXPECT_EQ(queue.push("After."), 3u);
  s = step();
  ASSERT_TRUE(s.buffer && s.buffer->data);
  EXPECT_EQ(s.buffer->speak_id, 3u);
  ASSERT_EQ(s.notices.size(), 1u);
  EXPECT_EQ(s.notices[0].kind, LiveNotice::Kind::kSpeakStart);
}

TEST_F(LiveScheduleTest, CancelEndsATextFestivalIsStillMakingAtOnce) {
  // "One." has a second utterance Festival needs a second for; "Two." is
  // taken (and synthesising) meanwhile.
  festival.scripts["One."] = {{{0, utterance(0, 320)}, {1000 * kMs, utterance(0, 320)}}, 0, "", {}};
  festival.scripts["Two."] = {{{0, utterance(0, 320)}}, 0, "", {}};
  queue.push("One.");
  queue.push("Two.");
  queue.push("Three.");
  step();
  LiveStep s = step();
  expectSilence(s, 320, kBlock, 1);
  EXPECT_EQ(festival.submitted.size(), 2u);
  EXPECT_EQ(queue.cancel(), 1u);
  // Both end at the next buffer, cancelled: the prepared one first.
  s = step();
  expectSilence(s, 640, kBlock, 2);
  ASSERT_EQ(s.notices.size(), 2u);
  EXPECT_EQ(s.notices[0].id, 2u);
  EXPECT_EQ(s.notices[1].id, 1u);
  for (const LiveNotice& n : s.notices) {
    EXPECT_EQ(n.kind, LiveNotice::Kind::kSpeakEnd);
    EXPECT_EQ(n.running_time_ns, ptsOf(640));
    EXPECT_TRUE(n.cancelled);
  }
  EXPECT_EQ(festival.cancelled, (std::vector<std::string>{"Two.", "One."}));
  EXPECT_EQ(queue.pending(), 0u);
}

TEST_F(LiveScheduleTest, TextsThatMakeNoSpeechOrFailGetTheirSpeakEndAndAWarningAndTheStreamGoesOn) {
  festival.scripts["."] = {{}, 0, "", {}};  // Festival says nothing
  festival.scripts["Broken."] = {{}, 0, "Festival failed on an utterance", {"a word was left out"}};
  festival.scripts["Fine."] = {{{0, utterance(0, 320)}}, 0, "", {}};
  queue.push(".");
  queue.push("Unknown.");  // the submit throws
  queue.push("Broken.");
  queue.push("Fine.");
  // "." ends without speech, "Unknown." cannot be submitted; nothing is
  // active then: silence.
  LiveStep s = step();
  expectSilence(s, 0, kBlock, 0);
  ASSERT_EQ(s.notices.size(), 2u);
  EXPECT_EQ(s.notices[0].id, 1u);
  EXPECT_EQ(s.notices[1].id, 2u);
  for (const LiveNotice& n : s.notices) {
    EXPECT_EQ(n.kind, LiveNotice::Kind::kSpeakEnd);
    EXPECT_EQ(n.running_time_ns, kOrigin);
    EXPECT_FALSE(n.cancelled);
  }
  ASSERT_EQ(s.warnings.size(), 1u);
  EXPECT_EQ(s.warnings[0].kind, LiveWarning::Kind::kNotSpoken);
  EXPECT_EQ(s.warnings[0].id, 2u);
  EXPECT_EQ(s.warnings[0].message, "No voice for \"Unknown.\".");
  // "Broken." fails with its warning and error; "Fine." is spoken.
  s = step();
  ASSERT_TRUE(s.buffer && s.buffer->data);
  EXPECT_EQ(s.buffer->offset, kBlock);
  EXPECT_EQ(s.buffer->speak_id, 4u);
  ASSERT_EQ(s.notices.size(), 2u);
  EXPECT_EQ(s.notices[0].kind, LiveNotice::Kind::kSpeakEnd);
  EXPECT_EQ(s.notices[0].id, 3u);
  EXPECT_EQ(s.notices[0].running_time_ns, ptsOf(kBlock));
  EXPECT_EQ(s.notices[1].kind, LiveNotice::Kind::kSpeakStart);
  EXPECT_EQ(s.notices[1].id, 4u);
  ASSERT_EQ(s.warnings.size(), 2u);
  EXPECT_EQ(s.warnings[0].kind, LiveWarning::Kind::kSynthesis);
  EXPECT_EQ(s.warnings[0].id, 3u);
  EXPECT_EQ(s.warnings[0].message, "a word was left out");
  EXPECT_EQ(s.warnings[1].kind, LiveWarning::Kind::kNotSpoken);
  EXPECT_EQ(s.warnings[1].id, 3u);
  EXPECT_EQ(s.warnings[1].message, "Festival failed on an utterance");
  EXPECT_EQ(queue.pending(), 1u);
}

TEST_F(LiveScheduleTest, ASampleRateChangeWithinTheStreamIsAnError) {
  festival.scripts["Other."] = {{{0, utterance(0, 320, 32000)}}, 0, "", {}};
  queue.push("Other.");
  LiveStep s = schedule->next(kLatency);
  EXPECT_FALSE(s.buffer);
  EXPECT_EQ(s.error, "Festival changed the sample rate within one stream (16000 Hz to 32000 Hz).");
}

TEST_F(LiveScheduleTest, DestroyingTheScheduleCancelsTheTextsInHand) {
  festival.scripts["A."] = {{{0, utterance(0, 320)}, {1000 * kMs, utterance(0, 320)}}, 0, "", {}};
  festival.scripts["B."] = {{{0, utterance(0, 640)}}, 0, "", {}};
  queue.push("A.");
  queue.push("B.");
  queue.push("C.");
  step();
  step();  // B. taken while A.'s second utterance is made
  EXPECT_EQ(queue.inHand(), 2u);
  EXPECT_EQ(queue.pending(), 3u);
  schedule.reset();
  EXPECT_EQ(festival.cancelled, (std::vector<std::string>{"A.", "B."}));
  EXPECT_EQ(queue.inHand(), 0u);
  EXPECT_EQ(queue.pending(), 1u);
}

TEST(LiveQueueHand, TakenTextsCountUntilFinishedAndCancelIsRequestedOnce) {
  LiveQueue q;
  q.push("One.");
  q.push("Two.");
  ASSERT_TRUE(q.takeDue(0));
  EXPECT_EQ(q.size(), 1u);
  EXPECT_EQ(q.inHand(), 1u);
  EXPECT_EQ(q.pending(), 2u);
  EXPECT_FALSE(q.takeCancelRequest());
  EXPECT_EQ(q.cancel(), 1u);
  EXPECT_TRUE(q.takeCancelRequest());
  EXPECT_FALSE(q.takeCancelRequest());
  q.finished();
  EXPECT_EQ(q.pending(), 0u);
  q.push("Three.");
  q.cancel();
  q.clear();  // a new stream: nothing waiting, no cancel request left
  EXPECT_FALSE(q.takeCancelRequest());
  EXPECT_EQ(q.size(), 0u);
}
