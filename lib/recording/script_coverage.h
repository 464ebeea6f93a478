// SPDX-License-Identifier: LGPL-2.1-or-later
// Does a reading script show every viseme? Counts, per viseme of a phone map,
// how often the script's phones (as the pronunciation dictionary spells its
// words) reach it, and suggests words for the ones it misses
// (docs/recording.md, "The reading script").
#pragma once

#include <functional>
#include <string>
#include <vector>

#include "phones/phone_map.h"

namespace miketalk {

struct ScriptCoverage {
  std::vector<int> counts;                 // per viseme of the map: how many phone targets reach it
  std::vector<std::string> missing;        // visemes with count 0 (the silence viseme excepted)
  std::vector<std::string> unknown_words;  // words the dictionary lacks, in script order, once each
};

// The words' phones from `pronounce` (radio phones; empty for a word the
// dictionary lacks). The silence viseme counts as covered: every recording
// starts and ends with a pause.
ScriptCoverage scriptCoverage(const std::vector<std::string>& words,
                              const std::function<std::vector<std::string>(const std::string&)>& pronounce,
                              const PhoneMap& map);

// Common English words that show `viseme` (a viseme of the radio map), for
// the message that lists what a script misses; empty for other names.
const std::vector<std::string>& wordsShowing(const std::string& viseme);

// "the script never shows the viseme(s) 'x' (words with it: a, b, c), ...;
// add such words to the script and read them" — the message for `missing`.
std::string missingVisemesMessage(const std::vector<std::string>& missing);

}  // namespace miketalk
