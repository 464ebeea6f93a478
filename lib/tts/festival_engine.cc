// SPDX-License-Identifier: LGPL-2.1-or-later
#include "tts/festival_engine.h"

#include <glib.h>
#include <pthread.h>
#include <signal.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <functional>
#include <future>
#include <map>
#include <sstream>
#include <thread>
#include <utility>

#include "common/error.h"
#include "tts/festival_text.h"
#include "tts/helper_process.h"
#include "tts/helper_protocol.h"
#include "tts/text_input.h"
#include "tts/voice_directory.h"

namespace miketalk {

namespace {

std::string joinVoices(const std::vector<std::string>& voices) {
  std::string out;
  for (const std::string& v : voices) out += (out.empty() ? "" : ", ") + v;
  return out.empty() ? "(none)" : out;
}

std::string formatRate(double rate) {
  std::ostringstream s;
  s << rate;
  return s.str();
}

}  // namespace

// ---------------------------------------------------------------- job

SynthesisJob::Next SynthesisJob::next(SynthesizedUtterance* out) {
  std::unique_lock<std::mutex> lock(mutex_);
  changed_.wait(lock, [&] { return interrupted_ || cancelled_ || !ready_.empty() || finished_ || failed_; });
  if (interrupted_) return Next::kInterrupted;
  if (cancelled_) return Next::kEnd;
  if (!ready_.empty()) {
    *out = std::move(ready_.front());
    ready_.pop_front();
    lock.unlock();
    engine_->wake();  // room for the worker to synthesise the next one
    return Next::kUtterance;
  }
  return failed_ ? Next::kError : Next::kEnd;
}

SynthesisJob::Next SynthesisJob::poll(SynthesizedUtterance* out) {
  std::unique_lock<std::mutex> lock(mutex_);
  if (cancelled_) return Next::kEnd;
  if (!ready_.empty()) {
    *out = std::move(ready_.front());
    ready_.pop_front();
    lock.unlock();
    engine_->wake();
    return Next::kUtterance;
  }
  if (failed_) return Next::kError;
  return finished_ ? Next::kEnd : Next::kPending;
}

void SynthesisJob::interrupt() {
  std::lock_guard<std::mutex> lock(mutex_);
  interrupted_ = true;
  changed_.notify_all();
}

void SynthesisJob::resume() {
  std::lock_guard<std::mutex> lock(mutex_);
  interrupted_ = false;
}

void SynthesisJob::cancel() {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    cancelled_ = true;
    ready_.clear();
    changed_.notify_all();
  }
  engine_->wake();  // the worker drops it now rather than at its next wake-up
}

bool SynthesisJob::cancelled() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return cancelled_;
}

std::vector<std::string> SynthesisJob::takeWarnings() {
  std::lock_guard<std::mutex> lock(mutex_);
  return std::exchange(warnings_, {});
}

std::string SynthesisJob::error() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return error_;
}

std::optional<int64_t> SynthesisJob::totalSamples() const {
  std::lock_guard<std::mutex> lock(mutex_);
  if (!finished_) return std::nullopt;
  return samples_done_;
}

bool SynthesisJob::wantsWork() const {
  return !cancelled_ && !finished_ && !failed_ && ready_.size() < kLookahead;
}

void SynthesisJob::deliver(SynthesizedUtterance u) {
  std::lock_guard<std::mutex> lock(mutex_);
  if (cancelled_) return;
  samples_done_ += static_cast<int64_t>(u.samples.size());
  ready_.push_back(std::move(u));
  changed_.notify_all();
}

void SynthesisJob::warn(std::string message) {
  std::lock_guard<std::mutex> lock(mutex_);
  warnings_.push_back(std::move(message));
}

void SynthesisJob::finish() {
  std::lock_guard<std::mutex> lock(mutex_);
  finished_ = true;
  changed_.notify_all();
}

void SynthesisJob::fail(std::string message) {
  std::lock_guard<std::mutex> lock(mutex_);
  failed_ = true;
  error_ = std::move(message);
  changed_.notify_all();
}

// ---------------------------------------------------------------- worker
//
// The worker thread is the only one that talks to miketalk-festival-helper,
// the process Festival runs in (festival_helper.h). It starts the helper
// with its own start, and again whenever the helper has died; it kills it
// when a job being worked on is cancelled for longer than kCancelGraceMs,
// and when the process exits.

namespace {

// A cancelled job's utterance is let finish this long (a seek or a cancel
// mid-utterance then costs no restart of Festival); after that the helper is
// killed and restarted.
constexpr int kCancelGraceMs = 300;

int64_t monotonicMs() { return g_get_monotonic_time() / 1000; }

}  // namespace

struct FestivalEngine::Worker {
  std::mutex mutex;  // guards everything below but `helper` and `thread`
  std::condition_variable changed;
  bool started = false;  // Festival came up once, or failed to (init_error)
  std::string init_error;
  std::vector<std::string> voices;

  // One-off calls (phone sets, pronunciations), answered through `done`.
  struct PhoneSetTask {
    std::string voice;
    bool pronounce = false;          // a kPronounce of `words`, not a phone set
    std::vector<std::string> words;  // pronounce: the words; answered in pronunciations
    std::vector<std::vector<std::string>> pronunciations;
    std::vector<std::string> phones;
    std::string phone_set, error;
    bool done = false;
  };
  std::deque<std::shared_ptr<PhoneSetTask>> tasks;

  // Worker-thread state of one job: only the worker touches it.
  struct Progress {
    bool prepared = false;
    FestivalText text;        // what reaches Festival (festival_text.h)
    uint64_t generation = 0;  // of the helper it is open in (0: none)
    uint64_t consumed = 0;    // utterances chunked so far, spoken or skipped
    int crashes_without_progress = 0;
  };
  struct Entry {
    uint64_t key = 0;                 // the job's number in the helper
    std::weak_ptr<SynthesisJob> job;  // the caller owns the job; dropping it ends the work
    std::unique_ptr<Progress> progress;
  };
  std::vector<Entry> jobs;  // in submission order
  size_t turn = 0;          // round-robin position in jobs
  uint64_t next_key = 1;
  bool exiting = false;  // the process is exiting: kill the helper, work no more

  // Worker thread only.
  HelperProcess helper;
  uint64_t generation = 0;  // of the running helper

  std::thread thread;

  void run();
  void serve();
  bool startHelper();
  void phoneSet(PhoneSetTask& task);
  void pronounce(PhoneSetTask& task);
  void step(uint64_t key, Progress& p, SynthesisJob& job);
  void closeJob(uint64_t key);
  bool shouldExit() {
    std::lock_guard<std::mutex> lock(mutex);
    return exiting;
  }
};

bool FestivalEngine::Worker::startHelper() {
  std::string error;
  Frame frame;
  int status = 0;
  bool up = helper.spawn(&error);
  if (up && !helper.receive(
                &frame, [this] { return shouldExit(); }, &status)) {
    error =
        "The Festival helper " + festivalHelperPath() + " " + describeExit(status) +
        " before Festival was ready; run it in a terminal to see why, or check the festival installation.";
    up = false;
  }
  std::vector<std::string> listed;
  if (up) {
    try {
      FrameReader r(frame.payload);
      if (frame.type == HelperMessage::kReady) {
        listed = r.strings();
      } else {
        error =
            frame.type == HelperMessage::kInitFailed ? r.str() : "The Festival helper sent no voice list.";
        up = false;
      }
    } catch (const Error& e) {
      error = e.what();
      up = false;
    }
    if (!up) helper.kill();
  }
  std::lock_guard<std::mutex> lock(mutex);
  if (up) {
    ++generation;
    if (!started) voices = listed;
    started = true;
    changed.notify_all();
    return true;
  }
  // Festival cannot run here: every caller, now and later, is told why.
  started = true;
  init_error = error;
  for (Entry& e : jobs)
    if (std::shared_ptr<SynthesisJob> j = e.job.lock()) j->fail(error);
  jobs.clear();
  for (auto& t : tasks) {
    t->error = error;
    t->done = true;
  }
  tasks.clear();
  changed.notify_all();
  return false;
}

void FestivalEngine::Worker::run() {
  // Nothing thrown may end the thread (std::terminate would take the host):
  // every caller is told instead, and the helper goes.
  try {
    serve();
  } catch (const std::exception& e) {
    helper.kill();
    std::lock_guard<std::mutex> lock(mutex);
    started = true;
    init_error = std::string("The Festival engine stopped: ") + e.what();
    for (Entry& entry : jobs)
      if (std::shared_ptr<SynthesisJob> j = entry.job.lock()) j->fail(init_error);
    jobs.clear();
    for (auto& t : tasks) {
      t->error = init_error;
      t->done = true;
    }
    tasks.clear();
    changed.notify_all();
  }
}

void FestivalEngine::Worker::serve() {
  // Writes to a helper that has died fail with EPIPE instead of raising
  // SIGPIPE: only this thread writes to it (helper_process.h).
  sigset_t pipe_set;
  sigemptyset(&pipe_set);
  sigaddset(&pipe_set, SIGPIPE);
  pthread_sigmask(SIG_BLOCK, &pipe_set, nullptr);
  // Named, so that one can see (and a test can check) whether it started.
  pthread_setname_np(pthread_self(), "festival-engine");

  for (;;) {
    if (!helper.running() && !startHelper()) return;
    std::shared_ptr<PhoneSetTask> task;
    std::shared_ptr<SynthesisJob> job;
    Progress* progress = nullptr;  // owned by its entry; only this thread erases entries
    uint64_t key = 0;
    std::vector<uint64_t> to_close;  // jobs the helper can forget
    {
      std::unique_lock<std::mutex> lock(mutex);
      for (;;) {
        if (exiting) {
          lock.unlock();
          helper.kill();
          return;
        }
        if (!tasks.empty()) {
          task = tasks.front();
          tasks.pop_front();
          break;
        }
        // Forget jobs nobody waits for any more (cancelled, done, dropped).
        for (auto it = jobs.begin(); it != jobs.end();) {
          std::shared_ptr<SynthesisJob> j = it->job.lock();
          bool over = !j;
          if (j) {
            std::lock_guard<std::mutex> job_lock(j->mutex_);
            over = j->cancelled_ || j->finished_ || j->failed_;
          }
          if (!over) {
            ++it;
            continue;
          }
          if (it->progress->generation == generation) to_close.push_back(it->key);
          it = jobs.erase(it);
        }
        if (!to_close.empty()) break;
        for (size_t n = 0; n < jobs.size() && !job; ++n) {
          size_t i = (turn + n) % jobs.size();
          std::shared_ptr<SynthesisJob> j = jobs[i].job.lock();
          if (!j) continue;
          std::lock_guard<std::mutex> job_lock(j->mutex_);
          if (j->wantsWork()) {
            job = j;
            progress = jobs[i].progress.get();
            key = jobs[i].key;
            turn = i + 1;
          }
        }
        if (job) break;
        changed.wait(lock);
      }
    }
    for (uint64_t k : to_close) closeJob(k);
    if (task) {
      if (task->pronounce)
        pronounce(*task);
      else
        phoneSet(*task);
      std::lock_guard<std::mutex> lock(mutex);
      task->done = true;
      changed.notify_all();
      continue;
    }
    if (job) step(key, *progress, *job);
  }
}

void FestivalEngine::Worker::closeJob(uint64_t key) {
  FrameWriter w;
  w.u64(key);
  helper.send(HelperMessage::kClose, w.bytes());  // a dead helper forgot it anyway
}

void FestivalEngine::Worker::phoneSet(PhoneSetTask& task) {
  FrameWriter w;
  w.str(task.voice);
  Frame frame;
  int status = 0;
  if (!helper.send(HelperMessage::kPhoneSet, w.bytes()) ||
      !helper.receive(
          &frame, [this] { return shouldExit(); }, &status) ||
      frame.type != HelperMessage::kPhones) {
    if (helper.running()) helper.kill();
    task.error = "Festival (its helper process " + describeExit(status) + ") failed while loading voice \"" +
                 task.voice + "\"; reinstall the voice or pick another.";
    return;
  }
  try {
    FrameReader r(frame.payload);
    bool ok = r.u32() != 0;
    task.error = r.str();
    task.phone_set = r.str();
    task.phones = r.strings();
    if (!ok && task.error.empty()) task.error = "Festival could not load voice \"" + task.voice + "\".";
  } catch (const Error& e) {
    task.error = e.what();
    helper.kill();
  }
}

void FestivalEngine::Worker::pronounce(PhoneSetTask& task) {
  FrameWriter w;
  w.str(task.voice);
  w.strings(task.words);
  Frame frame;
  int status = 0;
  if (!helper.send(HelperMessage::kPronounce, w.bytes()) ||
      !helper.receive(
          &frame, [this] { return shouldExit(); }, &status) ||
      frame.type != HelperMessage::kPronunciations) {
    if (helper.running()) helper.kill();
    task.error = "Festival (its helper process " + describeExit(status) +
                 ") failed while looking up pronunciations with voice \"" + task.voice + "\".";
    return;
  }
  try {
    FrameReader r(frame.payload);
    bool ok = r.u32() != 0;
    task.error = r.str();
    uint32_t n = r.u32();
    if (ok && n != task.words.size())
      throw Error("The Festival helper answered for the wrong number of words.");
    for (uint32_t i = 0; i < n; ++i) task.pronunciations.push_back(r.strings());
    if (!ok && task.error.empty()) task.error = "Festival could not load voice \"" + task.voice + "\".";
  } catch (const Error& e) {
    task.error = e.what();
    helper.kill();
  }
}

void FestivalEngine::Worker::step(uint64_t key, Progress& p, SynthesisJob& job) {
  const SynthesisRequest& request = job.request();
  if (!p.prepared) {
    PreparedText prepared = prepareText(request.text);
    if (prepared.invalid_utf8_bytes > 0)
      job.warn("The text is not valid UTF-8: " + std::to_string(prepared.invalid_utf8_bytes) +
               " invalid byte(s), the first at byte " + std::to_string(prepared.first_invalid_offset) +
               "; they were replaced by spaces and the rest is spoken. Pass UTF-8 text.");
    p.text = festivalText(prepared.text);
    for (const std::string& w : p.text.warnings) job.warn(w);
    p.consumed = 0;
    p.prepared = true;
  }
  if (p.generation != generation) {
    // New to this helper (or the helper was restarted): open it where it
    // stopped, the utterances already done skipped.
    FrameWriter w;
    w.u64(key);
    w.str(request.voice);
    w.f64(request.rate);
    w.u64(std::max<uint64_t>(request.skip_utterances, p.consumed));
    w.str(p.text.text);
    w.u32(static_cast<uint32_t>(p.text.spellings.size()));
    for (const auto& s : p.text.spellings) {
      w.str(s.first);
      w.str(s.second);
    }
    if (!helper.send(HelperMessage::kOpen, w.bytes())) {
      helper.kill();  // it died while idle; the next turn restarts it
      return;
    }
    p.generation = generation;
  }
  FrameWriter w;
  w.u64(key);
  bool sent = helper.send(HelperMessage::kStep, w.bytes());
  const int64_t began = monotonicMs();
  std::optional<uint64_t> synthesizing;  // the utterance the helper is on
  std::string synthesizing_text;
  bool cancelled_kill = false;
  auto abandon = [&] {
    if (shouldExit()) return true;
    if (job.cancelled() && monotonicMs() - began >= kCancelGraceMs) return cancelled_kill = true;
    return false;
  };
  Frame frame;
  int status = 0;
  while (sent && helper.receive(&frame, abandon, &status)) {
    try {
      FrameReader r(frame.payload);
      if (frame.type == HelperMessage::kSynthesizing) {
        r.u64();
        synthesizing = r.u64();
        synthesizing_text = r.str();
        continue;
      }
      if (frame.type != HelperMessage::kStepDone || r.u64() != key)
        throw Error("A stray message came from the Festival helper.");
      const StepStatus result = static_cast<StepStatus>(r.u32());
      const std::string message = r.str();
      p.crashes_without_progress = 0;
      switch (result) {
        case StepStatus::kProgress:
          if (synthesizing)
            p.consumed = *synthesizing + 1;
          else if (p.consumed < request.skip_utterances)
            ++p.consumed;
          return;
        case StepStatus::kFinished:
          job.finish();
          return;
        case StepStatus::kFailed:
          job.fail(message);
          return;
        case StepStatus::kWarning:
          if (synthesizing) p.consumed = *synthesizing + 1;
          job.warn(message);
          return;
        case StepStatus::kUtterance: {
          SynthesizedUtterance u;
          u.timeline = r.timeline();
          u.samples = r.samples();
          p.consumed = u.timeline.id + 1;
          job.deliver(std::move(u));
          return;
        }
      }
      throw Error("An unknown step result came from the Festival helper.");
    } catch (const Error&) {
      helper.kill();
      status = 0;
      break;
    }
  }
  // The helper is gone: killed (cancel, exit) or dead. The job goes on with
  // the next utterance in a new helper (its next turn starts one).
  if (helper.running()) status = helper.kill();
  if (cancelled_kill || shouldExit()) return;
  if (synthesizing) {
    job.warn("Festival " + describeExit(status) + " on the text \"" + synthesizing_text + "\" (utterance " +
             std::to_string(*synthesizing) + "); it was skipped and the rest is spoken.");
    p.consumed = *synthesizing + 1;
  } else if (++p.crashes_without_progress >= 2) {
    job.fail("Festival " + describeExit(status) +
             " twice while reading the text, before any utterance of it; "
             "the text was not spoken.");
  }
}

// ---------------------------------------------------------------- engine

FestivalEngine& FestivalEngine::instance() {
  // Never destroyed: the worker may be waiting on the helper when the
  // process exits (the helper dies with the process: helper_process.h).
  static FestivalEngine* engine = new FestivalEngine();
  return *engine;
}

namespace {
FestivalEngine::Worker* g_worker = nullptr;  // for the exit handler
}  // namespace

void FestivalEngine::quiesceAtExit() {
  // The worker stops: it kills the helper and calls nothing more.
  FestivalEngine::Worker* w = g_worker;
  if (w == nullptr) return;
  std::lock_guard<std::mutex> lock(w->mutex);
  w->exiting = true;
  w->changed.notify_all();
}

FestivalEngine::FestivalEngine() : worker_(std::make_unique<Worker>()) {
  g_worker = worker_.get();
  std::atexit(&FestivalEngine::quiesceAtExit);
  worker_->thread = std::thread([w = worker_.get()] { w->run(); });
  worker_->thread.detach();
}

void FestivalEngine::wake() {
  std::lock_guard<std::mutex> lock(worker_->mutex);
  worker_->changed.notify_all();
}

std::vector<std::string> FestivalEngine::voices() {
  std::unique_lock<std::mutex> lock(worker_->mutex);
  worker_->changed.wait(lock, [&] { return worker_->started; });
  if (!worker_->init_error.empty()) throw Error(worker_->init_error, "festival");
  return worker_->voices;
}

std::string FestivalEngine::defaultVoice() {
  std::string best = bestVoice(voices());
  if (best.empty())
    throw Error(
        "Festival has no voice installed; install one (Debian: festvox-kallpc16k or "
        "festvox-us-slt-hts).",
        "festival voice.list");
  return best;
}

void FestivalEngine::checkVoice(const std::string& voice) {
  std::vector<std::string> installed = voices();
  if (std::find(installed.begin(), installed.end(), voice) == installed.end())
    throw Error("Unknown voice \"" + voice + "\". Installed voices: " + joinVoices(installed) +
                    ". Set the voice to one of them.",
                "voice");
}

void FestivalEngine::checkRate(double rate) {
  if (!(rate >= kMinSpeakingRate && rate <= kMaxSpeakingRate))
    throw Error("Speaking rate " + formatRate(rate) + " is out of range; use a factor from " +
                    formatRate(kMinSpeakingRate) + " to " + formatRate(kMaxSpeakingRate) +
                    " (1 is the voice's own).",
                "rate");
}

std::shared_ptr<SynthesisJob> FestivalEngine::submit(SynthesisRequest request) {
  checkRate(request.rate);
  checkVoice(request.voice);
  std::shared_ptr<SynthesisJob> job(new SynthesisJob(std::move(request)));
  job->engine_ = this;
  std::lock_guard<std::mutex> lock(worker_->mutex);
  if (!worker_->init_error.empty()) throw Error(worker_->init_error, "festival");
  worker_->jobs.push_back({worker_->next_key++, job, std::make_unique<Worker::Progress>()});
  worker_->changed.notify_all();
  return job;
}

std::vector<std::string> FestivalEngine::phoneSetPhones(const std::string& voice,
                                                        std::string* phone_set_name) {
  checkVoice(voice);
  auto task = std::make_shared<Worker::PhoneSetTask>();
  task->voice = voice;
  std::unique_lock<std::mutex> lock(worker_->mutex);
  if (!worker_->init_error.empty()) throw Error(worker_->init_error, "festival");
  worker_->tasks.push_back(task);
  worker_->changed.notify_all();
  worker_->changed.wait(lock, [&] { return task->done; });
  if (!task->error.empty()) throw Error(task->error, "voice " + voice);
  *phone_set_name = task->phone_set;
  return task->phones;
}

std::vector<std::vector<std::string>> FestivalEngine::pronunciations(const std::string& voice,
                                                                     const std::vector<std::string>& words) {
  checkVoice(voice);
  auto task = std::make_shared<Worker::PhoneSetTask>();
  task->voice = voice;
  task->pronounce = true;
  task->words = words;
  std::unique_lock<std::mutex> lock(worker_->mutex);
  if (!worker_->init_error.empty()) throw Error(worker_->init_error, "festival");
  worker_->tasks.push_back(task);
  worker_->changed.notify_all();
  worker_->changed.wait(lock, [&] { return task->done; });
  if (!task->error.empty()) throw Error(task->error, "voice " + voice);
  return task->pronunciations;
}

int FestivalEngine::voiceSampleRate(const std::string& voice) {
  checkVoice(voice);
  {
    std::lock_guard<std::mutex> lock(rates_mutex_);
    for (const auto& r : rates_)
      if (r.first == voice) return r.second;
  }
  SynthesisRequest request;
  request.text = "a";
  request.voice = voice;
  std::shared_ptr<SynthesisJob> job = submit(request);
  SynthesizedUtterance u;
  SynthesisJob::Next next = job->next(&u);
  if (next != SynthesisJob::Next::kUtterance || u.timeline.sample_rate <= 0)
    throw Error("Festival could not synthesise a test word with voice \"" + voice +
                    "\" to learn its sample rate" + (job->error().empty() ? "" : ": " + job->error()) +
                    "; reinstall the voice or pick another.",
                "voice " + voice);
  job->cancel();
  std::lock_guard<std::mutex> lock(rates_mutex_);
  rates_.emplace_back(voice, u.timeline.sample_rate);
  return u.timeline.sample_rate;
}

}  // namespace miketalk
