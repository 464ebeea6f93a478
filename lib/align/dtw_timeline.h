// SPDX-License-Identifier: LGPL-2.1-or-later
// The DTW aligner's arithmetic, apart from Festival (dtw_aligner.h renders
// the reference): the warp path between a recording's and a reference's
// features (PocketSphinx's front end, dtw_features.h; dtw_core.h) carries
// the reference's exact phone and word times onto the recording.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "align/dtw_core.h"
#include "align/dtw_features.h"
#include "timeline/utterance.h"

namespace miketalk {

// A rendering whose times are known: Festival's audio of the words, and
// its timeline (radio phones; words as Festival names them).
struct DtwReference {
  std::vector<int16_t> samples;
  UtteranceTimeline timeline;
};

struct DtwAlignment {
  UtteranceTimeline timeline;  // radio phones, the transcript's words
  double mean_cost = 0;        // the warp path's mean step distance (lower fits better)
  std::string reference_voice;
};

// Options of the warp (dtw_core.h's band) and of the features.
struct DtwSettings {
  DtwOptions warp;
  DtwFeatureGeometry geometry;
};

// Maps `reference`'s phones and words onto a recording of `count` samples
// at `rate`, words named as `words` (transcriptWords' form: Festival's words
// are grouped onto them, so a token Festival says as several words, "10" as
// "ten" or "man's" as "man 's", keeps the transcript's one word). With
// `prefix`, the recording may hold only the first words: the warp's end is
// open and the words whose reference lies mostly before its end are taken
// (at least one). Pure (no Festival): tested on constructed signals. Throws
// miketalk::Error when Festival's words cannot be matched to `words`, or
// the warp finds no path.
DtwAlignment dtwAlignToReference(const int16_t* samples, int64_t count, int rate,
                                 const DtwReference& reference, const std::vector<std::string>& words,
                                 uint64_t id, bool prefix, const DtwSettings& settings = {});

}  // namespace miketalk
