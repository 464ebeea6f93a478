// SPDX-License-Identifier: LGPL-2.1-or-later
#include "tts/festival_session.h"

#include <festival.h>
#include <lexicon.h>
#include <text.h>
#include <EST_wave_aux.h>

#include <csetjmp>
#include <cstdlib>
#include <cstring>
#include <map>
#include <type_traits>
#include <utility>

#include "common/error.h"
#include "tts/text_input.h"
#include "tts/timeline_builder.h"

// The Scheme garbage collector's scan origin (speech_tools siod/slib.cc);
// not declared in the installed headers.
extern LISP* stack_start_ptr;

namespace miketalk {

namespace {

// Scheme heap in cells (about 32 bytes each, all touched at start-up).
// Festival's own binary takes 10 M cells (330 MB resident); both Debian US
// voices loaded and a 200-token utterance use under 200 k, and the engine
// collects after every utterance.
constexpr int kHeapCells = 2000000;

// Text fed to Festival's chunker at a time (text_input.h).
constexpr size_t kPieceBytes = 4096;

// Festival reports errors by longjmp to *est_errjmp (or exit() when none is
// set). Runs fn with a jump target here, like festival_eval_command does, and
// returns false when Festival raised an error. fn's own frames are skipped
// by the longjmp, so callers keep objects with destructors outside it.
bool runGuarded(void (*fn)(void*), void* context) {
  jmp_buf* saved_target = est_errjmp;
  long saved_ok = errjmp_ok;
  jmp_buf* target = static_cast<jmp_buf*>(std::malloc(sizeof(jmp_buf)));
  est_errjmp = target;
  errjmp_ok = 1;
  volatile bool ok = true;
  if (setjmp(*target) == 0)
    fn(context);
  else
    ok = false;
  std::free(target);
  est_errjmp = saved_target;
  errjmp_ok = saved_ok;
  return ok;
}

template <typename Fn>
bool guarded(Fn& fn) {
  // What fn captures lives in the caller's frame, which the longjmp does not
  // skip, but the closure itself must not need destroying either: reference
  // captures and plain values only. (fn's own body must still keep objects
  // with destructors out: the compiler cannot check that.)
  static_assert(std::is_trivially_destructible_v<Fn>,
                "a function run under Festival's jump target captures an object with a destructor");
  return runGuarded([](void* p) { (*static_cast<Fn*>(p))(); }, &fn);
}

// Calls are built as LISP lists from interned names and data objects: the
// evaluator only ever sees (function 'argument ...), never text to read.
LISP call(const char* function, LISP args = NIL) { return leval(cons(rintern(function), args), NIL); }

LISP quoted(LISP value) { return cons(quote(value), NIL); }

void setParameter(const char* name, LISP value) {
  call("Parameter.set", cons(quote(rintern(name)), cons(quote(value), NIL)));
}

// Protected roots: LISP values the worker keeps between Festival calls.
LISP g_collected = NIL;     // token utterances signalled by the chunker, newest first
LISP g_hts_params = NIL;    // the current HTS voice's own hts_engine_params
LISP g_synthesizing = NIL;  // the utterance being synthesised

void ignoreToken(EST_Item*) {}
void collectUtterance(LISP utt) { g_collected = cons(utt, g_collected); }

EST_String tokenSetting(const char* variable, const EST_String& fallback) {
  LISP v = siod_get_lval(variable, NULL);
  return v == NIL ? fallback : EST_String(get_c_string(v));
}

void setTokenizerFromVoice(EST_TokenStream& ts) {
  // The settings Festival's own tts_file_raw gives its token stream: the
  // current voice's token.* variables, or the EST defaults.
  ts.set_WhiteSpaceChars(tokenSetting("token.whitespace", EST_Token_Default_WhiteSpaceChars));
  ts.set_PunctuationSymbols(tokenSetting("token.punctuation", EST_Token_Default_PunctuationSymbols));
  ts.set_PrePunctuationSymbols(tokenSetting("token.prepunctuation", EST_Token_Default_PrePunctuationSymbols));
  ts.set_SingleCharSymbols(tokenSetting("token.singlecharsymbols", EST_Token_Default_SingleCharSymbols));
}

bool hasTokens(LISP utt) {
  if (utt == NIL) return false;
  EST_Utterance* u = get_c_utt(utt);
  return u->relation_present("Token") && u->relation("Token")->length() > 0;
}

}  // namespace

struct FestivalChunker::State {
  std::string text;
  size_t position = 0;
  bool text_done = false;
  LISP carry = NIL;    // the unfinished utterance Festival's chunker hands back
  LISP pending = NIL;  // finished token utterances, in order

  State() {
    gc_protect(&carry);
    gc_protect(&pending);
  }
  ~State() {
    gc_unprotect(&carry);
    gc_unprotect(&pending);
  }
};

FestivalChunker::FestivalChunker(std::unique_ptr<State> state) : state_(std::move(state)) {}
FestivalChunker::~FestivalChunker() = default;

bool FestivalChunker::hasUtterance() const { return state_->pending != NIL; }
bool FestivalChunker::done() const { return state_->text_done && state_->pending == NIL; }

std::unique_ptr<FestivalSession> FestivalSession::start(void* stack_top, std::string* error) {
  // Under a jump target: an error in init.scm, siteinit.scm or the user's
  // ~/.festivalrc would otherwise exit() the whole process.
  auto initialize = [] { festival_initialize(/*load_init_files=*/1, kHeapCells); };
  if (!guarded(initialize)) {
    *error =
        "Festival failed to initialise (an error in its init.scm, siteinit.scm or ~/.festivalrc); run "
        "`festival -b '(voice.list)'` to see it.";
    return nullptr;
  }
  // init_storage() took a stack address inside festival_initialize; the
  // caller's outermost frame is above every later Festival call, so the
  // collector sees all of their LISP locals.
  stack_start_ptr = static_cast<LISP*>(stack_top);
  gc_protect(&g_collected);
  gc_protect(&g_hts_params);
  gc_protect(&g_synthesizing);

  std::unique_ptr<FestivalSession> session(new FestivalSession());
  LISP list = NIL;
  auto listVoices = [&] { list = call("voice.list"); };
  if (!guarded(listVoices)) {
    *error = "Festival could not list its voices (voice.list failed); check the festival installation.";
    return nullptr;
  }
  for (LISP l = list; l != NIL; l = cdr(l)) session->voices_.push_back(get_c_string(car(l)));
  return session;
}

FestivalSession::~FestivalSession() = default;

bool FestivalSession::selectVoice(const std::string& voice, std::string* error) {
  if (voice == current_voice_) return true;
  // Only names from voices_ get here (FestivalEngine checks them first), so
  // the symbol voice_<name> is one Festival defined for an installed voice.
  const std::string function = "voice_" + voice;
  // Under the jump target only Festival calls and LISP values (no object
  // with a destructor in the guarded frame); read into C++ afterwards.
  struct Selection {
    const char* function;
    LISP stretch, method, description;
  } sel{function.c_str(), NIL, NIL, NIL};
  gc_protect(&sel.stretch);
  gc_protect(&sel.method);
  gc_protect(&sel.description);
  auto select = [](void* context) {
    Selection& a = *static_cast<Selection*>(context);
    call(a.function);
    a.stretch = ft_get_param("Duration_Stretch");
    a.method = ft_get_param("Synth_Method");
    a.description = call("PhoneSet.description", quoted(cons(rintern("name"), NIL)));
  };
  bool selected = runGuarded(select, &sel);
  double stretch = 1.0;
  bool hts = false;
  std::string phone_set;
  if (selected) {
    stretch = (sel.stretch != NIL && numberp(sel.stretch) != NIL) ? get_c_float(sel.stretch) : 1.0;
    hts = sel.method != NIL && std::strcmp(get_c_string(sel.method), "HTS") == 0;
    g_hts_params = hts ? siod_get_lval("hts_engine_params", NULL) : NIL;
    LISP entry = sel.description != NIL ? car(sel.description) : NIL;
    if (entry != NIL && cdr(entry) != NIL) phone_set = get_c_string(car(cdr(entry)));
  }
  gc_unprotect(&sel.stretch);
  gc_unprotect(&sel.method);
  gc_unprotect(&sel.description);
  if (!selected) {
    current_voice_.clear();
    *error = "Festival failed to load voice \"" + voice + "\"; reinstall its package or pick another voice.";
    return false;
  }
  current_voice_ = voice;
  voice_duration_stretch_ = stretch > 0 ? stretch : 1.0;
  voice_is_hts_ = hts;
  phone_set_ = phone_set;
  return true;
}

std::vector<std::string> FestivalSession::phoneSetPhones(std::string* phone_set_name) {
  std::vector<std::string> phones;
  *phone_set_name = phone_set_;
  PhoneSet* set = phoneset_name_to_set(phone_set_.c_str());
  if (set == nullptr) return phones;
  for (LISP l = set->get_phones(); l != NIL; l = cdr(l)) phones.push_back(get_c_string(car(car(l))));
  return phones;
}

std::vector<std::vector<std::string>> FestivalSession::pronunciations(const std::vector<std::string>& words) {
  std::vector<std::vector<std::string>> out;
  for (const std::string& word : words) {
    // As in selectVoice: only Festival calls and LISP values under the jump
    // target; the entry (word pos syllables) is read afterwards.
    struct Lookup {
      const EST_String* word;
      LISP entry;
    };
    const EST_String w(word.c_str());
    Lookup lookup{&w, NIL};
    gc_protect(&lookup.entry);
    auto look = [](void* context) {
      Lookup& l = *static_cast<Lookup*>(context);
      l.entry = lex_lookup_word(*l.word, NIL);
    };
    std::vector<std::string> phones;
    // (word pos ((phones stress) ...)): every syllable's phones in order.
    LISP e = lookup.entry;
    if (runGuarded(look, &lookup) && (e = lookup.entry, CONSP(e)) && CONSP(cdr(e)) && CONSP(cdr(cdr(e)))) {
      for (LISP s = car(cdr(cdr(e))); CONSP(s); s = cdr(s))
        for (LISP p = CONSP(car(s)) ? car(car(s)) : NIL; CONSP(p); p = cdr(p))
          if (SYMBOLP(car(p))) phones.push_back(get_c_string(car(p)));
    }
    gc_unprotect(&lookup.entry);
    out.push_back(std::move(phones));
  }
  return out;
}

std::unique_ptr<FestivalChunker> FestivalSession::newChunker(const std::string& text) {
  auto state = std::make_unique<FestivalChunker::State>();
  state->text = text;
  return std::unique_ptr<FestivalChunker>(new FestivalChunker(std::move(state)));
}

void FestivalSession::feed(FestivalChunker& chunker) {
  FestivalChunker::State& s = *chunker.state_;
  if (s.text_done) return;
  size_t end = nextPieceEnd(s.text, s.position, kPieceBytes);
  EST_String piece(s.text.substr(s.position, end - s.position).c_str());
  s.position = end;

  EST_TokenStream ts;
  ts.open_string(piece);
  setTokenizerFromVoice(ts);
  g_collected = NIL;
  auto chunk = [&] {
    LISP eou_tree = siod_get_lval("eou_tree", NULL);
    // Festival's own chunker (tts_file_raw): it predicts utterance ends with
    // eou_tree and hands back the unfinished utterance for the next piece.
    s.carry = tts_chunk_stream(ts, ignoreToken, collectUtterance, eou_tree, s.carry);
  };
  guarded(chunk);  // a failed piece keeps what was chunked before the error
  s.pending = append(s.pending, reverse(g_collected));
  g_collected = NIL;
  ts.close();

  if (s.position >= s.text.size()) {
    // The last utterance: Festival's chunker cannot know it ended, we do.
    s.text_done = true;
    if (hasTokens(s.carry)) s.pending = append(s.pending, cons(s.carry, NIL));
    s.carry = NIL;
  }
}

std::string FestivalSession::nextUtteranceText(const FestivalChunker& chunker) const {
  const FestivalChunker::State& s = *chunker.state_;
  std::string text;
  if (s.pending == NIL) return text;
  EST_Utterance* u = get_c_utt(car(s.pending));
  if (!u->relation_present("Token")) return text;
  for (EST_Item* t = u->relation("Token")->head(); t != 0; t = inext(t)) {
    if (!text.empty()) text += ' ';
    text += std::string(t->S("prepunctuation", "").str()) + t->name().str() + t->S("punc", "").str();
  }
  return text;
}

void FestivalSession::skipUtterance(FestivalChunker& chunker) {
  FestivalChunker::State& s = *chunker.state_;
  if (s.pending != NIL) s.pending = cdr(s.pending);
}

bool FestivalSession::synthesizeUtterance(FestivalChunker& chunker, double rate,
                                          const std::map<std::string, std::string>& spellings,
                                          SynthesizedUtterance* out, std::string* error) {
  FestivalChunker::State& s = *chunker.state_;
  out->samples.clear();
  out->timeline = UtteranceTimeline();
  if (s.pending == NIL) return true;
  g_synthesizing = car(s.pending);
  s.pending = cdr(s.pending);
  if (!hasTokens(g_synthesizing)) {
    g_synthesizing = NIL;
    return true;
  }

  // Only Festival calls run under the jump target, with nothing in their
  // frame that has a destructor (a longjmp out of it would skip it): the
  // results are read from the utterance afterwards, in plain C++.
  struct SynthesisCall {
    double duration_stretch;
    bool hts;
    double rate;
  } call_args{voice_duration_stretch_ / rate, voice_is_hts_, rate};
  auto synthesize = [](void* context) {
    const SynthesisCall& a = *static_cast<const SynthesisCall*>(context);
    setParameter("Duration_Stretch", flocons(a.duration_stretch));
    if (a.hts) {
      // HTS ignores Duration_Stretch: its speed is the engine's -r option.
      LISP params = NIL;
      for (LISP l = g_hts_params; l != NIL; l = cdr(l))
        if (std::strcmp(get_c_string(car(car(l))), "-r") != 0) params = cons(car(l), params);
      params = cons(cons(strintern("-r"), cons(flocons(a.rate), NIL)), reverse(params));
      siod_set_lval("hts_engine_params", params);
    }
    call("utt.synth", quoted(g_synthesizing));
  };
  bool festival_ok = runGuarded(synthesize, &call_args);

  std::vector<FestivalSegment> segments;
  std::vector<FestivalWord> words;
  std::vector<FestivalAccent> accents;
  int sample_rate = 0;
  bool ok = true;
  EST_Utterance* u = festival_ok ? get_c_utt(g_synthesizing) : nullptr;
  if (u == nullptr) {
    ok = false;
  } else if (!u->relation_present("Segment") || !u->relation_present("Wave") ||
             u->relation("Wave")->head() == 0) {
    // No speech in this utterance (or no wave: reported below).
    ok = u->relation_present("Segment") && u->relation("Segment")->length() == 0;
  } else {
    std::map<EST_Item*, int> index;
    for (EST_Item* seg = u->relation("Segment")->head(); seg != 0; seg = inext(seg)) {
      index[seg] = static_cast<int>(segments.size());
      segments.push_back({seg->name().str(), seg->F("end", 0.0f)});
    }
    if (u->relation_present("Word")) {
      for (EST_Item* w = u->relation("Word")->head(); w != 0; w = inext(w)) {
        FestivalWord word{w->name().str(), -1, -1};
        // A word that is its token's only word takes the user's spelling of
        // the token (café, not Festival's cafe: festival_text.h).
        EST_Item* in_token = as(w, "Token");
        EST_Item* token = in_token ? parent(in_token) : 0;
        // (Festival keeps a token's punctuation as a daughter that is no
        // word: only daughters still in the Word relation count.)
        int token_words = 0;
        for (EST_Item* d = token ? daughter1(token) : 0; d != 0; d = inext(d))
          if (as(d, "Word") != 0) ++token_words;
        if (token && token_words == 1) {
          auto spelled = spellings.find(token->name().str());
          if (spelled != spellings.end()) word.text = spelled->second;
        }
        EST_Item* structure = as(w, "SylStructure");
        EST_Item* first_syl = structure ? daughter1(structure) : 0;
        EST_Item* last_syl = structure ? daughtern(structure) : 0;
        EST_Item* first_seg = first_syl ? as(daughter1(first_syl), "Segment") : 0;
        EST_Item* last_seg = last_syl ? as(daughtern(last_syl), "Segment") : 0;
        if (first_seg && last_seg && index.count(first_seg) && index.count(last_seg)) {
          word.first_segment = index[first_seg];
          word.last_segment = index[last_seg];
        }
        // Pitch accents: the syllable's IntEvents in the Intonation relation
        // (what Festival's own tobi_accent feature reads).
        for (EST_Item* syl = first_syl; syl != 0; syl = inext(syl)) {
          EST_Item* in_intonation = as(syl, "Intonation");
          EST_Item* syl_first = as(daughter1(syl), "Segment");
          EST_Item* syl_last = as(daughtern(syl), "Segment");
          if (in_intonation == 0 || !syl_first || !syl_last || !index.count(syl_first) || !index.count(syl_last))
            continue;
          for (EST_Item* event = daughter1(in_intonation); event != 0; event = inext(event)) {
            if (!isPitchAccent(event->name().str())) continue;
            accents.push_back({event->name().str(), static_cast<int>(words.size()), index[syl_first],
                               index[syl_last]});
            break;  // one accent per syllable
          }
        }
        words.push_back(word);
      }
    }
    EST_Wave* wave_data = wave(u->relation("Wave")->head()->f("wave"));
    sample_rate = wave_data->sample_rate();
    out->samples.resize(wave_data->num_samples());
    for (int i = 0; i < wave_data->num_samples(); ++i) out->samples[i] = wave_data->a_no_check(i, 0);
  }
  g_synthesizing = NIL;
  user_gc(NIL);  // frees the utterance and its wave now, as Festival's tts does
  if (!festival_ok || !ok) {
    out->samples.clear();
    *error = festival_ok ? "Festival produced no audio for an utterance" : "Festival failed on an utterance";
    return false;
  }
  if (out->samples.empty()) return true;
  try {
    out->timeline =
        buildUtteranceTimeline(segments, words, sample_rate, static_cast<int64_t>(out->samples.size()), accents);
  } catch (const Error& e) {
    out->samples.clear();
    *error = e.describe();
    return false;
  }
  out->timeline.voice = current_voice_;
  out->timeline.phone_set = phone_set_;
  return true;
}

}  // namespace miketalk
