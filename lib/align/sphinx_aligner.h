// SPDX-License-Identifier: LGPL-2.1-or-later
// Forced alignment of a transcript to speech with CMU PocketSphinx (Debian
// 12's 0.8+5prealpha and its en-us acoustic model and dictionary). The
// transcript's words become their dictionary phones, each phone a one-phone
// "word" of a grammar that is exactly that phone sequence (PocketSphinx adds
// optional silences between them), so the decoder's word segmentation is the
// phone segmentation, at its 10 ms frame rate.
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "timeline/utterance.h"

namespace miketalk {

struct SphinxAlignment {
  UtteranceTimeline timeline;  // radio phones, words as in the transcript
  double frames_per_second = 100;
  int64_t score = 0;  // PocketSphinx's path score (log, more negative is worse)
};

class SphinxAligner {
 public:
  // The en-us model under `model_dir` (default: Debian's
  // /usr/share/pocketsphinx/model/en-us). Throws miketalk::Error naming the
  // missing file.
  explicit SphinxAligner(int sample_rate, const std::string& model_dir = {});
  ~SphinxAligner();
  SphinxAligner(const SphinxAligner&) = delete;
  SphinxAligner& operator=(const SphinxAligner&) = delete;

  int sampleRate() const;

  // The words of `transcript` as the dictionary spells them: lower case,
  // letters, digits, apostrophes and any non-ASCII UTF-8 (so an unknown
  // accented word is named, not cut up); everything else separates words.
  static std::vector<std::string> transcriptWords(const std::string& transcript);

  // Dictionary phones (radio names) of a word; empty when the dictionary lacks it.
  std::vector<std::string> pronunciation(const std::string& word);

  // Aligns `samples` to `transcript`. Once per aligner: PocketSphinx
  // 0.8+5prealpha's FSG search gives a broken segmentation when a decoder
  // decodes a second utterance (every phone after the first at the end), so
  // a second call throws. Throws miketalk::Error saying why: an
  // empty transcript, words the dictionary lacks (named), or no alignment
  // (the decoder found no path through the whole transcript).
  SphinxAlignment align(const int16_t* samples, int64_t count, const std::string& transcript, uint64_t id);

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace miketalk
