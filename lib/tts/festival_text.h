// SPDX-License-Identifier: LGPL-2.1-or-later
// What of a text reaches Festival (docs/festivalsrc.md, "What reaches
// Festival"). Festival's English front end reads ASCII; some inputs crash
// it or run away with it (Festival's own text2wave dies on them too), so the
// text is bounded and normalised word by word before it leaves the process:
//   - Unicode white space (U+00A0 no-break space, U+2003 em space...) is a
//     plain space.
//   - Other non-ASCII characters are spelled in ASCII (GLib's transliteration:
//     café -> cafe, “ -> ", € -> EUR); a character with no ASCII spelling
//     (♪, 中) is left out, with one warning naming them.
//   - A word of only punctuation (".", "--", "?!") says nothing, and an
//     utterance of such words alone crashes Festival's diphone voices: it is
//     joined to the word before it ("Hello ." -> "Hello."), or left out at
//     the start of the text.
//   - A word longer than kMaxWordChars characters (synthesis time grows
//     faster than linearly with word length: 1000 characters took 2.3 s,
//     3000 took 11 s) is left out, with a warning giving its length and start.
// The original spelling of each changed word is kept, so that word texts in
// the timeline are the user's (café, not cafe).
#pragma once

#include <cstddef>
#include <string>
#include <utility>
#include <vector>

namespace miketalk {

constexpr size_t kMaxWordChars = 100;

struct FestivalText {
  std::string text;  // ASCII, what Festival's tokenizer gets
  std::vector<std::string> warnings;
  // Festival's name of a changed word (its ASCII spelling without the
  // punctuation around it) -> the word as the user wrote it. Only names that
  // stand for one spelling in the whole text are listed.
  std::vector<std::pair<std::string, std::string>> spellings;
};

// `text` is valid UTF-8 with no control characters (prepareText's output).
FestivalText festivalText(const std::string& text);

}  // namespace miketalk
