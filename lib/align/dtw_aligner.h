// SPDX-License-Identifier: LGPL-2.1-or-later
// Forced alignment by dynamic time warping against Festival's own rendering
// of the transcript: Festival speaks the words (FestivalEngine, the helper
// process festivalsrc uses, so user text never reaches Festival's Scheme
// evaluator), its phone and word times are exact, and the warp path between
// the two signals' mel cepstra (PocketSphinx's front end, dtw_features.h)
// carries each of those times onto the recording (dtw_core.h).
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "align/dtw_timeline.h"

namespace miketalk {

class DtwAligner {
 public:
  // `voice`: the Festival voice that renders the transcript (empty: Festival's
  // default voice, chosen when the first alignment runs).
  DtwAligner(int sample_rate, std::string voice = {});

  int sampleRate() const { return rate_; }

  // Festival's rendering of `words` (one request; its utterances joined).
  // Throws miketalk::Error when Festival fails, the voice is unknown or its
  // phone set is not radio.
  DtwReference render(const std::vector<std::string>& words);

  // Renders `words` and aligns the recording to them (dtwAlignToReference).
  // Throws miketalk::Error for an empty word list, silence (no sample above
  // -60 dBFS: nothing to warp) and as render() does.
  DtwAlignment align(const int16_t* samples, int64_t count, const std::vector<std::string>& words,
                     uint64_t id, bool prefix = false);

  DtwSettings& settings() { return settings_; }

 private:
  int rate_;
  std::string voice_;
  DtwSettings settings_;
};

}  // namespace miketalk
