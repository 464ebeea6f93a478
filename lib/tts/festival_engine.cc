#include "tts/festival_engine.h"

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
#include "tts/festival_session.h"
#include "tts/text_input.h"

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

struct FestivalEngine::Worker {
  std::mutex mutex;  // guards everything below but `thread`
  std::condition_variable changed;
  bool started = false;  // Festival initialised, or failed to (init_error)
  std::string init_error;
  std::vector<std::string> voices;
  std::deque<std::function<void(FestivalSession&)>> tasks;  // one-off calls (phone sets)

  // Worker-thread state of one job: only the worker touches it (and frees
  // it: the chunker holds Scheme roots).
  struct Progress {
    std::unique_ptr<FestivalChunker> chunker;
    uint64_t skip = 0;
    uint64_t next_id = 0;
  };
  struct Entry {
    std::weak_ptr<SynthesisJob> job;  // the caller owns the job; dropping it ends the work
    std::unique_ptr<Progress> progress;
  };
  std::vector<Entry> jobs;  // in submission order
  size_t turn = 0;          // round-robin position in jobs
  bool busy = false;        // the worker is inside Festival (a task or a job step)
  bool exiting = false;     // the process is exiting: never call Festival again

  std::thread thread;

  void run();
  void step(FestivalSession& session, SynthesisJob& job, Progress& progress);
};

void FestivalEngine::Worker::run() {
  // Outermost frame of the only thread that calls Festival: the Scheme
  // collector scans the stack from here down (FestivalSession::start).
  void* volatile stack_top = nullptr;
  std::string error;
  std::unique_ptr<FestivalSession> session = FestivalSession::start((void*)&stack_top, &error);
  {
    std::lock_guard<std::mutex> lock(mutex);
    started = true;
    init_error = error;
    if (session) voices = session->voices();
    if (!session) busy = false;
    changed.notify_all();
  }
  if (!session) return;

  for (;;) {
    std::function<void(FestivalSession&)> task;
    std::shared_ptr<SynthesisJob> job;
    Progress* progress = nullptr;
    {
      std::unique_lock<std::mutex> lock(mutex);
      busy = false;
      changed.notify_all();
      for (;;) {
        // Parked for good: the exit handler is tearing down the statics that
        // Festival's code uses.
        while (exiting) changed.wait(lock);
        if (!tasks.empty()) {
          task = std::move(tasks.front());
          tasks.pop_front();
          break;
        }
        // Forget jobs nobody waits for any more (cancelled, done, dropped).
        jobs.erase(std::remove_if(jobs.begin(), jobs.end(),
                                  [](const Entry& e) {
                                    std::shared_ptr<SynthesisJob> j = e.job.lock();
                                    if (!j) return true;
                                    std::lock_guard<std::mutex> job_lock(j->mutex_);
                                    return j->cancelled_ || j->finished_ || j->failed_;
                                  }),
                   jobs.end());
        for (size_t n = 0; n < jobs.size() && !job; ++n) {
          size_t i = (turn + n) % jobs.size();
          std::shared_ptr<SynthesisJob> j = jobs[i].job.lock();
          if (!j) continue;
          std::lock_guard<std::mutex> job_lock(j->mutex_);
          if (j->wantsWork()) {
            job = j;
            progress = jobs[i].progress.get();
            turn = i + 1;
          }
        }
        if (job) break;
        changed.wait(lock);
      }
      busy = true;
    }
    if (task) {
      task(*session);
      continue;
    }
    step(*session, *job, *progress);
  }
}

void FestivalEngine::Worker::step(FestivalSession& session, SynthesisJob& job, Progress& p) {
  const SynthesisRequest& request = job.request();
  std::string error;
  if (!session.selectVoice(request.voice, &error)) {
    job.fail(error);
    return;
  }
  if (!p.chunker) {
    PreparedText prepared = prepareText(request.text);
    if (prepared.invalid_utf8_bytes > 0)
      job.warn("The text is not valid UTF-8: " + std::to_string(prepared.invalid_utf8_bytes) +
               " invalid byte(s), the first at byte " + std::to_string(prepared.first_invalid_offset) +
               "; they were replaced by spaces and the rest is spoken. Pass UTF-8 text.");
    p.chunker = session.newChunker(prepared.text);
    p.skip = request.skip_utterances;
  }
  FestivalChunker& chunker = *p.chunker;
  if (!chunker.hasUtterance()) {
    if (!chunker.done()) session.feed(chunker);
    if (chunker.done()) job.finish();
    return;
  }
  const uint64_t id = p.next_id++;
  if (p.skip > 0) {
    --p.skip;
    session.skipUtterance(chunker);
    return;
  }
  SynthesizedUtterance u;
  if (!session.synthesizeUtterance(chunker, request.rate, &u, &error)) {
    job.warn(error + " (utterance " + std::to_string(id) + "); its text was skipped.");
    return;
  }
  if (u.samples.empty()) return;  // tokens with nothing to say
  u.timeline.id = id;
  job.deliver(std::move(u));
}

// ---------------------------------------------------------------- engine

FestivalEngine& FestivalEngine::instance() {
  // Never destroyed: Festival has no shutdown, and its worker may be in the
  // middle of a synthesis when the process exits.
  static FestivalEngine* engine = new FestivalEngine();
  return *engine;
}

namespace {
FestivalEngine::Worker* g_worker = nullptr;  // for the exit handler
}  // namespace

void FestivalEngine::quiesceAtExit() {
  // Runs before the destructors of Festival's and speech_tools' static
  // objects (they were constructed before this handler was registered): let
  // the worker finish the utterance it is on, then park it, so that it never
  // runs Festival code over destroyed statics.
  FestivalEngine::Worker* w = g_worker;
  if (w == nullptr) return;
  std::unique_lock<std::mutex> lock(w->mutex);
  w->exiting = true;
  w->changed.notify_all();
  w->changed.wait(lock, [&] { return !w->busy; });
}

FestivalEngine::FestivalEngine() : worker_(std::make_unique<Worker>()) {
  g_worker = worker_.get();
  std::atexit(&FestivalEngine::quiesceAtExit);
  {
    // The worker starts busy: it initialises Festival before its first wait.
    std::lock_guard<std::mutex> lock(worker_->mutex);
    worker_->busy = true;
  }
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
  std::vector<std::string> installed = voices();
  for (const char* preferred : {"cmu_us_slt_arctic_hts", "kal_diphone"})
    if (std::find(installed.begin(), installed.end(), preferred) != installed.end()) return preferred;
  if (installed.empty())
    throw Error("Festival has no voice installed; install one (Debian: festvox-kallpc16k or "
                "festvox-us-slt-hts).",
                "festival voice.list");
  return installed.front();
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
                    formatRate(kMinSpeakingRate) + " to " + formatRate(kMaxSpeakingRate) + " (1 is the voice's own).",
                "rate");
}

std::shared_ptr<SynthesisJob> FestivalEngine::submit(SynthesisRequest request) {
  checkRate(request.rate);
  checkVoice(request.voice);
  std::shared_ptr<SynthesisJob> job(new SynthesisJob(std::move(request)));
  job->engine_ = this;
  std::lock_guard<std::mutex> lock(worker_->mutex);
  worker_->jobs.push_back({job, std::make_unique<Worker::Progress>()});
  worker_->changed.notify_all();
  return job;
}

std::vector<std::string> FestivalEngine::phoneSetPhones(const std::string& voice, std::string* phone_set_name) {
  checkVoice(voice);
  std::promise<std::pair<std::vector<std::string>, std::string>> result;
  std::string error;
  {
    std::lock_guard<std::mutex> lock(worker_->mutex);
    worker_->tasks.push_back([&](FestivalSession& session) {
      std::vector<std::string> phones;
      std::string name;
      if (session.selectVoice(voice, &error)) phones = session.phoneSetPhones(&name);
      result.set_value({phones, name});
    });
    worker_->changed.notify_all();
  }
  auto value = result.get_future().get();
  if (!error.empty()) throw Error(error, "voice " + voice);
  *phone_set_name = value.second;
  return value.first;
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
