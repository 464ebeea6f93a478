// SPDX-License-Identifier: LGPL-2.1-or-later
// The schedule of a live festivalsrc (docs/live.md, "The live model"): what
// each buffer of a live stream holds (speech, silence up to a timed text's
// start sample, silence while there is nothing to say), which text starts
// synthesising when, the next text prepared while one speaks, cancel, and the
// speak-start / speak-end notices and warnings that go with them.
//
// No GStreamer and no clock here: stream sample 0 is at origin(), sample k at
// origin + samplesToNs(k). The caller (gst/festivalsrc.cc) waits on the
// pipeline clock until nextPts() + latency whenever speaking() is false (a
// silence buffer is decided as late as allowed, which gives Festival the most
// time), then calls next(); speech already made goes out without a wait. The
// unit tests drive it on a fake clock with scripted synthesis jobs.
//
// Used by the streaming thread only, except the LiveQueue it reads from.
#pragma once

#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "timeline/utterance.h"
#include "tts/festival_engine.h"
#include "tts/live_queue.h"

namespace miketalk {

// What the schedule needs of one text's synthesis: a SynthesisJob in the
// element (engineLiveSubmit), a scripted job in the unit tests.
class LiveJob {
 public:
  virtual ~LiveJob() = default;
  // SynthesisJob::poll(): kUtterance (*out holds it), kPending (not made
  // yet), kEnd (the text is done, or the job was cancelled), kError.
  virtual SynthesisJob::Next poll(SynthesizedUtterance* out) = 0;
  // Nobody wants the rest of the text.
  virtual void cancel() = 0;
  virtual bool cancelled() const = 0;
  // Problems that cost part of the text; taking them clears them.
  virtual std::vector<std::string> takeWarnings() = 0;
  // Why the job failed (after kError); empty otherwise.
  virtual std::string error() const = 0;
};

// Starts synthesising one text. Throws miketalk::Error when it cannot (that
// text is then not spoken; the stream goes on).
using LiveSubmit = std::function<std::unique_ptr<LiveJob>(const std::string& text)>;

// LiveSubmit over FestivalEngine::instance() with this voice and rate.
LiveSubmit engineLiveSubmit(std::string voice, double rate);

struct LiveScheduleConfig {
  int sample_rate = 0;  // the voice's, > 0 (FestivalEngine::voiceSampleRate)
  int block_ms = 20;    // the length of every buffer
  // What is left of Festival's leading pause for the first utterance of each
  // text (docs/live.md, "Leading pause").
  int lead_in_ms = 20;
  std::string pause_phone = "pau";
  std::string voice;      // named by the silence timelines
  std::string phone_set;  // of the voice, for the silence timelines
};

// A bus notice that goes out with the next buffer (speak-end of the text
// before, then speak-start, in the order of the vector).
struct LiveNotice {
  enum class Kind { kSpeakStart, kSpeakEnd };
  Kind kind = Kind::kSpeakStart;
  uint64_t id = 0;              // the text's (LiveSpeech::id)
  int64_t running_time_ns = 0;  // start: its first sample's PTS; end: the end of its last sample
  bool cancelled = false;       // speak-end only
};

struct LiveWarning {
  enum class Kind {
    kNotSpoken,  // the text could not be submitted, or its job failed: `message`
    kSynthesis,  // a job's own warning (a word left out, an utterance Festival failed on): `message`
    kLate,       // timed text starts after its time: `due_ns`, `start_ns`
  };
  Kind kind = Kind::kSynthesis;
  uint64_t id = 0;  // the text's
  std::string message;
  int64_t due_ns = 0;
  int64_t start_ns = 0;
};

// One buffer of the stream.
struct LiveBuffer {
  int64_t offset = 0;   // stream sample of its first sample
  int64_t samples = 0;  // 1..block
  // Speech: the samples, valid until the next call of next(); nullptr:
  // silence (zeros).
  const int16_t* data = nullptr;
  int64_t pts_ns = 0;       // origin + samplesToNs(offset)
  int64_t duration_ns = 0;  // up to origin + samplesToNs(offset + samples)
  // The timeline that goes out just before this buffer: a speech
  // utterance's at its first buffer (its stream start is pts_ns), and every
  // silence buffer's own one-pause-phone timeline. Ids count every timeline
  // of the stream, silence included.
  std::optional<UtteranceTimeline> timeline;
  uint64_t speak_id = 0;  // speech: the text it is of
};

struct LiveStep {
  std::optional<LiveBuffer> buffer;  // absent when `error` is set
  std::vector<LiveNotice> notices;
  std::vector<LiveWarning> warnings;
  // Set when the stream cannot go on (Festival changed the sample rate).
  std::string error;
};

class LiveSchedule {
 public:
  // `queue` outlives the schedule; `submit` starts each text's synthesis.
  LiveSchedule(LiveScheduleConfig config, LiveQueue* queue, LiveSubmit submit);
  // Drops the texts in hand: their jobs are cancelled and the queue told
  // they are finished (no notices: nobody will hear them).
  ~LiveSchedule();
  LiveSchedule(const LiveSchedule&) = delete;
  LiveSchedule& operator=(const LiveSchedule&) = delete;

  // The running time of stream sample 0, set once before the first next().
  bool hasOrigin() const { return origin_ns_.has_value(); }
  void setOrigin(int64_t origin_ns) { origin_ns_ = origin_ns; }
  int64_t origin() const { return origin_ns_.value_or(0); }

  int64_t blockSamples() const { return block_; }
  int64_t nextOffset() const { return next_offset_; }
  // PTS of the next buffer: origin + samplesToNs(nextOffset()).
  int64_t nextPts() const;
  // Speech is ready to go out: the next buffer needs no clock wait.
  bool speaking() const;

  // Decides the next buffer. Unless speaking(), the clock has reached
  // nextPts() + latency_ns: text due by then plus one block starts
  // synthesising now.
  LiveStep next(int64_t latency_ns);

 private:
  struct Item {
    LiveSpeech speech;
    std::unique_ptr<LiveJob> job;
    bool started = false;  // its first sample went out (speak-start given)
  };

  std::optional<Item> take(int64_t horizon_ns, int64_t now_pts, LiveStep* step);
  void end(Item& item, int64_t at_ns, bool cancelled, LiveStep* step);
  void drop(std::optional<Item>& item);
  void takeWarnings(Item& item, LiveStep* step);
  LiveBuffer buffer(const int16_t* data, int64_t n);
  LiveBuffer silence(int64_t n);

  const LiveScheduleConfig config_;
  LiveQueue* const queue_;
  const LiveSubmit submit_;
  const int64_t block_;  // samples per buffer

  std::optional<int64_t> origin_ns_;
  int64_t next_offset_ = 0;                      // stream sample of the next buffer
  uint64_t next_event_id_ = 0;                   // id of the next timeline (silence and speech)
  std::optional<Item> active_;                   // being spoken (or waiting for its time)
  std::optional<Item> prepared_;                 // the next text, synthesising while `active_` speaks
  std::optional<SynthesizedUtterance> current_;  // active_'s utterance going out
  int64_t current_pos_ = 0;                      // its next sample to output
  bool event_due_ = false;                       // its timeline goes with its next buffer
};

}  // namespace miketalk
