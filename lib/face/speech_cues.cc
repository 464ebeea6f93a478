// SPDX-License-Identifier: LGPL-2.1-or-later
#include "face/speech_cues.h"

#include <algorithm>

#include "timeline/integer_time.h"

namespace miketalk::face {

SpeechCues speechCues(const UtteranceTimeline& u, const std::function<bool(const std::string&)>& is_silence,
                      const OutputTimeFn& to_output) {
  SpeechCues cues;
  const int64_t duration = u.duration_ns();
  cues.start_ns = to_output(0);
  cues.end_ns = to_output(duration);
  for (size_t i = 1; i < u.phones.size(); ++i) {
    const TimedPhone& p = u.phones[i];
    const bool last = i + 1 == u.phones.size();
    if (!last && is_silence(p.name) && p.end_ns - p.start_ns >= kMinPauseNs)
      cues.pauses_ns.push_back(to_output(p.start_ns));
  }
  cues.sentence_end_ns = to_output(u.words.empty() ? duration : u.words.back().end_ns);
  int previous_word = -1;
  for (const TimedAccent& a : u.accents) {
    if (a.word == previous_word || a.word < 0 || a.word >= static_cast<int>(u.words.size())) continue;
    previous_word = a.word;
    const TimedWord& w = u.words[static_cast<size_t>(a.word)];
    cues.accents.push_back({to_output(w.start_ns), to_output(w.end_ns), to_output(a.start_ns)});
  }
  return cues;
}

int64_t planOutputNs(const FramePlan& plan, int64_t out_start_ns, int64_t input_ns) {
  const int rate = plan.sample_rate;
  const int64_t x =
      std::clamp<int64_t>(nsToSamplesFloor(std::max<int64_t>(0, input_ns), rate), 0, plan.input_samples);
  int64_t out = plan.output_samples;
  for (const PlanSegment& s : plan.segments) {
    if (x < s.in_start + s.in_samples || &s == &plan.segments.back()) {
      const int64_t into = std::clamp<int64_t>(x - s.in_start, 0, s.in_samples);
      out = s.out_start + (s.in_samples > 0 ? into * s.out_samples / s.in_samples : 0);
      break;
    }
  }
  return out_start_ns + samplesToNs(out, rate);
}

}  // namespace miketalk::face
