// SPDX-License-Identifier: LGPL-2.1-or-later
#include "recording/script_coverage.h"

#include <map>
#include <set>

namespace miketalk {

ScriptCoverage scriptCoverage(const std::vector<std::string>& words,
                              const std::function<std::vector<std::string>(const std::string&)>& pronounce,
                              const PhoneMap& map) {
  ScriptCoverage c;
  c.counts.assign(map.visemes().size(), 0);
  std::set<std::string> unknown;
  for (const auto& w : words) {
    const std::vector<std::string> phones = pronounce(w);
    if (phones.empty()) {
      if (unknown.insert(w).second) c.unknown_words.push_back(w);
      continue;
    }
    for (const auto& p : phones) {
      if (const std::vector<int>* t = map.targets(p)) {
        for (int v : *t) ++c.counts[size_t(v)];
      }
    }
  }
  for (size_t v = 0; v < c.counts.size(); ++v) {
    if (c.counts[v] == 0 && int(v) != map.silenceViseme()) c.missing.push_back(map.visemes()[v]);
  }
  return c;
}

const std::vector<std::string>& wordsShowing(const std::string& viseme) {
  // Chosen by their CMU-dictionary phones so that each shows the viseme in a
  // stressed syllable (checked by unit-recording against the dictionary).
  static const std::map<std::string, std::vector<std::string>> table = {
      {"p", {"pop", "baby", "mom"}},       {"f", {"five", "fever", "off"}},
      {"t", {"tide", "sister", "these"}},  {"w", {"we", "wore", "rain"}},
      {"ch", {"church", "judge", "shoe"}}, {"k", {"cake", "go", "nine"}},
      {"i", {"bit", "see", "eat"}},        {"e", {"bed", "cat", "egg"}},
      {"aa", {"father", "hot", "odd"}},    {"uh", {"but", "cut", "up"}},
      {"@@", {"bird", "her", "word"}},     {"oo", {"thought", "law", "saw"}},
      {"u", {"boot", "book", "food"}},     {"w-au", {"how", "now", "out"}},
      {"o-ou", {"go", "show", "boat"}},    {"#", {}},
  };
  static const std::vector<std::string> none;
  auto it = table.find(viseme);
  return it == table.end() ? none : it->second;
}

std::string missingVisemesMessage(const std::vector<std::string>& missing) {
  std::string text = "the script never shows the viseme(s) ";
  for (size_t k = 0; k < missing.size(); ++k) {
    text += (k ? ", '" : "'") + missing[k] + "'";
    const auto& words = wordsShowing(missing[k]);
    if (!words.empty()) {
      text += " (words with it: ";
      for (size_t w = 0; w < words.size(); ++w) text += (w ? ", " : "") + words[w];
      text += ")";
    }
  }
  return text +
         "; add such words to the script and read them (docs/recording.md has a script that covers all 16)";
}

}  // namespace miketalk
