// SPDX-License-Identifier: LGPL-2.1-or-later
#include "align/sphinx_aligner.h"

#include <pocketsphinx.h>
#include <glib.h>
#include <sphinxbase/err.h>
#include <sphinxbase/fsg_model.h>

#include <algorithm>
#include <cctype>
#include <cstring>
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
  static const std::set<std::string> kModel = {"aa", "ae", "ah", "ao", "aw", "ay", "b",  "ch", "d",  "dh",
                                               "eh", "er", "ey", "f",  "g",  "hh", "ih", "iy", "jh", "k",
                                               "l",  "m",  "n",  "ng", "ow", "oy", "p",  "r",  "s",  "sh",
                                               "t",  "th", "uh", "uw", "v",  "w",  "y",  "z",  "zh"};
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
  size_t n_phones = 0;
  for (const auto& pron : prons) n_phones += pron.size();
  // A new search name each time: replacing the current search in place is
  // what broke a second alignment on one decoder.
  const std::string search = "align" + std::to_string(impl_->searches++);
  fsg_model_t* fsg = fsg_model_init(search.c_str(), ps_get_logmath(impl_->ps),
                                    static_cast<float32>(cmd_ln_float32_r(impl_->config, "-lw")),
                                    static_cast<int32>(n_phones + 1));
  fsg->start_state = 0;
  fsg->final_state = static_cast<int32>(n_phones);
  int32 state = 0;
  for (size_t k = 0; k < prons.size(); ++k) {
    for (const auto& ph : prons[k]) {
      std::string name = "ph_" + ph;
      if (impl_->phone_words.insert(name).second) {
        std::string model;
        for (const auto& m : modelPhones(ph)) model += (model.empty() ? "" : " ") + m;
        ps_add_word(impl_->ps, name.c_str(), model.c_str(), 0);
      }
      fsg_model_trans_add(fsg, state, state + 1, 0, fsg_model_word_add(fsg, name.c_str()));
      ++state;
    }
    if (prefix && state != fsg->final_state) fsg_model_null_trans_add(fsg, state, fsg->final_state, 0);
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
  size_t got = 0;
  for (const auto& s : segs) got += s.phone != "pau";
  if (prefix) {
    // The words the decoder went through: the prefix whose phones it matched.
    size_t phones = 0, n = 0;
    while (n < prons.size() && phones + prons[n].size() <= got) phones += prons[n++].size();
    words.resize(n);
    prons.resize(n);
  }
  size_t expected = 0;
  for (const auto& p : prons) expected += p.size();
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
  out.festival_words = from_fallback;

  // Confidence: the free phone loop over the same audio, frame by frame
  // against the alignment's phones (a goodness-of-pronunciation measure;
  // PocketSphinx 0.8 has no posterior for an FSG path).
  const int64_t frames = segs.empty() ? 0 : segs.back().ef;
  std::vector<std::string> heard(static_cast<size_t>(frames));
  if (!impl_->confidence) return out;
  // Context-independent phones: the triphone loop is ~100x slower.
  if (impl_->ensureLoop() && ps_start_utt(impl_->loop) >= 0) {
    ps_process_raw(impl_->loop, samples, static_cast<size_t>(count), FALSE, TRUE);
    ps_end_utt(impl_->loop);
    for (ps_seg_t* s = ps_seg_iter(impl_->loop); s != nullptr; s = ps_seg_next(s)) {
      int sf = 0, ef = 0;
      ps_seg_frames(s, &sf, &ef);
      for (int64_t f = std::max(0, sf); f <= ef && f < frames; ++f)
        heard[static_cast<size_t>(f)] = ps_seg_word(s);
    }
  }
  int64_t speech = 0, agree = 0, word_frames = 0, word_agree = 0;
  in_word = 0;
  word = 0;
  for (const auto& sg : segs) {
    if (sg.phone == "pau") continue;
    const std::vector<std::string> model = modelPhones(sg.phone);
    for (int64_t f = sg.sf; f < sg.ef && f < frames; ++f) {
      const bool same = std::find(model.begin(), model.end(), heard[static_cast<size_t>(f)]) != model.end();
      ++speech;
      ++word_frames;
      agree += same;
      word_agree += same;
    }
    if (++in_word == prons[word].size()) {
      out.word_confidence.push_back(word_frames > 0 ? static_cast<double>(word_agree) / word_frames : 0.0);
      word_frames = word_agree = 0;
      in_word = 0;
      ++word;
    }
  }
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
