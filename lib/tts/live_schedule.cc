// SPDX-License-Identifier: LGPL-2.1-or-later
#include "tts/live_schedule.h"

#include <algorithm>
#include <utility>

#include "common/error.h"
#include "timeline/integer_time.h"
#include "timeline/lead_in.h"

namespace miketalk {

namespace {

// A SynthesisJob of the process's FestivalEngine as the schedule sees it.
class EngineLiveJob : public LiveJob {
 public:
  explicit EngineLiveJob(std::shared_ptr<SynthesisJob> job) : job_(std::move(job)) {}
  // The schedule drops a job by destroying it: the engine drops its text.
  ~EngineLiveJob() override { job_->cancel(); }

  SynthesisJob::Next poll(SynthesizedUtterance* out) override { return job_->poll(out); }
  void cancel() override { job_->cancel(); }
  bool cancelled() const override { return job_->cancelled(); }
  std::vector<std::string> takeWarnings() override { return job_->takeWarnings(); }
  std::string error() const override { return job_->error(); }

 private:
  std::shared_ptr<SynthesisJob> job_;
};

}  // namespace

LiveSubmit engineLiveSubmit(std::string voice, double rate) {
  return [voice = std::move(voice), rate](const std::string& text) -> std::unique_ptr<LiveJob> {
    SynthesisRequest request;
    request.text = text;
    request.voice = voice;
    request.rate = rate;
    return std::make_unique<EngineLiveJob>(FestivalEngine::instance().submit(std::move(request)));
  };
}

LiveSchedule::LiveSchedule(LiveScheduleConfig config, LiveQueue* queue, LiveSubmit submit)
    : config_(std::move(config)),
      queue_(queue),
      submit_(std::move(submit)),
      block_(std::max<int64_t>(1, static_cast<int64_t>(config_.sample_rate) * config_.block_ms / 1000)) {}

LiveSchedule::~LiveSchedule() {
  drop(active_);
  drop(prepared_);
}

void LiveSchedule::drop(std::optional<Item>& item) {
  if (!item) return;
  item->job->cancel();
  queue_->finished();
  item.reset();
}

int64_t LiveSchedule::nextPts() const { return origin() + samplesToNs(next_offset_, config_.sample_rate); }

bool LiveSchedule::speaking() const {
  return current_ && current_pos_ < static_cast<int64_t>(current_->samples.size());
}

std::optional<LiveSchedule::Item> LiveSchedule::take(int64_t horizon_ns, int64_t now_pts, LiveStep* step) {
  std::optional<LiveSpeech> speech = queue_->takeDue(horizon_ns);
  if (!speech) return std::nullopt;
  Item item;
  item.speech = std::move(*speech);
  try {
    item.job = submit_(item.speech.text);
  } catch (const Error& e) {
    // This text is lost, not the stream: say so, and end it.
    step->warnings.push_back({LiveWarning::Kind::kNotSpoken, item.speech.id, e.what()});
    step->notices.push_back({LiveNotice::Kind::kSpeakEnd, item.speech.id, now_pts, false});
    queue_->finished();
    return std::nullopt;
  }
  return item;
}

void LiveSchedule::takeWarnings(Item& item, LiveStep* step) {
  for (std::string& w : item.job->takeWarnings())
    step->warnings.push_back({LiveWarning::Kind::kSynthesis, item.speech.id, std::move(w)});
}

void LiveSchedule::end(Item& item, int64_t at_ns, bool cancelled, LiveStep* step) {
  takeWarnings(item, step);
  std::string error = item.job->error();
  if (!error.empty()) step->warnings.push_back({LiveWarning::Kind::kNotSpoken, item.speech.id, error});
  item.job->cancel();
  // Every text taken gets its speak-end, one that made no speech (".",
  // blank after normalisation) included: it has no speak-start.
  step->notices.push_back({LiveNotice::Kind::kSpeakEnd, item.speech.id, at_ns, cancelled});
  queue_->finished();
}

LiveBuffer LiveSchedule::buffer(const int16_t* data, int64_t n) {
  LiveBuffer b;
  b.offset = next_offset_;
  b.samples = n;
  b.data = data;
  const TimeSpan span = sampleSpan(origin(), next_offset_, n, config_.sample_rate);
  b.pts_ns = span.pts;
  b.duration_ns = span.duration;
  next_offset_ += n;
  return b;
}

// A silence buffer of n samples, announced by its own one-phone timeline.
LiveBuffer LiveSchedule::silence(int64_t n) {
  UtteranceTimeline t;
  t.id = next_event_id_++;
  t.voice = config_.voice;
  t.phone_set = config_.phone_set;
  t.sample_rate = config_.sample_rate;
  t.samples = n;
  t.phones.push_back({config_.pause_phone, 0, t.duration_ns()});
  LiveBuffer b = buffer(nullptr, n);
  b.timeline = std::move(t);
  return b;
}

LiveStep LiveSchedule::next(int64_t latency_ns) {
  LiveStep step;
  const int rate = config_.sample_rate;
  const int64_t p = nextPts();

  if (queue_->takeCancelRequest()) {
    // What is queued goes; the sentence being spoken ends where it is due to.
    if (prepared_) {
      end(*prepared_, p, true, &step);
      prepared_.reset();
    }
    if (active_) active_->job->cancel();
  }

  // At most three rounds: the utterance in hand ends, the next comes from
  // the text in hand or a new text; a text that ends without speech goes.
  for (int round = 0; round < 3; ++round) {
    if (speaking()) {
      const int64_t n = std::min(block_, static_cast<int64_t>(current_->samples.size()) - current_pos_);
      LiveBuffer b = buffer(current_->samples.data() + current_pos_, n);
      if (event_due_) {
        current_->timeline.id = next_event_id_++;
        b.timeline = current_->timeline;
        event_due_ = false;
      }
      b.speak_id = active_ ? active_->speech.id : 0;
      current_pos_ += n;
      step.buffer = std::move(b);
      return step;
    }
    current_.reset();

    // Text due within the budget starts synthesising now.
    const int64_t horizon = p + latency_ns + samplesToNs(block_, rate);
    if (!active_ && prepared_) {
      active_ = std::move(prepared_);
      prepared_.reset();
    }
    if (!active_) active_ = take(horizon, p, &step);
    if (active_ && active_->started && !prepared_) prepared_ = take(horizon, p, &step);
    if (!active_) break;

    Item& item = *active_;
    if (item.speech.at_ns && *item.speech.at_ns > p && !item.started) {
      // Timed text: silence up to its start time, to the sample.
      const int64_t until = scaleCeil(*item.speech.at_ns - p, rate, kNsPerSecond);
      step.buffer = silence(std::max<int64_t>(1, std::min(block_, until)));
      return step;
    }
    SynthesizedUtterance u;
    const SynthesisJob::Next next = item.job->poll(&u);
    takeWarnings(item, &step);
    if (next == SynthesisJob::Next::kPending) break;
    if (next != SynthesisJob::Next::kUtterance) {
      end(item, p, item.job->cancelled(), &step);
      active_.reset();
      continue;
    }
    if (u.timeline.sample_rate != rate) {
      step.error = "Festival changed the sample rate within one stream (" + std::to_string(rate) + " Hz to " +
                   std::to_string(u.timeline.sample_rate) + " Hz).";
      return step;
    }
    if (!item.started) {
      item.started = true;
      // The stream is silent already: Festival's leading pause would only
      // delay the voice.
      shortenLeadingPause(u.timeline, u.samples, config_.pause_phone,
                          static_cast<int64_t>(rate) * config_.lead_in_ms / 1000);
      step.notices.push_back({LiveNotice::Kind::kSpeakStart, item.speech.id, p, false});
      if (item.speech.at_ns && p > *item.speech.at_ns + samplesToNs(block_, rate))
        step.warnings.push_back({LiveWarning::Kind::kLate, item.speech.id, "", *item.speech.at_ns, p});
    }
    current_ = std::move(u);
    current_pos_ = 0;
    event_due_ = true;
  }
  step.buffer = silence(block_);
  return step;
}

}  // namespace miketalk
