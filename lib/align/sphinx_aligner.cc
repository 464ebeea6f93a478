// SPDX-License-Identifier: LGPL-2.1-or-later
#include "align/sphinx_aligner.h"

#include <pocketsphinx.h>
#include <glib.h>
#include <sphinxbase/err.h>
#include <sphinxbase/fsg_model.h>

#include <algorithm>
#include <cctype>
#include <cstdio>
#include <cstring>
#include <limits>
#include <map>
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

// The en-us model's 39 phones (CMUdict's set), lower case: radio names.
constexpr const char* kModelPhoneNames[] = {"aa", "ae", "ah", "ao", "aw", "ay", "b",  "ch", "d",  "dh",
                                            "eh", "er", "ey", "f",  "g",  "hh", "ih", "iy", "jh", "k",
                                            "l",  "m",  "n",  "ng", "ow", "oy", "p",  "r",  "s",  "sh",
                                            "t",  "th", "uh", "uw", "v",  "w",  "y",  "z",  "zh"};

// Near-miss grammar weights (probabilities of the grammar's transitions,
// against the transcript's own at 1): skipping a word, and each phone of
// speech the transcript lacks. Chosen by measurement (docs/speechalign.md,
// "Near-miss transcripts").
// 60 near misses of each kind and 60 right transcripts (align_bench.py
// --write-raw, miketalk-near-miss): at 1e-5 / 1e-4, 1 false alarm; at
// 1e-5 / 1e-3, 3 (and 7 more changed words caught); at 1e-7 / 1e-6 (16 of
// them) no false alarm but a third of the changed words caught.
constexpr double kSkipProb = 1e-5;
constexpr double kExtraPhoneProb = 1e-4;
// Speech the transcript lacks, with no transcript word missing beside it,
// is reported from this length on: shorter stretches are a breath or a
// drawn-out word as often as a word left out (real speech: 80, 180 and
// 200 ms between LibriVox words that were all said; about half the words
// left out in the measurement were shorter).
constexpr int64_t kMinExtraNs = 250000000;

std::string seconds(int64_t ns) {
  char b[32];
  std::snprintf(b, sizeof b, "%.3f s", static_cast<double>(ns) / 1e9);
  return b;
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
  std::set<std::string> phone_words;  // "ph_<radio phone>" added to the dictionary
  uint64_t searches = 0;              // grammars made so far (each search gets a new name)
  bool confidence = true;             // align() runs the phone loop
  bool near_miss = true;              // the grammar allows skipped and extra words
  // The confidence's phone loop: a second decoder of the same model with
  // PocketSphinx's default beams, made at the first alignment (a search of
  // the aligner's own decoder works as well and costs the same; apart, the
  // aligner's decoder holds only its grammars).
  std::string hmm, dict, rate_arg, nfft_arg;
  ps_decoder_t* loop = nullptr;
  cmd_ln_t* loop_config = nullptr;
  bool loop_failed = false;
  bool ensureLoop() {
    if (loop != nullptr || loop_failed) return loop != nullptr;
    loop_config = cmd_ln_init(nullptr, ps_args(), TRUE, "-hmm", hmm.c_str(), "-dict", dict.c_str(), "-samprate",
                              rate_arg.c_str(), "-nfft", nfft_arg.c_str(), "-remove_noise", "no",
                              "-remove_silence", "no", "-allphone_ci", "yes", nullptr);
    if (loop_config != nullptr) loop = ps_init(loop_config);
    if (loop != nullptr && (ps_set_allphone(loop, "loop", nullptr) != 0 || ps_set_search(loop, "loop") != 0)) {
      ps_free(loop);
      loop = nullptr;
    }
    loop_failed = loop == nullptr;
    return loop != nullptr;
  }
  ~Impl() {
    if (ps != nullptr) ps_free(ps);
    if (config != nullptr) cmd_ln_free_r(config);
    if (loop != nullptr) ps_free(loop);
    if (loop_config != nullptr) cmd_ln_free_r(loop_config);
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
  impl_->hmm = hmm;
  impl_->dict = dict;
  impl_->rate_arg = rate;
  impl_->nfft_arg = nfft;
  impl_->config = cmd_ln_init(nullptr, ps_args(), TRUE, "-hmm", hmm.c_str(), "-dict", dict.c_str(),
                              "-samprate", rate.c_str(), "-nfft", nfft.c_str(), "-bestpath", "no", "-beam",
                              "1e-60", "-pbeam", "1e-60", "-wbeam", "1e-50", "-remove_noise", "no",
                              // The VAD drops "silent" frames, so times after a pause shift
                              // and a second utterance starts from the first's state.
                              "-remove_silence", "no",
                              nullptr);
  if (impl_->config == nullptr)
    throw Error("PocketSphinx refused its settings (is pocketsphinx-en-us installed?)", base);
  impl_->ps = ps_init(impl_->config);
  if (impl_->ps == nullptr)
    throw Error("PocketSphinx could not load its en-us model; install pocketsphinx-en-us", hmm);
}

SphinxAligner::~SphinxAligner() = default;

int SphinxAligner::sampleRate() const { return impl_->rate; }

void SphinxAligner::setConfidence(bool on) { impl_->confidence = on; }

void SphinxAligner::setNearMiss(bool on) { impl_->near_miss = on; }

std::string describeMismatches(const std::vector<TranscriptMismatch>& mismatches,
                               const std::vector<std::string>& words, int64_t offset_ns) {
  std::string out;
  for (const auto& m : mismatches) {
    if (!out.empty()) out += "; ";
    const std::string place = "'" + m.text + "' (word " + std::to_string(m.word + 1) + ")";
    switch (m.kind) {
      case TranscriptMismatch::Kind::kMissing:
        out += place + " was not heard (at " + seconds(offset_ns + m.start_ns) + ")";
        break;
      case TranscriptMismatch::Kind::kChanged:
        out += place + " was heard as something else (" + seconds(offset_ns + m.start_ns) + " to " +
               seconds(offset_ns + m.end_ns) + ")";
        break;
      case TranscriptMismatch::Kind::kExtra: {
        out += "speech the transcript lacks (" + seconds(offset_ns + m.start_ns) + " to " +
               seconds(offset_ns + m.end_ns) + ")";
        if (m.word == 0)
          out += " before '" + (words.empty() ? std::string() : words[0]) + "'";
        else if (m.word >= words.size())
          out += " after '" + words.back() + "'";
        else
          out += " between '" + words[m.word - 1] + "' and '" + words[m.word] + "'";
        break;
      }
    }
  }
  return out;
}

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
  if (p == nullptr && std::any_of(word.begin(), word.end(), [](unsigned char c) { return c >= 0x80; })) {
    // An accented spelling of a dictionary word (café, naïve): GLib's
    // transliteration to ASCII; a word with no ASCII form stays unknown.
    gchar* ascii = g_str_to_ascii(word.c_str(), "C");
    if (ascii != nullptr && std::strchr(ascii, '?') == nullptr)
      p = ps_lookup_word(impl_->ps, lower(ascii).c_str());
    g_free(ascii);
  }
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

std::vector<std::string> SphinxAligner::missingWords(const std::string& transcript) {
  std::vector<std::string> missing;
  std::set<std::string> seen;
  for (const auto& w : transcriptWords(transcript))
    if (seen.insert(w).second && pronunciation(w).empty()) missing.push_back(w);
  return missing;
}

std::vector<std::string> SphinxAligner::modelPhones(const std::string& radio_phone) {
  // The en-us model's 39 phones (CMUdict's set), lower case here.
  static const std::set<std::string> kModel(std::begin(kModelPhoneNames), std::end(kModelPhoneNames));
  // Radio phones the model lacks, as CMUdict writes them.
  static const std::map<std::string, std::vector<std::string>> kRadio = {
      {"ax", {"AH"}},      {"axr", {"ER"}},     {"dx", {"D"}},       {"nx", {"N"}},  {"hv", {"HH"}},
      {"el", {"AH", "L"}}, {"em", {"AH", "M"}}, {"en", {"AH", "N"}}, {"ix", {"IH"}}, {"ux", {"UW"}}};
  std::string p = lower(radio_phone);
  if (kModel.count(p) != 0) {
    std::transform(p.begin(), p.end(), p.begin(), [](unsigned char c) { return std::toupper(c); });
    return {p};
  }
  auto it = kRadio.find(p);
  return it != kRadio.end() ? it->second : std::vector<std::string>{};
}

SphinxAlignment SphinxAligner::align(const int16_t* samples, int64_t count, const std::string& transcript,
                                     uint64_t id, const Pronunciations& fallback) {
  return alignWords(samples, count, transcriptWords(transcript), false, id, fallback);
}

SphinxAlignment SphinxAligner::alignPrefix(const int16_t* samples, int64_t count,
                                           const std::vector<std::string>& words, uint64_t id,
                                           const Pronunciations& fallback) {
  return alignWords(samples, count, words, true, id, fallback);
}

SphinxAlignment SphinxAligner::alignWords(const int16_t* samples, int64_t count, std::vector<std::string> words,
                                          bool prefix, uint64_t id, const Pronunciations& fallback) {
  if (words.empty()) throw Error("the transcript has no words to align (it is empty or only punctuation)");
  std::vector<std::vector<std::string>> prons;  // radio phones per word
  std::vector<std::string> from_fallback;
  std::string missing;
  for (const auto& w : words) {
    prons.push_back(pronunciation(w));
    if (prons.back().empty()) {
      auto it = fallback.find(w);
      if (it != fallback.end()) {
        for (const auto& ph : it->second)
          if (!modelPhones(ph).empty()) prons.back().push_back(lower(ph));  // pauses dropped
        if (!prons.back().empty() &&
            std::find(from_fallback.begin(), from_fallback.end(), w) == from_fallback.end())
          from_fallback.push_back(w);
      }
    }
    if (prons.back().empty() && missing.find("'" + w + "'") == std::string::npos)
      missing += (missing.empty() ? "'" : ", '") + w + "'";
  }
  if (!missing.empty())
    throw Error(
        "the pronunciation dictionary lacks " + missing +
        (fallback.empty() ? "" : " (and Festival's lexicon and letter-to-sound rules give no phones)") +
        "; spell the word(s) out or use a label file");
  // The grammar: the transcript's phones in order, each a one-phone word
  // named by its radio phone and pronounced with the model's phones, as a
  // finite-state graph built directly (fsg_model): one state per phone
  // boundary, each phone-word a transition, PocketSphinx's
  // FSG search adding optional silences between them. (Its JSGF parser, the
  // way of the last round, keeps every grammar it parsed: 0.2 MB a piece.)
  // A prefix grammar also lets every word's end go to the final state, so
  // the decoder ends after whichever word the audio ends with.
  // Near misses: every word may be skipped (a null transition past it, at
  // kSkipProb), and at every word boundary a loop of the model's phones as
  // "gb_" words (kExtraPhoneProb each) takes speech the transcript lacks; a
  // changed word is a skip and a loop. The decoder picks the transcript's
  // own words unless the audio is far from them.
  size_t n_phones = 0;
  for (const auto& pron : prons) n_phones += pron.size();
  // A new search name each time: replacing the current search in place is
  // what broke a second alignment on one decoder.
  const std::string search = "align" + std::to_string(impl_->searches++);
  const float32 lw = static_cast<float32>(cmd_ln_float32_r(impl_->config, "-lw"));
  logmath_t* lmath = ps_get_logmath(impl_->ps);
  auto logp = [&](double p) { return static_cast<int32>(logmath_log(lmath, p) * lw); };
  fsg_model_t* fsg = fsg_model_init(search.c_str(), lmath, lw, static_cast<int32>(n_phones + 1));
  fsg->start_state = 0;
  fsg->final_state = static_cast<int32>(n_phones);
  auto addWord = [&](const std::string& name, const std::vector<std::string>& model_phones) {
    if (impl_->phone_words.insert(name).second) {
      std::string model;
      for (const auto& m : model_phones) model += (model.empty() ? "" : " ") + m;
      ps_add_word(impl_->ps, name.c_str(), model.c_str(), 0);
    }
    return fsg_model_word_add(fsg, name.c_str());
  };
  std::vector<int32> boundary;  // the state before each word, then the final state
  int32 state = 0;
  for (size_t k = 0; k < prons.size(); ++k) {
    boundary.push_back(state);
    for (const auto& ph : prons[k]) {
      fsg_model_trans_add(fsg, state, state + 1, 0, addWord("ph_" + ph, modelPhones(ph)));
      ++state;
    }
    if (prefix && state != fsg->final_state) fsg_model_null_trans_add(fsg, state, fsg->final_state, 0);
  }
  boundary.push_back(state);
  if (impl_->near_miss) {
    for (size_t k = 0; k + 1 < boundary.size(); ++k)
      fsg_model_null_trans_add(fsg, boundary[k], boundary[k + 1], logp(kSkipProb));
    for (int32 b : boundary)
      for (const char* ph : kModelPhoneNames) {
        std::string upper(ph);
        std::transform(upper.begin(), upper.end(), upper.begin(),
                       [](unsigned char c) { return std::toupper(c); });
        fsg_model_trans_add(fsg, b, b, logp(kExtraPhoneProb), addWord(std::string("gb_") + ph, {upper}));
      }
    // Skips in a row (two words left out): the search follows one null
    // transition per step, so it needs their closure.
    glist_free(fsg_model_null_trans_closure(fsg, nullptr));
  }
  const bool set = ps_set_fsg(impl_->ps, search.c_str(), fsg) == 0 && ps_set_search(impl_->ps, search.c_str()) == 0;
  fsg_model_free(fsg);  // the search holds its own reference
  if (!set) throw Error("PocketSphinx could not build the transcript's grammar");
  // The grammar's search is dropped however this ends (each utterance's
  // grammar would otherwise stay in the decoder for good).
  struct Retire {
    SphinxAligner::Impl& impl;
    std::string name;
    ~Retire() { ps_unset_search(impl.ps, name.c_str()); }
  } retire{*impl_, search};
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
  // Segments: phone-words, loop phones and fillers (<sil>, ...), in order, in frames.
  enum class SegKind { kWord, kExtra, kPause };
  struct Seg {
    std::string phone;
    int64_t sf, ef;  // frames, ef exclusive
    SegKind kind;
    size_t word = 0;  // kWord: the transcript word it belongs to
  };
  std::vector<Seg> segs;
  std::vector<size_t> heard;  // indices of the kWord segments
  for (ps_seg_t* s = ps_seg_iter(impl_->ps); s != nullptr; s = ps_seg_next(s)) {
    int sf = 0, ef = 0;
    ps_seg_frames(s, &sf, &ef);
    std::string w = ps_seg_word(s);
    SegKind kind = w.rfind("ph_", 0) == 0   ? SegKind::kWord
                   : w.rfind("gb_", 0) == 0 ? SegKind::kExtra
                                            : SegKind::kPause;
    if (kind == SegKind::kWord) heard.push_back(segs.size());
    segs.push_back({kind == SegKind::kPause ? "pau" : w.substr(3), sf, static_cast<int64_t>(ef) + 1, kind});
  }
  // Which words the decoder's phones are: the grammar reads whole words in
  // order, each heard or skipped, and the phone names alone say which (up to
  // a word read twice in a row: either copy, the same text and times). The
  // parse with the fewest skips, by dynamic programming over (words read,
  // phones read); a prefix ends at the last word heard.
  const size_t n = prons.size(), m = heard.size();
  constexpr int kUnreached = std::numeric_limits<int>::max();
  std::vector<std::vector<int>> skips(n + 1, std::vector<int>(m + 1, kUnreached));
  std::vector<std::vector<char>> heard_word(n + 1, std::vector<char>(m + 1, 0));  // how (i, p) was reached
  skips[0][0] = 0;
  for (size_t i = 0; i < n; ++i)
    for (size_t p = 0; p <= m; ++p) {
      if (skips[i][p] == kUnreached) continue;
      const size_t len = prons[i].size();
      bool fits = p + len <= m;
      for (size_t j = 0; fits && j < len; ++j) fits = segs[heard[p + j]].phone == prons[i][j];
      if (fits && skips[i][p] <= skips[i + 1][p + len]) {
        skips[i + 1][p + len] = skips[i][p];
        heard_word[i + 1][p + len] = 1;
      }
      if (skips[i][p] + 1 < skips[i + 1][p]) {
        skips[i + 1][p] = skips[i][p] + 1;
        heard_word[i + 1][p] = 0;
      }
    }
  size_t used = n;
  if (prefix) {
    used = 0;
    for (size_t i = 1; i <= n; ++i)
      if (skips[i][m] != kUnreached && heard_word[i][m] && (used == 0 || skips[i][m] < skips[used][m]))
        used = i;
  }
  if (used == 0 || skips[used][m] == kUnreached || (!impl_->near_miss && skips[used][m] != 0)) {
    size_t expected = 0;
    for (const auto& p : prons) expected += p.size();
    throw Error("the aligner matched " + std::to_string(m) + " of the transcript's " +
                std::to_string(expected) + " phones");
  }
  std::vector<bool> word_heard(used, false);
  for (size_t i = used, p = m; i > 0; --i) {
    if (heard_word[i][p]) {
      word_heard[i - 1] = true;
      p -= prons[i - 1].size();
      for (size_t j = 0; j < prons[i - 1].size(); ++j) segs[heard[p + j]].word = i - 1;
    }
  }
  const size_t heard_words = static_cast<size_t>(std::count(word_heard.begin(), word_heard.end(), true));
  SphinxAlignment out;
  out.score = score;
  out.words_used = used;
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
  std::vector<int64_t> seg_start(segs.size()), seg_end(segs.size());
  int64_t at = 0;
  for (size_t i = 0; i < segs.size(); ++i) {
    int64_t end = i + 1 == segs.size() ? t.duration_ns() : toNs(segs[i + 1].sf);
    if (end < at) end = at;
    seg_start[i] = at;
    seg_end[i] = end;
    const std::string& ph = segs[i].phone;
    if (!t.phones.empty() && t.phones.back().name == "pau" && ph == "pau")
      t.phones.back().end_ns = end;
    else
      t.phones.push_back({ph, at, end});
    at = end;
  }
  if (t.phones.front().start_ns != 0) t.phones.front().start_ns = 0;
  // Words heard, and the places between them where the audio parts from
  // the transcript: in each gap between two heard words, the skipped words
  // and the loop's speech. Skipped words with speech in their gap were
  // changed; without, left out; speech with no skipped word was added.
  struct Gap {
    std::vector<size_t> skipped;
    int64_t extra_start = -1, extra_end = -1;
    int64_t at = 0;  // the end of the word before the gap
  };
  std::vector<Gap> gaps(1);
  size_t next_word = 0;  // the first word not placed yet
  size_t current = std::numeric_limits<size_t>::max(), in_word = 0;
  for (size_t i = 0; i < segs.size(); ++i) {
    const Seg& sg = segs[i];
    if (sg.kind == SegKind::kExtra) {
      Gap& g = gaps.back();
      if (g.extra_start < 0) g.extra_start = seg_start[i];
      g.extra_end = seg_end[i];
    } else if (sg.kind == SegKind::kWord) {
      if (sg.word != current) {  // (a pause may come between a word's phones)
        for (; next_word < sg.word; ++next_word) gaps.back().skipped.push_back(next_word);
        t.words.push_back({words[sg.word], seg_start[i], seg_end[i]});
        next_word = sg.word + 1;
        current = sg.word;
        in_word = 0;
      }
      t.words.back().end_ns = seg_end[i];
      if (++in_word == prons[sg.word].size()) gaps.push_back(Gap{{}, -1, -1, seg_end[i]});
    }
  }
  for (; next_word < used; ++next_word) gaps.back().skipped.push_back(next_word);
  size_t heard_before = 0;
  for (const Gap& g : gaps) {
    const bool extra = g.extra_start >= 0;
    for (size_t k : g.skipped)
      out.mismatches.push_back(
          {extra ? TranscriptMismatch::Kind::kChanged : TranscriptMismatch::Kind::kMissing, k, words[k],
           extra ? g.extra_start : g.at, extra ? g.extra_end : g.at});
    if (extra && g.skipped.empty() && g.extra_end - g.extra_start >= kMinExtraNs)
      out.mismatches.push_back({TranscriptMismatch::Kind::kExtra,
                                heard_before < t.words.size() ? heard_before : used, "", g.extra_start,
                                g.extra_end});
    ++heard_before;
  }
  // kExtra's `word`: the transcript index of the heard word after the gap.
  for (auto& mm : out.mismatches)
    if (mm.kind == TranscriptMismatch::Kind::kExtra && mm.word < t.words.size()) {
      size_t k = 0, seen = 0;
      for (; k < used; ++k)
        if (word_heard[k] && seen++ == mm.word) break;
      mm.word = k;
    }
  if (heard_words * 2 < used || out.mismatches.size() > 2 + used / 10)
    throw Error("the audio does not fit the transcript (" + std::to_string(heard_words) + " of its " +
                std::to_string(used) + " words were heard: " + describeMismatches(out.mismatches, words, 0) +
                ")");
  out.festival_words = from_fallback;

  // Confidence: the free phone loop over the same audio, frame by frame
  // against the alignment's phones (a goodness-of-pronunciation measure;
  // PocketSphinx 0.8 has no posterior for an FSG path).
  const int64_t frames = segs.empty() ? 0 : segs.back().ef;
  std::vector<std::string> loop_phone(static_cast<size_t>(frames));
  if (!impl_->confidence) return out;
  // Context-independent phones: the triphone loop is ~100x slower.
  if (impl_->ensureLoop() && ps_start_utt(impl_->loop) >= 0) {
    ps_process_raw(impl_->loop, samples, static_cast<size_t>(count), FALSE, TRUE);
    ps_end_utt(impl_->loop);
    for (ps_seg_t* s = ps_seg_iter(impl_->loop); s != nullptr; s = ps_seg_next(s)) {
      int sf = 0, ef = 0;
      ps_seg_frames(s, &sf, &ef);
      for (int64_t f = std::max(0, sf); f <= ef && f < frames; ++f)
        loop_phone[static_cast<size_t>(f)] = ps_seg_word(s);
    }
  }
  int64_t speech = 0, agree = 0;
  std::vector<int64_t> word_frames(used, 0), word_agree(used, 0);
  for (const auto& sg : segs) {
    if (sg.kind != SegKind::kWord) continue;
    const std::vector<std::string> model = modelPhones(sg.phone);
    for (int64_t f = sg.sf; f < sg.ef && f < frames; ++f) {
      const bool same =
          std::find(model.begin(), model.end(), loop_phone[static_cast<size_t>(f)]) != model.end();
      ++speech;
      ++word_frames[sg.word];
      agree += same;
      word_agree[sg.word] += same;
    }
  }
  for (size_t k = 0; k < used; ++k)
    if (word_heard[k])
      out.word_confidence.push_back(word_frames[k] > 0 ? static_cast<double>(word_agree[k]) / word_frames[k]
                                                       : 0.0);
  out.confidence = speech > 0 ? static_cast<double>(agree) / speech : 0.0;
  return out;
}

double SphinxAligner::scoreTimeline(const int16_t* samples, int64_t count, const UtteranceTimeline& timeline,
                                    std::vector<double>* word_confidence) {
  word_confidence->assign(timeline.words.size(), 0.0);
  if (!impl_->ensureLoop() || ps_start_utt(impl_->loop) < 0) return 0;
  ps_process_raw(impl_->loop, samples, static_cast<size_t>(count), FALSE, TRUE);
  ps_end_utt(impl_->loop);
  const int64_t frames = count * kFrameRate / impl_->rate + 1;
  std::vector<std::string> heard(static_cast<size_t>(frames));
  for (ps_seg_t* s = ps_seg_iter(impl_->loop); s != nullptr; s = ps_seg_next(s)) {
    int sf = 0, ef = 0;
    ps_seg_frames(s, &sf, &ef);
    for (int64_t f = std::max(0, sf); f <= ef && f < frames; ++f)
      heard[static_cast<size_t>(f)] = ps_seg_word(s);
  }
  // A time's frame: the one whose start (frame * 10 ms) is nearest.
  auto frameOf = [&](int64_t ns) { return std::min<int64_t>(frames, (ns + 5000000) / 10000000); };
  int64_t speech = 0, agree = 0;
  std::vector<int64_t> word_frames(timeline.words.size(), 0), word_agree(timeline.words.size(), 0);
  size_t w = 0;
  for (const auto& p : timeline.phones) {
    const std::vector<std::string> model = modelPhones(p.name);
    if (model.empty()) continue;  // a pause
    while (w < timeline.words.size() && timeline.words[w].end_ns <= p.start_ns &&
           timeline.words[w].end_ns < p.end_ns)
      ++w;
    const bool in_word = w < timeline.words.size() && p.start_ns >= timeline.words[w].start_ns &&
                         p.end_ns <= timeline.words[w].end_ns;
    for (int64_t f = frameOf(p.start_ns); f < frameOf(p.end_ns); ++f) {
      const bool same = std::find(model.begin(), model.end(), heard[static_cast<size_t>(f)]) != model.end();
      ++speech;
      agree += same;
      if (in_word) {
        ++word_frames[w];
        word_agree[w] += same;
      }
    }
  }
  for (size_t k = 0; k < timeline.words.size(); ++k)
    (*word_confidence)[k] = word_frames[k] > 0 ? static_cast<double>(word_agree[k]) / word_frames[k] : 0.0;
  return speech > 0 ? static_cast<double>(agree) / speech : 0.0;
}

}  // namespace miketalk
