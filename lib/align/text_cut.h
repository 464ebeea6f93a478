// SPDX-License-Identifier: LGPL-2.1-or-later
// Where speechalign cuts held audio when its transcript comes as timed text
// (the `text` pad, docs/speechalign.md "Timed text"): each text is the
// transcript of the speech from its start on, and every utterance is a run
// of whole buffers, so a text's start goes to the start of the buffer that
// holds it. No GStreamer here: the element gives sample positions and what
// it knows of the texts, and moves the buffers as told.
#pragma once

#include <cstdint>
#include <optional>
#include <vector>

namespace miketalk {

struct TextCutInput {
  std::vector<int64_t> buffer_starts;  // the held buffers' first samples, in order (not empty)
  int64_t end = 0;                     // one past the last held sample
  // The first text not finished (front) and the one after it, by start sample.
  std::optional<int64_t> front_start;
  bool front_done = false;  // the front text's words are all placed
  std::optional<int64_t> next_start;
  bool live = false;           // live: decide now with what is known; else every text before `end` is known
  bool text_ended = false;     // no more text will come (EOS on the text pad)
  bool audio_ended = false;    // EOS on the audio: nothing is held back any more
  bool ends_in_pause = false;  // the held audio ends in a pause after some speech
  bool has_speech = false;     // the held audio has speech (not only quiet)
  int64_t max_hold = 0;        // samples: the longest stretch held back
};

struct TextCut {
  enum class Kind {
    kHold,         // wait for more audio or text
    kNeutral,      // send [first held, cut) with the mouth at rest (no text for it)
    kAlignPrefix,  // align [first held, cut) to the front text's words left, as many as it holds
    kAlignAll,     // align [first held, cut) to all the front text's words left (its audio ends here)
    kDropFront,    // the front text has no more audio (the next starts where the held audio does): drop it
  };
  Kind kind = Kind::kHold;
  int64_t cut = 0;
  // kNeutral: the audio waited max_hold for a text and has speech (a warning
  // says so); a gap before a known text, or quiet audio, is no news.
  bool no_text_warning = false;
};

// What to do with the held audio now. Called again after each cut until it
// says kHold (or nothing is held).
TextCut decideTextCut(const TextCutInput& in);

}  // namespace miketalk
