// SPDX-License-Identifier: LGPL-2.1-or-later
// A LabelTrack on an audio stream's sample grid: where its pauses are (where
// speechalign may cut the stream into utterances) and the utterance timeline
// of any sample range, in the exact form of the miketalk/utterance event
// (contiguous phones on sample boundaries, gaps filled with pau).
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "align/label_track.h"
#include "timeline/utterance.h"

namespace miketalk {

class LabelTimeline {
 public:
  // Label times go to the nearest sample of `sample_rate`.
  LabelTimeline(const LabelTrack& track, int sample_rate);

  int sampleRate() const { return rate_; }

  // True when sample `position` is not inside a spoken phone: in a pause
  // label, a gap between labels, or past the last label.
  bool isPause(int64_t position) const;

  // True when [begin, end) holds some spoken phone.
  bool hasSpeech(int64_t begin, int64_t end) const;

  // The timeline of samples [begin, end): phones clipped to the range and
  // shifted to start at 0, gaps as pau, zero-length pieces dropped (one pau
  // when nothing is left); the words that overlap the range, clipped.
  UtteranceTimeline slice(int64_t begin, int64_t end, uint64_t id, const std::string& voice) const;

  // The end of the last label in samples (kOpenEnd labels count from their
  // start), to tell labels past the audio's end.
  int64_t lastLabelEnd() const;

 private:
  struct Span {
    std::string phone;
    int64_t begin, end;  // samples; end may be INT64_MAX for an open end
  };
  int rate_;
  std::vector<Span> phones_;
  std::vector<Span> words_;
  int64_t last_end_ = 0;
};

// The timeline of `samples` samples all at rest: one pau (what speechalign
// sends for an utterance it has no timing for).
UtteranceTimeline neutralTimeline(int64_t samples, int sample_rate, uint64_t id, const std::string& voice);

}  // namespace miketalk
