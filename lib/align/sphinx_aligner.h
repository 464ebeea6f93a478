// SPDX-License-Identifier: LGPL-2.1-or-later
// Forced alignment of a transcript to speech with CMU PocketSphinx (Debian
// 12's 0.8+5prealpha and its en-us acoustic model and dictionary). The
// transcript's words become their dictionary phones, each phone a one-phone
// "word" of a grammar that is exactly that phone sequence (PocketSphinx adds
// optional silences between them), so the decoder's word segmentation is the
// phone segmentation, at its 10 ms frame rate.
#pragma once

#include <cstdint>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "timeline/utterance.h"

namespace miketalk {

// A place where the audio and a nearly matching transcript part: a
// transcript word not heard, speech the transcript does not have, or a
// transcript word heard as something else (docs/speechalign.md, "Near-miss
// transcripts").
struct TranscriptMismatch {
  enum class Kind { kMissing, kExtra, kChanged };
  Kind kind = Kind::kMissing;
  size_t word = 0;  // kMissing, kChanged: the transcript word's index; kExtra: the index of the word after it
  std::string text;  // kMissing, kChanged: that word
  int64_t start_ns =
      0;  // where in the utterance: the extra or changed speech, or where the missing word would be
  int64_t end_ns = 0;
};

// "'ten' (word 3) was not heard (at 1.230 s); ..." for a warning, times
// from `offset_ns` (the utterance's place in the stream); `words` are the
// transcript words the indices refer to.
std::string describeMismatches(const std::vector<TranscriptMismatch>& mismatches,
                               const std::vector<std::string>& words, int64_t offset_ns);

struct SphinxAlignment {
  UtteranceTimeline timeline;  // radio phones, words as in the transcript (those heard)
  double frames_per_second = 100;
  int64_t score = 0;  // PocketSphinx's path score (log, more negative is worse)
  // Phone agreement, 0..1: of the frames the alignment gives to the
  // transcript's phones, the share where a free phone loop (PocketSphinx's
  // allphone search, context-independent phones, no grammar) hears the same
  // phone. Speech that fits the transcript scores high; another sentence or
  // noise forced through the grammar scores low (docs/speechalign.md has
  // the measured spread and the threshold).
  double confidence = 0;
  std::vector<double> word_confidence;      // the same per word of timeline.words (0 for a word of no frames)
  std::vector<std::string> festival_words;  // words pronounced by the fallback, not the dictionary
  // Transcript words this alignment took (heard or not): all of them for
  // align(), the prefix for alignPrefix(). timeline.words has the heard ones.
  size_t words_used = 0;
  // Near misses (setNearMiss): where the transcript and the audio part, in
  // order. Empty when every word was heard as written.
  std::vector<TranscriptMismatch> mismatches;
};

// Pronunciations for words the aligner's dictionary lacks, in radio phones
// (Festival's lexicon and letter-to-sound rules give them: FestivalEngine::
// pronunciations). An empty list: no one can say the word.
using Pronunciations = std::map<std::string, std::vector<std::string>>;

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

  // Whether align() runs the phone loop that gives `confidence` (on by
  // default; off, confidence and word_confidence are 0). For benchmarks: the
  // loop is about as costly as the alignment itself.
  void setConfidence(bool on);

  // Whether the grammar lets a transcript word go unheard and speech the
  // transcript lacks come between words (a near-miss transcript aligns, and
  // the mismatches say where). On by default; off, the grammar is exactly
  // the transcript, as before.
  void setNearMiss(bool on);

  // The words of `transcript` as the dictionary spells them: lower case,
  // letters, digits, apostrophes and any non-ASCII UTF-8 (so an unknown
  // accented word is named, not cut up); everything else separates words.
  static std::vector<std::string> transcriptWords(const std::string& transcript);

  // Dictionary phones (radio names) of a word; empty when the dictionary lacks it.
  std::vector<std::string> pronunciation(const std::string& word);

  // The transcript's words the dictionary lacks, each once, in order (ask
  // Festival for these).
  std::vector<std::string> missingWords(const std::string& transcript);

  // The acoustic model's phone for a radio phone (ax -> AH, axr -> ER, dx ->
  // D, el -> AH L, ...); empty for a pause or a phone the model cannot say.
  static std::vector<std::string> modelPhones(const std::string& radio_phone);

  // Aligns `samples` to `transcript`; a word the dictionary lacks takes its
  // phones from `fallback`. An aligner aligns any number of utterances, one
  // at a time (each decoded as a whole, with the VAD off, so one utterance
  // leaves nothing behind for the next). Throws miketalk::Error saying why:
  // an empty transcript, words neither the dictionary nor the fallback can
  // say (named), or no alignment (the decoder found no path through the
  // whole transcript, or, with near misses on, heard less than half of its
  // words or parted from it in more than 2 + words / 10 places).
  SphinxAlignment align(const int16_t* samples, int64_t count, const std::string& transcript, uint64_t id,
                        const Pronunciations& fallback = {});

  // Aligns `samples` to the longest prefix of `words` (transcriptWords'
  // form) that the audio holds, at least the first word: the piece of a long
  // recording cut at a pause. The timeline's words say how many were used.
  // Throws as align() does.
  SphinxAlignment alignPrefix(const int16_t* samples, int64_t count, const std::vector<std::string>& words,
                              uint64_t id, const Pronunciations& fallback = {});

  // The confidence of a timeline another aligner made (the DTW aligner's),
  // by the same measure as align()'s: the share of its speech frames (at
  // 10 ms, pauses left out) where the free phone loop hears its phone;
  // *word_confidence gets the same per word of timeline.words. 0 when the
  // loop cannot run.
  double scoreTimeline(const int16_t* samples, int64_t count, const UtteranceTimeline& timeline,
                       std::vector<double>* word_confidence);

 private:
  SphinxAlignment alignWords(const int16_t* samples, int64_t count, std::vector<std::string> words, bool prefix,
                             uint64_t id, const Pronunciations& fallback);
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace miketalk
