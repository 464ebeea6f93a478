// SPDX-License-Identifier: LGPL-2.1-or-later
// The Festival calls of miketalk-festival-helper (festival_helper.h), the
// process FestivalEngine runs Festival in; nothing else in the project calls
// Festival. Every function here must run on one thread (the one that called
// FestivalSession::start()). Festival's headers
// stay inside festival_session.cc: they put `using namespace std` in the
// global namespace.
#pragma once

#include <map>
#include <memory>
#include <string>
#include <vector>

#include "tts/festival_engine.h"

namespace miketalk {

// Festival's text-to-utterance chunking of one request's text, fed piece by
// piece (text_input.h) so that it holds only a piece's token utterances.
class FestivalChunker {
 public:
  ~FestivalChunker();
  FestivalChunker(const FestivalChunker&) = delete;
  FestivalChunker& operator=(const FestivalChunker&) = delete;

  // True while a chunked utterance waits to be taken.
  bool hasUtterance() const;
  // True when the text is chunked to its end and every utterance was taken.
  bool done() const;

  struct State;

 private:
  friend class FestivalSession;
  explicit FestivalChunker(std::unique_ptr<State> state);
  std::unique_ptr<State> state_;
};

class FestivalSession {
 public:
  // Initialises Festival (init.scm, voice discovery) on the calling thread,
  // which becomes the only thread allowed to use the session. `stack_top`
  // is a LISP-sized variable in the calling thread's outermost frame: the
  // Scheme garbage collector scans the C stack from there. Returns null and
  // sets *error when Festival cannot start.
  static std::unique_ptr<FestivalSession> start(void* stack_top, std::string* error);
  ~FestivalSession();

  const std::vector<std::string>& voices() const { return voices_; }

  // Makes `voice` Festival's current voice (loading it the first time).
  // The name must be one of voices(). False and *error when Festival fails.
  bool selectVoice(const std::string& voice, std::string* error);
  const std::string& currentVoice() const { return current_voice_; }

  // The phones of the current voice's phone set, and its name.
  std::vector<std::string> phoneSetPhones(std::string* phone_set_name);

  // The current voice's pronunciation of each word (its lexicon, then its
  // letter-to-sound rules), in its phone set; an empty list for a word
  // Festival cannot say (lex_lookup_word gives no syllables or fails). The
  // words go to lex_lookup_word as strings, never to the evaluator.
  std::vector<std::vector<std::string>> pronunciations(const std::vector<std::string>& words);

  // A chunker over `text` (already prepared: no NULs, valid UTF-8).
  std::unique_ptr<FestivalChunker> newChunker(const std::string& text);

  // Chunks the next piece of text with the current voice's tokenizer
  // settings. Does nothing once the text is done.
  void feed(FestivalChunker& chunker);

  // Drops the next chunked utterance without synthesising it.
  void skipUtterance(FestivalChunker& chunker);

  // Synthesises the next chunked utterance with the current voice at `rate`.
  // Returns false with *error when Festival fails on it (the utterance is
  // dropped either way); true with out->samples empty when it has no speech
  // (tokens that say nothing, like a lone punctuation mark).
  // `spellings` maps Festival's token names to the user's spelling of them
  // (festival_text.h): a token's only word is reported with it.
  bool synthesizeUtterance(FestivalChunker& chunker, double rate,
                           const std::map<std::string, std::string>& spellings, SynthesizedUtterance* out,
                           std::string* error);

  // The tokens of the next chunked utterance, with their punctuation (what
  // a failure on it is reported with).
  std::string nextUtteranceText(const FestivalChunker& chunker) const;

 private:
  FestivalSession() = default;

  std::vector<std::string> voices_;
  std::string current_voice_;
  std::string phone_set_;
  double voice_duration_stretch_ = 1.0;  // the voice's own Duration_Stretch
  bool voice_is_hts_ = false;
};

}  // namespace miketalk
