// SPDX-License-Identifier: LGPL-2.1-or-later
#include "align/sphinx_aligner.h"

#include <pocketsphinx.h>
#include <sphinxbase/err.h>

#include <algorithm>
#include <cctype>
#include <set>

#include "common/error.h"
#include "timeline/integer_time.h"

namespace miketalk {

namespace {

constexpr const char* kDefaultModel = "/usr/share/pocketsphinx/model/en-us";
constexpr int kFrameRate = 100;  // PocketSphinx's default -frate

std::string lower(std::string s) {
  std::transform(s.begin(), s.end(), s.begin(), [](unsigned char c) { return std::tolower(c); });
  return s;
}

// The FFT size for a 25.625 ms window at `rate` (PocketSphinx's -wlen).
int fftSize(int rate) {
  int n = 256;
  while (n < rate * 0.025625) n *= 2;
  return n;
}

}  // namespace

struct SphinxAligner::Impl {
  ps_decoder_t* ps = nullptr;
  cmd_ln_t* config = nullptr;
  int rate = 0;
  std::set<std::string> phone_words;  // "ph_<cmu phone>" added to the dictionary
  bool used = false;                  // align() was called
  ~Impl() {
    if (ps != nullptr) ps_free(ps);
    if (config != nullptr) cmd_ln_free_r(config);
  }
};

SphinxAligner::SphinxAligner(int sample_rate, const std::string& model_dir) : impl_(new Impl) {
  const std::string base = model_dir.empty() ? kDefaultModel : model_dir;
  const std::string hmm = base + "/en-us";
  const std::string dict = base + "/cmudict-en-us.dict";
  if (sample_rate < 8000 || sample_rate > 96000)
    throw Error("forced alignment needs audio at 8 to 96 kHz, not " + std::to_string(sample_rate) +
                " Hz; put audioresample upstream");
  err_set_logfp(nullptr);  // PocketSphinx logs every step to stderr otherwise
  impl_->rate = sample_rate;
  const std::string rate = std::to_string(sample_rate);
  const std::string nfft = std::to_string(fftSize(sample_rate));
  impl_->config = cmd_ln_init(nullptr, ps_args(), TRUE, "-hmm", hmm.c_str(), "-dict", dict.c_str(),
                              "-samprate", rate.c_str(), "-nfft", nfft.c_str(), "-bestpath", "no", "-beam",
                              "1e-60", "-pbeam", "1e-60", "-wbeam", "1e-50", "-remove_noise", "no", nullptr);
  if (impl_->config == nullptr)
    throw Error("PocketSphinx refused its settings (is pocketsphinx-en-us installed?)", base);
  impl_->ps = ps_init(impl_->config);
  if (impl_->ps == nullptr)
    throw Error("PocketSphinx could not load its en-us model; install pocketsphinx-en-us", hmm);
}

SphinxAligner::~SphinxAligner() = default;

int SphinxAligner::sampleRate() const { return impl_->rate; }

std::vector<std::string> SphinxAligner::transcriptWords(const std::string& transcript) {
  std::vector<std::string> words;
  std::string w;
  for (unsigned char c : transcript) {
    if (std::isalnum(c) || c == '\'' ||
        c >= 0x80) {  // UTF-8 letters stay in the word (and are named if unknown)
      w.push_back(static_cast<char>(c >= 0x80 ? c : std::tolower(c)));
    } else if (!w.empty()) {
      words.push_back(w);
      w.clear();
    }
  }
  if (!w.empty()) words.push_back(w);
  // A leading or trailing apostrophe is quotation, not spelling.
  for (auto& x : words) {
    while (!x.empty() && x.front() == '\'') x.erase(x.begin());
    while (!x.empty() && x.back() == '\'') x.pop_back();
  }
  words.erase(std::remove(words.begin(), words.end(), std::string()), words.end());
  return words;
}

std::vector<std::string> SphinxAligner::pronunciation(const std::string& word) {
  char* p = ps_lookup_word(impl_->ps, word.c_str());
  std::vector<std::string> phones;
  if (p == nullptr) return phones;
  std::string s(p);
  ckd_free(p);
  size_t i = 0;
  while (i < s.size()) {
    size_t j = s.find(' ', i);
    if (j == std::string::npos) j = s.size();
    if (j > i) phones.push_back(lower(s.substr(i, j - i)));
    i = j + 1;
  }
  return phones;
}

SphinxAlignment SphinxAligner::align(const int16_t* samples, int64_t count, const std::string& transcript,
                                     uint64_t id) {
  if (impl_->used) throw Error("a SphinxAligner aligns one utterance; make a new one for the next");
  impl_->used = true;
  std::vector<std::string> words = transcriptWords(transcript);
  if (words.empty()) throw Error("the transcript has no words to align (it is empty or only punctuation)");
  std::vector<std::vector<std::string>> prons;
  std::string missing;
  for (const auto& w : words) {
    prons.push_back(pronunciation(w));
    if (prons.back().empty()) missing += (missing.empty() ? "'" : ", '") + w + "'";
  }
  if (!missing.empty())
    throw Error("the pronunciation dictionary lacks " + missing +
                "; spell the word(s) out or use a label file");
  // The grammar: the transcript's phones in order, each a one-phone word.
  std::string grammar = "#JSGF V1.0;\ngrammar align;\npublic <s> =";
  for (const auto& pron : prons)
    for (const auto& ph : pron) {
      std::string name = "ph_" + ph;
      if (impl_->phone_words.insert(name).second) {
        std::string upper = ph;
        std::transform(upper.begin(), upper.end(), upper.begin(),
                       [](unsigned char c) { return std::toupper(c); });
        ps_add_word(impl_->ps, name.c_str(), upper.c_str(), 0);
      }
      grammar += " " + name;
    }
  grammar += ";\n";
  if (ps_set_jsgf_string(impl_->ps, "align", grammar.c_str()) != 0 || ps_set_search(impl_->ps, "align") != 0)
    throw Error("PocketSphinx could not build the transcript's grammar");
  if (ps_start_utt(impl_->ps) < 0) throw Error("PocketSphinx could not start decoding");
  // The whole utterance in one call (full_utt): cepstral mean normalisation
  // from the whole recording. Fed in chunks (live CMN), a recording of several
  // sentences lost its first seconds to silence and piled the last phones at
  // its end (measured on a 7 s kal_diphone reading of three sentences, which
  // aligns correctly this way: docs/recording.md).
  ps_process_raw(impl_->ps, samples, static_cast<size_t>(count), FALSE, TRUE);
  ps_end_utt(impl_->ps);
  int32 score = 0;
  const char* hyp = ps_get_hyp(impl_->ps, &score);
  if (hyp == nullptr || *hyp == '\0')
    throw Error("the audio does not fit the transcript (the aligner found no path through all its words)");
  // Segments: phone-words and fillers (<sil>, ...), in order, in frames.
  struct Seg {
    std::string phone;
    int64_t sf, ef;  // frames, ef exclusive
  };
  std::vector<Seg> segs;
  for (ps_seg_t* s = ps_seg_iter(impl_->ps); s != nullptr; s = ps_seg_next(s)) {
    int sf = 0, ef = 0;
    ps_seg_frames(s, &sf, &ef);
    std::string w = ps_seg_word(s);
    std::string phone = w.rfind("ph_", 0) == 0 ? w.substr(3) : "pau";
    segs.push_back({phone, sf, static_cast<int64_t>(ef) + 1});
  }
  size_t expected = 0;
  for (const auto& p : prons) expected += p.size();
  size_t got = 0;
  for (const auto& s : segs) got += s.phone != "pau";
  if (got != expected)
    throw Error("the aligner matched " + std::to_string(got) + " of the transcript's " +
                std::to_string(expected) + " phones");
  SphinxAlignment out;
  out.score = score;
  UtteranceTimeline& t = out.timeline;
  t.id = id;
  t.voice = "speechalign";
  t.phone_set = "radio";
  t.sample_rate = impl_->rate;
  t.samples = count;
  // Frame f starts at sample f * rate / 100; the first phone starts at 0 and
  // the last ends at the audio's end.
  auto toNs = [&](int64_t frame) {
    int64_t sample = std::min(count, scaleFloor(frame, impl_->rate, kFrameRate));
    return scaleFloor(sample, 1000000000, impl_->rate);
  };
  int64_t at = 0;
  size_t word = 0, in_word = 0;
  int64_t word_start = 0;
  for (size_t i = 0; i < segs.size(); ++i) {
    int64_t end = i + 1 == segs.size() ? t.duration_ns() : toNs(segs[i + 1].sf);
    if (end < at) end = at;
    const std::string& ph = segs[i].phone;
    if (!t.phones.empty() && t.phones.back().name == "pau" && ph == "pau")
      t.phones.back().end_ns = end;
    else
      t.phones.push_back({ph, at, end});
    if (ph != "pau") {
      if (in_word == 0) word_start = at;
      if (++in_word == prons[word].size()) {
        t.words.push_back({words[word], word_start, end});
        ++word;
        in_word = 0;
      }
    }
    at = end;
  }
  if (t.phones.front().start_ns != 0) t.phones.front().start_ns = 0;
  return out;
}

}  // namespace miketalk
