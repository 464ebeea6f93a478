// SPDX-License-Identifier: LGPL-2.1-or-later
// miketalk-near-miss: how many near-miss transcripts the aligner catches,
// and how many right ones it wrongly flags. For each recording and its right
// transcript it also aligns three constructed near misses: the middle word
// left out (the audio has a word the transcript lacks), a word added before
// it (the transcript has a word the audio lacks), and the middle word
// changed to another. A near miss counts as caught when the alignment names
// the place (the word left out's neighbour, the added or the changed word);
// a right transcript with any mismatch is a false alarm.
//
// Usage: miketalk-near-miss LIST
//   LIST: lines "RAW_S16LE_MONO<TAB>RATE<TAB>TRANSCRIPT" (align_bench.py
//   --write-raw DIR writes them from festivalsrc's speech)
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <map>
#include <memory>
#include <sstream>
#include <string>
#include <vector>

#include "align/sphinx_aligner.h"
#include "common/error.h"

namespace {

using miketalk::TranscriptMismatch;

// Words put in or swapped in: common, in the CMU dictionary, unlike the
// Harvard sentences' own words.
const char* const kOtherWords[] = {"yellow", "market", "quickly", "garden",
                                   "window", "seven",  "happy",   "river"};

std::string join(const std::vector<std::string>& w) {
  std::string s;
  for (const auto& x : w) s += (s.empty() ? "" : " ") + x;
  return s;
}

struct Tally {
  int runs = 0, caught = 0, located = 0, refused = 0;
};

}  // namespace

int main(int argc, char** argv) {
  if (argc != 2) {
    std::fprintf(stderr, "usage: %s LIST\n", argv[0]);
    return 2;
  }
  std::ifstream list(argv[1]);
  if (!list) {
    std::fprintf(stderr, "%s: cannot open\n", argv[1]);
    return 1;
  }
  std::map<int, std::unique_ptr<miketalk::SphinxAligner>> aligners;  // one per rate
  std::map<std::string, Tally> tally;
  int sentence = 0;
  for (std::string line; std::getline(list, line); ++sentence) {
    std::istringstream in(line);
    std::string raw, rate_s, text;
    std::getline(in, raw, '\t');
    std::getline(in, rate_s, '\t');
    std::getline(in, text);
    std::ifstream f(raw, std::ios::binary | std::ios::ate);
    std::vector<int16_t> samples(static_cast<size_t>(f.tellg()) / 2);
    f.seekg(0);
    f.read(reinterpret_cast<char*>(samples.data()), static_cast<std::streamsize>(samples.size() * 2));
    const int rate = std::atoi(rate_s.c_str());
    auto& aligner = aligners[rate];
    if (!aligner) aligner.reset(new miketalk::SphinxAligner(rate));
    const std::vector<std::string> words = miketalk::SphinxAligner::transcriptWords(text);
    const size_t k = words.size() / 2;
    const std::string other = kOtherWords[sentence % 8];
    struct Case {
      std::string name;
      std::vector<std::string> words;
      size_t place;  // the transcript word the mismatch must name
      TranscriptMismatch::Kind kind;
    };
    std::vector<std::string> left_out = words, added = words, changed = words;
    left_out.erase(left_out.begin() + static_cast<std::ptrdiff_t>(k));
    added.insert(added.begin() + static_cast<std::ptrdiff_t>(k), other);
    changed[k] = other;
    const std::vector<Case> cases = {
        {"right", words, 0, TranscriptMismatch::Kind::kMissing},
        {"word left out", left_out, k, TranscriptMismatch::Kind::kExtra},
        {"word added", added, k, TranscriptMismatch::Kind::kMissing},
        {"word changed", changed, k, TranscriptMismatch::Kind::kChanged},
    };
    for (const Case& c : cases) {
      Tally& t = tally[c.name];
      ++t.runs;
      std::string verdict;
      try {
        miketalk::SphinxAlignment a =
            aligner->align(samples.data(), static_cast<int64_t>(samples.size()), join(c.words), 0);
        if (!a.mismatches.empty()) {
          ++t.caught;
          for (const auto& m : a.mismatches)
            if (m.word == c.place) {
              ++t.located;
              break;
            }
          verdict = miketalk::describeMismatches(a.mismatches, c.words, 0);
        } else {
          verdict = "no mismatch";
        }
        char conf[32];
        std::snprintf(conf, sizeof conf, " [confidence %.3f]", a.confidence);
        verdict += conf;
      } catch (const miketalk::Error& e) {
        ++t.refused;
        verdict = std::string("refused: ") + e.what();
      }
      std::printf("%s | %s | %s\n", c.name.c_str(), join(c.words).c_str(), verdict.c_str());
    }
  }
  for (const auto& [name, t] : tally)
    std::printf("%s: %d transcripts, %d with a mismatch (%d naming the right place), %d refused\n",
                name.c_str(), t.runs, t.caught, t.located, t.refused);
  return 0;
}
