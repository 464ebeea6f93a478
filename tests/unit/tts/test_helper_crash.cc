// SPDX-License-Identifier: LGPL-2.1-or-later
// FestivalEngine with a helper that crashes or hangs (fake_festival_helper.cc,
// which MIKETALK_FESTIVAL_HELPER points at for this program): the utterance
// it died on is a warning naming its text, the rest of the text and every
// other job go on in a new helper, and a cancelled job's hung helper is
// killed so that the next job is served.
#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "tts/festival_engine.h"

using miketalk::FestivalEngine;
using miketalk::SynthesisJob;
using miketalk::SynthesisRequest;
using miketalk::SynthesizedUtterance;

namespace {

std::shared_ptr<SynthesisJob> submit(const std::string& text) {
  SynthesisRequest request;
  request.text = text;
  request.voice = "kal_diphone";
  return FestivalEngine::instance().submit(request);
}

// Words of the utterances until the end of the job, and its warnings.
std::vector<std::string> words(SynthesisJob& job, std::vector<std::string>* warnings) {
  std::vector<std::string> out;
  SynthesizedUtterance u;
  while (job.next(&u) == SynthesisJob::Next::kUtterance)
    for (const auto& w : u.timeline.words) out.push_back(w.text + "#" + std::to_string(u.timeline.id));
  for (std::string& w : job.takeWarnings()) warnings->push_back(std::move(w));
  return out;
}

}  // namespace

TEST(FestivalHelperCrash, TheUtteranceItDiedOnIsAWarningAndTheRestIsSpoken) {
  std::vector<std::string> warnings;
  auto job = submit("one crash two three");
  EXPECT_EQ(words(*job, &warnings), (std::vector<std::string>{"one#0", "two#2", "three#3"}));
  EXPECT_EQ(job->error(), "");
  EXPECT_EQ(warnings,
            (std::vector<std::string>{"Festival was killed by signal 11 (Segmentation fault) on the text "
                                      "\"crash\" (utterance 1); it was skipped and the rest is spoken."}));
}

TEST(FestivalHelperCrash, AnotherJobOpenInTheDeadHelperGoesOnWhereItWas) {
  auto a = submit("a1 a2 crash a4");
  auto b = submit("b1 b2 b3 b4 b5");
  std::vector<std::string> warnings;
  SynthesizedUtterance u;
  // Take b1 first, so that b is open in the helper when a's crash comes.
  ASSERT_EQ(b->next(&u), SynthesisJob::Next::kUtterance);
  EXPECT_EQ(u.timeline.words[0].text, "b1");
  EXPECT_EQ(words(*a, &warnings), (std::vector<std::string>{"a1#0", "a2#1", "a4#3"}));
  EXPECT_EQ(words(*b, &warnings), (std::vector<std::string>{"b2#1", "b3#2", "b4#3", "b5#4"}));
  ASSERT_EQ(warnings.size(), 1u);
  EXPECT_EQ(
      warnings[0].rfind("Festival was killed by signal 11 (Segmentation fault) on the text \"crash\"", 0),
      0u);
}

TEST(FestivalHelperCrash, CancellingAJobWhoseHelperHangsKillsItAndTheNextJobIsServed) {
  auto hung = submit("hang never");
  SynthesizedUtterance u;
  EXPECT_EQ(hung->poll(&u), SynthesisJob::Next::kPending);
  hung->cancel();
  // Served only if the hung helper was killed (a bounded wait: the test's
  // timeout fails it otherwise).
  std::vector<std::string> warnings;
  auto next = submit("served");
  EXPECT_EQ(words(*next, &warnings), (std::vector<std::string>{"served#0"}));
  EXPECT_EQ(warnings, std::vector<std::string>());
  EXPECT_EQ(hung->next(&u), SynthesisJob::Next::kEnd);
}
