// SPDX-License-Identifier: LGPL-2.1-or-later
#include "tts/timeline_builder.h"

#include <algorithm>
#include <cmath>
#include <string>

#include "common/error.h"

namespace miketalk {

int64_t sampleToNs(int64_t index, int sample_rate) {
  return static_cast<int64_t>((static_cast<__int128>(index) * 1000000000) / sample_rate);
}

std::vector<int64_t> segmentEndSamples(const std::vector<FestivalSegment>& segments, int sample_rate,
                                       int64_t samples) {
  std::vector<int64_t> ends;
  ends.reserve(segments.size());
  int64_t previous = 0;
  for (const FestivalSegment& s : segments) {
    // NaN or negative ends (never seen, but the value is Festival's) clamp to
    // the previous boundary instead of producing a backwards phone.
    double scaled = s.end_seconds * sample_rate;
    int64_t end =
        std::isfinite(scaled) ? static_cast<int64_t>(std::llround(std::max(0.0, scaled))) : previous;
    end = std::clamp<int64_t>(end, previous, samples);
    ends.push_back(end);
    previous = end;
  }
  if (!ends.empty()) ends.back() = samples;
  return ends;
}

UtteranceTimeline buildUtteranceTimeline(const std::vector<FestivalSegment>& segments,
                                         const std::vector<FestivalWord>& words, int sample_rate,
                                         int64_t samples, const std::vector<FestivalAccent>& accents) {
  if (sample_rate <= 0)
    throw Error("The utterance's sample rate must be positive; Festival returned a wave without one.",
                "sample rate " + std::to_string(sample_rate));
  if (samples < 0)
    throw Error("The utterance's sample count is negative.", "samples " + std::to_string(samples));
  if (samples > 0 && segments.empty())
    throw Error(
        "Festival returned audio without any segment to time it; the utterance cannot be "
        "timed.",
        std::to_string(samples) + " samples");

  UtteranceTimeline t;
  t.sample_rate = sample_rate;
  t.samples = samples;
  std::vector<int64_t> ends = segmentEndSamples(segments, sample_rate, samples);
  int64_t start = 0;
  t.phones.reserve(segments.size());
  for (size_t i = 0; i < segments.size(); ++i) {
    TimedPhone p;
    p.name = segments[i].name;
    p.start_ns = sampleToNs(start, sample_rate);
    p.end_ns = sampleToNs(ends[i], sample_rate);
    t.phones.push_back(std::move(p));
    start = ends[i];
  }

  int64_t previous_word_end = 0;
  const int count = static_cast<int>(segments.size());
  for (const FestivalWord& w : words) {
    TimedWord tw;
    tw.text = w.text;
    if (w.first_segment < 0 && w.last_segment < 0) {
      tw.start_ns = tw.end_ns = previous_word_end;
    } else {
      if (w.first_segment < 0 || w.last_segment < w.first_segment || w.last_segment >= count)
        throw Error("A word's segments are outside the utterance's segments.",
                    "word \"" + w.text + "\" segments " + std::to_string(w.first_segment) + ".." +
                        std::to_string(w.last_segment) + " of " + std::to_string(count));
      tw.start_ns = t.phones[w.first_segment].start_ns;
      tw.end_ns = t.phones[w.last_segment].end_ns;
    }
    previous_word_end = tw.end_ns;
    t.words.push_back(std::move(tw));
  }
  for (const FestivalAccent& a : accents) {
    if (a.word < 0 || a.word >= static_cast<int>(t.words.size()) || a.first_segment < 0 ||
        a.last_segment < a.first_segment || a.last_segment >= count)
      continue;
    TimedAccent ta{a.label, a.word, t.phones[a.first_segment].start_ns, t.phones[a.last_segment].end_ns};
    const TimedWord& w = t.words[a.word];
    if (ta.start_ns < w.start_ns || ta.end_ns > w.end_ns) continue;
    if (!t.accents.empty() && ta.start_ns < t.accents.back().start_ns) continue;
    t.accents.push_back(std::move(ta));
  }
  return t;
}

bool isPitchAccent(const std::string& name) {
  return name.find('*') != std::string::npos || name == "Accented";
}

}  // namespace miketalk
