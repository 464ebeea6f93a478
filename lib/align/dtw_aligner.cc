// SPDX-License-Identifier: LGPL-2.1-or-later
#include "align/dtw_aligner.h"

#include <algorithm>
#include <cstdio>
#include <cstdlib>

#include "common/error.h"
#include "timeline/integer_time.h"
#include "tts/festival_engine.h"

namespace miketalk {

namespace {

// No sample above this (-60 dBFS) is silence: nothing to warp.
constexpr int kSilentPeak = 32;
// The most words a recording can hold: 8 a second (fast speech is 4-5)
// plus a few for a very short one.
constexpr double kMostWordsPerSecond = 8;
constexpr double kMostWordsSlack = 16;

}  // namespace

DtwAligner::DtwAligner(int sample_rate, std::string voice) : rate_(sample_rate), voice_(std::move(voice)) {
  if (sample_rate < 8000 || sample_rate > 96000)
    throw Error("forced alignment needs audio at 8 to 96 kHz, not " + std::to_string(sample_rate) +
                " Hz; put audioresample upstream");
}

DtwReference DtwAligner::render(const std::vector<std::string>& words) {
  FestivalEngine& engine = FestivalEngine::instance();
  if (voice_.empty()) voice_ = engine.defaultVoice();
  std::string phone_set;
  engine.phoneSetPhones(voice_, &phone_set);
  if (phone_set != "radio")
    throw Error("the Festival voice " + voice_ + " speaks the phone set '" + phone_set +
                "', not radio: choose a voice with the CMU lexicon (kal_diphone, cmu_us_slt_arctic_hts)");
  std::string text;
  for (const auto& w : words) text += (text.empty() ? "" : " ") + w;
  SynthesisRequest request;
  request.text = text;
  request.voice = voice_;
  std::shared_ptr<SynthesisJob> job = engine.submit(request);
  DtwReference ref;
  ref.timeline.voice = voice_;
  ref.timeline.phone_set = "radio";
  SynthesizedUtterance u;
  while (true) {
    const SynthesisJob::Next next = job->next(&u);
    if (next == SynthesisJob::Next::kError)
      throw Error("Festival could not render the transcript: " + job->error());
    if (next != SynthesisJob::Next::kUtterance) break;
    if (ref.timeline.sample_rate == 0) ref.timeline.sample_rate = u.timeline.sample_rate;
    if (u.timeline.sample_rate != ref.timeline.sample_rate)
      throw Error("Festival's rendering changed its sample rate between utterances");
    const int64_t offset =
        scaleFloor(static_cast<int64_t>(ref.samples.size()), 1000000000, ref.timeline.sample_rate);
    // Utterance times are floor(k * 1e9 / rate) of their own sample k; the
    // offset of whole samples keeps them on the joined grid to within 1 ns.
    for (const auto& p : u.timeline.phones)
      if (!ref.timeline.phones.empty() && ref.timeline.phones.back().name == "pau" && p.name == "pau")
        ref.timeline.phones.back().end_ns = offset + p.end_ns;
      else
        ref.timeline.phones.push_back({p.name, offset + p.start_ns, offset + p.end_ns});
    for (const auto& w : u.timeline.words)
      ref.timeline.words.push_back({w.text, offset + w.start_ns, offset + w.end_ns});
    ref.samples.insert(ref.samples.end(), u.samples.begin(), u.samples.end());
  }
  ref.timeline.samples = static_cast<int64_t>(ref.samples.size());
  if (ref.samples.empty() || ref.timeline.words.empty())
    throw Error("Festival's rendering of the transcript has no speech");
  return ref;
}

DtwAlignment DtwAligner::align(const int16_t* samples, int64_t count, const std::vector<std::string>& words,
                               uint64_t id, bool prefix) {
  if (words.empty()) throw Error("the transcript has no words to align (it is empty or only punctuation)");
  int peak = 0;
  for (int64_t i = 0; i < count; ++i) peak = std::max(peak, std::abs(static_cast<int>(samples[i])));
  if (peak <= kSilentPeak)
    throw Error(
        "the audio is silent (no sample above -60 dBFS): there is no speech to align the transcript to");
  // Festival renders every word: a transcript far longer than the audio
  // (the wrong file, a whole book for one clip) would take hours and
  // gigabytes of rendering, so more words than anyone says in it are refused.
  const double seconds = static_cast<double>(count) / rate_;
  const auto most = static_cast<size_t>(kMostWordsSlack + kMostWordsPerSecond * seconds);
  if (words.size() > most) {
    char length[32];
    std::snprintf(length, sizeof length, "%.3f", seconds);
    throw Error("the transcript has " + std::to_string(words.size()) + " words for " + length +
                " s of audio, more than anyone says in it (" + std::to_string(most) +
                "); is it the transcript of this recording?");
  }
  return dtwAlignToReference(samples, count, rate_, render(words), words, id, prefix, settings_);
}

}  // namespace miketalk
