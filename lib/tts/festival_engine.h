// SPDX-License-Identifier: LGPL-2.1-or-later
// FestivalEngine: the one owner of Festival in the process (DESIGN.md,
// Threads and state). Festival runs in a helper process of its own
// (miketalk-festival-helper, festival_helper.h) that one worker thread here
// drives over pipes; any number of callers queue requests to it and take
// results back utterance by utterance. A crash or runaway in Festival takes
// only the helper: the engine reports the utterance it was on as a warning
// of that job, starts a new helper and goes on with the next utterance. A
// job cancelled mid-utterance has its helper killed after a short grace
// (docs/festivalsrc.md, "Festival in its own process").
//
// User text never reaches Festival's Scheme evaluator: it goes into Festival's
// tokenizer as data (EST_TokenStream over the text, Festival's own
// tts_chunk_stream utterance chunking), and synthesis is applied by calls the
// engine builds as LISP objects, never by reading a string. Voice names are
// checked against the voices Festival lists; the rate is range-checked here.
#pragma once

#include <condition_variable>
#include <cstdint>
#include <deque>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <vector>

#include "timeline/utterance.h"

namespace miketalk {

// Speaking-rate factor: 2.0 speaks twice as fast (half the duration), 0.5 half
// as fast. Outside this range Festival's duration models and HTS's frame
// period stop giving intelligible speech.
constexpr double kMinSpeakingRate = 0.25;
constexpr double kMaxSpeakingRate = 4.0;

struct SynthesisRequest {
  std::string text;   // UTF-8; invalid bytes and control characters are spoken as spaces
  std::string voice;  // one of FestivalEngine::voices()
  double rate = 1.0;  // kMinSpeakingRate..kMaxSpeakingRate
  // Utterances to chunk but not synthesise before the first one returned (a
  // source restarting after a seek skips what comes before the seek point).
  uint64_t skip_utterances = 0;
};

struct SynthesizedUtterance {
  // id: the utterance's index in the request's text (0 for the first,
  // counting skipped ones). Phones cover the audio exactly.
  UtteranceTimeline timeline;
  std::vector<int16_t> samples;  // mono, timeline.sample_rate
};

class FestivalEngine;

// One request's results, shared by the caller and the engine's worker. The
// worker stays at most kLookahead utterances ahead of the caller.
class SynthesisJob {
 public:
  static constexpr size_t kLookahead = 2;

  enum class Next {
    kUtterance,    // *out holds the next utterance
    kEnd,          // the text is done (or the job was cancelled)
    kInterrupted,  // interrupt() was called; nothing was taken
    kError,        // Festival failed for the whole request; see error()
    kPending,      // poll() only: nothing ready yet, the worker is still on it
  };

  // Blocks until the next utterance is ready, the text ends, the job fails or
  // is interrupted.
  Next next(SynthesizedUtterance* out);

  // next() without waiting: kPending when the next utterance is not ready
  // yet (a live source keeps sending silence meanwhile). Never kInterrupted.
  Next poll(SynthesizedUtterance* out);

  // Wakes a blocked next() and makes next() return kInterrupted until
  // resume() (GstBaseSrc unlock / unlock_stop). The worker keeps working.
  void interrupt();
  void resume();

  // The worker drops the job at its next step (within one utterance's
  // synthesis); next() returns kEnd from now on.
  void cancel();
  bool cancelled() const;

  // Problems that cost part of the text (an utterance Festival failed on),
  // in order; taking them clears the list.
  std::vector<std::string> takeWarnings();
  std::string error() const;

  // Samples of all utterances this job synthesised, once the whole text is
  // done (skipped utterances not counted); nullopt before.
  std::optional<int64_t> totalSamples() const;

  const SynthesisRequest& request() const { return request_; }

 private:
  friend class FestivalEngine;
  explicit SynthesisJob(SynthesisRequest request) : request_(std::move(request)) {}

  // Called by the worker.
  bool wantsWork() const;  // under mutex_
  void deliver(SynthesizedUtterance u);
  void warn(std::string message);
  void finish();
  void fail(std::string message);

  const SynthesisRequest request_;
  FestivalEngine* engine_ = nullptr;

  mutable std::mutex mutex_;  // guards everything below
  std::condition_variable changed_;
  std::deque<SynthesizedUtterance> ready_;
  std::vector<std::string> warnings_;
  std::string error_;
  int64_t samples_done_ = 0;
  bool finished_ = false;
  bool failed_ = false;
  bool cancelled_ = false;
  bool interrupted_ = false;
};

class FestivalEngine {
 public:
  // The process's engine; the first call starts the worker thread, which
  // starts the helper (Festival's initialisation, about 0.3 s, happens in
  // it); later calls return at once. At exit the worker kills the helper.
  static FestivalEngine& instance();

  FestivalEngine(const FestivalEngine&) = delete;
  FestivalEngine& operator=(const FestivalEngine&) = delete;

  // Installed voices as Festival lists them (voice.list); waits for the
  // helper to start. Throws miketalk::Error when Festival could not be
  // started (voice_directory.h lists them without starting it).
  std::vector<std::string> voices();

  // bestVoice() of voices(). Throws
  // miketalk::Error when no voice is installed.
  std::string defaultVoice();

  // Throw miketalk::Error saying what is wrong and how to fix it: a voice not
  // in voices() (the message lists the installed ones), a rate outside
  // kMinSpeakingRate..kMaxSpeakingRate (the message gives the range).
  void checkVoice(const std::string& voice);
  static void checkRate(double rate);

  // Checks voice and rate (throws as above) and queues the request.
  std::shared_ptr<SynthesisJob> submit(SynthesisRequest request);

  // Every phone of the phone set `voice` uses (selecting the voice), and the
  // set's name. Blocks until the worker has done it.
  std::vector<std::string> phoneSetPhones(const std::string& voice, std::string* phone_set_name);

  // `voice`'s pronunciation of each word (Festival's lexicon, then its
  // letter-to-sound rules), in the voice's phone set: one list per word,
  // empty for a word Festival cannot say. The words reach Festival's lexicon
  // lookup as data, never its evaluator. Blocks until the worker has done it;
  // throws miketalk::Error for an unknown voice or when Festival fails.
  std::vector<std::vector<std::string>> pronunciations(const std::string& voice,
                                                       const std::vector<std::string>& words);

  // The sample rate of `voice`'s audio (a live source must announce its caps
  // before it has anything to say). Festival has no query for it, so the
  // worker synthesises one short word once per voice; later calls return the
  // cached rate. Throws miketalk::Error for an unknown voice or when Festival
  // fails.
  int voiceSampleRate(const std::string& voice);

 private:
  FestivalEngine();
  friend class SynthesisJob;
  void wake();
  static void quiesceAtExit();

 public:
  struct Worker;  // defined in festival_engine.cc

 private:
  std::unique_ptr<Worker> worker_;
  std::mutex rates_mutex_;                          // guards rates_
  std::vector<std::pair<std::string, int>> rates_;  // voiceSampleRate's cache
};

}  // namespace miketalk
