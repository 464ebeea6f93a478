// SPDX-License-Identifier: LGPL-2.1-or-later
// Soak and concurrency tests of festivalsrc ! vismorph (issue 14, section 5),
// through the elements' properties and the pipeline only. No wall clock:
// every wait is on a buffer, an event or a bus message, and a hang is caught
// by the test runner's timeout.
//
// MIKETALK_SOAK_CYCLES sets the number of NULL->PLAYING->NULL cycles (the
// suite runs a few dozen; the `soak-1000` benchmark runs 1000).
#include <gtest/gtest.h>

#include <glib/gstdio.h>
#include <gst/gst.h>

#include <atomic>
#include <condition_variable>
#include <cstdlib>
#include <deque>
#include <functional>
#include <initializer_list>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include "soak_pipeline.h"

namespace {

using soak::SinkRecord;
using soak::SoakPipeline;

// One sentence of about 4 s: Festival makes it one utterance.
const char* kLongSentence =
    "Peter picked a peck of pickled peppers on a bright morning in May while Bob bought a big map of the "
    "moon";
// Three sentences: several utterances, so EOS, state changes and unlinking
// land while Festival still has text to speak.
const char* kThreeSentences =
    "Bob bought a big map. Peter picked a peck of pickled peppers in May. "
    "The quick brown fox jumps over the lazy dog.";

std::string launchLine(const std::string& text, const std::string& extra_src = "",
                       const std::string& extra_vismorph = "") {
  return "festivalsrc name=src text=\"" + text + "\" " + extra_src + " ! vismorph name=v " + extra_vismorph +
         " ! fakesink name=video sync=false v.audio ! fakesink name=audio sync=false";
}

int cycles() {
  const char* env = g_getenv("MIKETALK_SOAK_CYCLES");
  return env != nullptr ? std::atoi(env) : 25;
}

std::string errorText(GstMessage* message) {
  if (message == nullptr || GST_MESSAGE_TYPE(message) != GST_MESSAGE_ERROR) return "";
  GError* error = nullptr;
  gchar* debug = nullptr;
  gst_message_parse_error(message, &error, &debug);
  std::string text = std::string(GST_OBJECT_NAME(GST_MESSAGE_SRC(message))) + ": " + error->message + " (" +
                     (debug != nullptr ? debug : "") + ")";
  g_clear_error(&error);
  g_free(debug);
  return text;
}

// An error already on the bus (non-blocking), as text; empty when none.
std::string pendingError(SoakPipeline& p) {
  GstBus* bus = gst_element_get_bus(p.pipeline());
  GstMessage* message = gst_bus_pop_filtered(bus, GST_MESSAGE_ERROR);
  gst_object_unref(bus);
  std::string text = errorText(message);
  if (message != nullptr) gst_message_unref(message);
  return text;
}

struct Output {
  SinkRecord video, audio;
};

// Runs `p` from NULL to EOS and back to NULL; what the sinks got.
Output runToEos(SoakPipeline& p) {
  if (::testing::Test::HasFailure()) return {};
  p.resetRecords();
  EXPECT_NE(p.setState(GST_STATE_PLAYING), GST_STATE_CHANGE_FAILURE);
  GstMessage* message = p.waitEosOrError();
  EXPECT_EQ(GST_MESSAGE_TYPE(message), GST_MESSAGE_EOS) << errorText(message);
  gst_message_unref(message);
  Output out{p.video(), p.audio()};
  EXPECT_EQ(p.setState(GST_STATE_NULL), GST_STATE_CHANGE_SUCCESS);
  return out;
}

// `line` run alone from NULL to EOS: the reference a disturbed run is compared with.
Output fullRun(const std::string& line) {
  SoakPipeline p(line);
  return runToEos(p);
}

// PLAYING until the audio sink has its first buffer (Festival has spoken):
// the point the mid-utterance tests disturb the stream at.
void playUntilFirstAudio(SoakPipeline& p) {
  ASSERT_FALSE(::testing::Test::HasFailure());
  ASSERT_NE(p.setState(GST_STATE_PLAYING), GST_STATE_CHANGE_FAILURE);
  p.waitAudioBuffers(1);
}

void expectSameOutput(const Output& a, const Output& b, const std::string& what) {
  EXPECT_EQ(a.video.pts, b.video.pts) << what << ": video PTS";
  EXPECT_EQ(a.video.bytes, b.video.bytes) << what << ": video bytes";
  EXPECT_EQ(a.video.hash, b.video.hash) << what << ": video content";
  EXPECT_EQ(a.audio.pts, b.audio.pts) << what << ": audio PTS";
  EXPECT_EQ(a.audio.bytes, b.audio.bytes) << what << ": audio bytes (samples)";
  EXPECT_EQ(a.audio.hash, b.audio.hash) << what << ": audio content";
  EXPECT_TRUE(a.video.eos && a.audio.eos) << what << ": EOS on both sinks";
}

// One cycle: PLAYING until the first video frame and the first audio buffer
// reached their sinks (Festival has spoken, vismorph renders), then NULL.
void cycle(SoakPipeline& p, int k) {
  p.resetRecords();
  ASSERT_NE(p.setState(GST_STATE_PLAYING), GST_STATE_CHANGE_FAILURE) << "cycle " << k;
  p.waitVideoBuffers(1);
  p.waitAudioBuffers(1);
  ASSERT_EQ(pendingError(p), "") << "cycle " << k;
  ASSERT_EQ(p.setState(GST_STATE_NULL), GST_STATE_CHANGE_SUCCESS) << "cycle " << k;
}

// Resident memory may grow by this much over the cycles after the first.
// The first cycle starts Festival (its Scheme heap), maps the model and
// fills the allocators' caches; after it, what a cycle allocates (the
// utterance's samples, a few frames of 384x480, the element's state) is
// freed at NULL, and glibc keeps freed blocks in its per-thread arenas for
// reuse. 16 MiB is headroom for that reuse and for fragmentation, while a leak
// of one frame per cycle (270 KiB in I420) exceeds it within 60 cycles and one
// of the utterance's audio (about 36 KiB) within 450.
constexpr long kRssGrowthBoundKiB = 16 * 1024;

// ASan holds freed memory in its quarantine (up to 256 MiB by design), so
// resident memory says nothing there; LeakSanitizer checks leaks instead.
#if defined(__SANITIZE_ADDRESS__)
constexpr bool kRssMeaningful = false;
#elif defined(__has_feature)
#if __has_feature(address_sanitizer)
constexpr bool kRssMeaningful = false;
#else
constexpr bool kRssMeaningful = true;
#endif
#else
constexpr bool kRssMeaningful = true;
#endif

// Live objects once every pad task thread has finished: a stopped task is
// released by its thread as it exits, which may come after set_state returns.
long settledLiveObjects(std::string* report) {
  gst_task_cleanup_all();
  return soak::liveObjects(report);
}

void soakCycles(bool live) {
  SoakPipeline p(launchLine("Hello world", live ? "is-live=true" : ""));
  ASSERT_FALSE(::testing::Test::HasFailure());
  cycle(p, 0);  // warm-up
  std::string before_report;
  const long objects_before = settledLiveObjects(&before_report);
  ASSERT_GE(objects_before, 0) << "the leaks tracer is not active";
  const long rss_before = soak::residentKiB();
  const int n = cycles();
  for (int k = 1; k <= n; ++k) {
    cycle(p, k);
    if (::testing::Test::HasFatalFailure()) return;
  }
  const long rss_after = soak::residentKiB();
  std::string after_report;
  const long objects_after = settledLiveObjects(&after_report);
  std::printf(
      "%s: %d cycles, VmRSS %ld KiB after the first, %ld KiB after the last (%+ld KiB); "
      "%ld objects alive after the first cycle, %ld after the last\n",
      live ? "live" : "non-live", n, rss_before, rss_after, rss_after - rss_before, objects_before,
      objects_after);
  EXPECT_EQ(objects_after, objects_before) << "alive after the first cycle:\n"
                                           << before_report << "alive after the last:\n"
                                           << after_report;
  if (kRssMeaningful) {
    EXPECT_LE(rss_after - rss_before, kRssGrowthBoundKiB);
  }
}

TEST(Soak, CyclesNullPlayingNull) { soakCycles(false); }

TEST(Soak, CyclesNullPlayingNullLive) { soakCycles(true); }

// Four pipelines in four threads of one process, each with its own text and
// its own copy of the default model: every output equals the same pipeline's
// output run alone.
TEST(Soak, FourPipelinesInFourThreads) {
  const std::string model = soak::defaultModelDir();
  gchar* tmp = g_dir_make_tmp("soak-models-XXXXXX", nullptr);
  ASSERT_NE(tmp, nullptr);
  const std::string root = tmp;
  g_free(tmp);
  const std::vector<std::string> texts = {"Hello world.", "Bob bought a big map.",
                                          "Peter picked a peck of peppers.",
                                          "The quick brown fox jumps over the lazy dog."};
  std::vector<std::string> lines;
  for (size_t i = 0; i < texts.size(); ++i) {
    const std::string dir = root + "/model-" + std::to_string(i);
    soak::copyDirectory(model, dir);
    lines.push_back(launchLine(texts[i], "", "model=\"" + dir + "\""));
  }
  std::vector<Output> alone;
  for (const std::string& line : lines) {
    alone.push_back(fullRun(line));
    EXPECT_GT(alone.back().video.pts.size(), 0u) << line;
  }
  std::vector<Output> together(lines.size());
  std::vector<std::thread> threads;
  for (size_t i = 0; i < lines.size(); ++i) {
    threads.emplace_back([&, i] {
      SoakPipeline p(lines[i]);
      together[i] = runToEos(p);
    });
  }
  for (std::thread& t : threads) t.join();
  for (size_t i = 0; i < lines.size(); ++i) expectSameOutput(together[i], alone[i], texts[i]);
  for (size_t i = 0; i < lines.size(); ++i) {
    const std::string dir = root + "/model-" + std::to_string(i);
    GDir* d = g_dir_open(dir.c_str(), 0, nullptr);
    while (const gchar* name = d != nullptr ? g_dir_read_name(d) : nullptr)
      g_unlink((dir + "/" + name).c_str());
    if (d != nullptr) g_dir_close(d);
    g_rmdir(dir.c_str());
  }
  g_rmdir(root.c_str());
}

// Time of the first frame of the grid (k * fps_d / fps_n s from 0) at or
// after t.
GstClockTime firstFrameAtOrAfter(GstClockTime t, int fps_n, int fps_d) {
  const guint64 k = gst_util_uint64_scale_ceil(t, guint64(fps_n), guint64(fps_d) * GST_SECOND);
  return gst_util_uint64_scale(k, guint64(fps_d) * GST_SECOND, guint64(fps_n));
}

// A flushing seek every 200 ms of stream time through one utterance: when
// the video sink gets the first frame at or after the next multiple of 200 ms,
// the test thread seeks (flushing, accurate) to that multiple. The stream
// then goes on from there: vismorph plans the rest of the utterance from the
// seek point (issue 14, 6.5), so the frames after the last seek are the
// frames of an unseeked run from that point on, and the audio is the
// unseeked run's samples from the seek point to the same end.
TEST(Soak, FlushingSeekEvery200ms) {
  const std::string line = launchLine(kLongSentence);
  const Output reference = fullRun(line);
  ASSERT_GT(reference.video.pts.size(), 30u);
  const GstClockTime end = reference.video.pts.back();
  std::printf("reference: %zu frames, last at %" GST_TIME_FORMAT
              ", %zu audio buffers, last at %" GST_TIME_FORMAT "\n",
              reference.video.pts.size(), GST_TIME_ARGS(end), reference.audio.pts.size(),
              GST_TIME_ARGS(reference.audio.pts.back()));
  constexpr GstClockTime kStep = 200 * GST_MSECOND;

  SoakPipeline p(line);
  std::mutex mutex;
  std::condition_variable wake;
  std::deque<GstClockTime> requests;
  GstClockTime next = kStep;
  p.onVideoBuffer([&](GstClockTime pts) {
    std::lock_guard<std::mutex> lock(mutex);
    if (pts == GST_CLOCK_TIME_NONE || pts < next || next >= end) return;
    requests.push_back(next);
    next += kStep;
    wake.notify_all();
  });
  ASSERT_NE(p.setState(GST_STATE_PLAYING), GST_STATE_CHANGE_FAILURE);
  int seeks = 0;
  GstClockTime last_target = 0;
  guint32 last_seqnum = GST_SEQNUM_INVALID;
  GstBus* bus = gst_element_get_bus(p.pipeline());
  GstMessage* done = nullptr;
  while (done == nullptr) {
    GstClockTime target = GST_CLOCK_TIME_NONE;
    {
      std::unique_lock<std::mutex> lock(mutex);
      // Wakes on a request, or on EOS/ERROR posted meanwhile (the bus is
      // polled after each buffer the sink records: it notifies the cond).
      wake.wait_for(lock, std::chrono::milliseconds(50), [&] { return !requests.empty(); });
      if (!requests.empty()) {
        target = requests.front();
        requests.pop_front();
      }
    }
    if (target != GST_CLOCK_TIME_NONE) {
      GstEvent* seek =
          gst_event_new_seek(1.0, GST_FORMAT_TIME, GstSeekFlags(GST_SEEK_FLAG_FLUSH | GST_SEEK_FLAG_ACCURATE),
                             GST_SEEK_TYPE_SET, gint64(target), GST_SEEK_TYPE_NONE, -1);
      last_seqnum = gst_event_get_seqnum(seek);
      ASSERT_TRUE(gst_element_send_event(p.pipeline(), seek)) << "seek to " << target;
      ++seeks;
      last_target = target;
      const SinkRecord v = p.video();
      std::printf("seek %d to %" GST_TIME_FORMAT ": video had %zu frames since the last flush\n", seeks,
                  GST_TIME_ARGS(target), v.pts.size());
    }
    done = gst_bus_pop_filtered(bus, GstMessageType(GST_MESSAGE_EOS | GST_MESSAGE_ERROR));
    if (done != nullptr && GST_MESSAGE_TYPE(done) == GST_MESSAGE_EOS) {
      std::lock_guard<std::mutex> lock(mutex);
      // EOS of a segment a pending seek replaces, or of one a seek already
      // replaced (the rest of the utterance after a seek is short, so its
      // EOS may be posted while the next seek is made; it carries the seqnum
      // of the seek that started it): go on.
      if (!requests.empty() || (seeks > 0 && gst_message_get_seqnum(done) != last_seqnum)) {
        gst_message_unref(done);
        done = nullptr;
      }
    }
  }
  gst_object_unref(bus);
  EXPECT_EQ(GST_MESSAGE_TYPE(done), GST_MESSAGE_EOS) << errorText(done);
  gst_message_unref(done);
  const Output seeked{p.video(), p.audio()};
  ASSERT_EQ(p.setState(GST_STATE_NULL), GST_STATE_CHANGE_SUCCESS);

  EXPECT_EQ(GstClockTime(seeks), (end - 1) / kStep) << "one seek per 200 ms of the utterance";
  EXPECT_EQ(seeked.video.flush_stops, seeks);
  EXPECT_EQ(seeked.video.segment.start, last_target);
  std::vector<GstClockTime> expected_video;
  for (GstClockTime t : reference.video.pts) {
    if (t >= firstFrameAtOrAfter(last_target, 30, 1)) expected_video.push_back(t);
  }
  EXPECT_EQ(seeked.video.pts, expected_video) << "frames after the last seek, to " << last_target;
  ASSERT_FALSE(seeked.audio.pts.empty());
  EXPECT_EQ(seeked.audio.pts.front(), last_target) << "audio restarts at the seek target's sample";
  EXPECT_EQ(seeked.audio.end, reference.audio.end) << "audio ends where the unseeked run's does";
  // festivalsrc's first sample is the first not before the target; the
  // rest is the unseeked run's, neither padded nor cut.
  ASSERT_GT(reference.audio.rate, 0);
  const uint64_t skipped = gst_util_uint64_scale_int_ceil(last_target, reference.audio.rate, GST_SECOND);
  EXPECT_EQ(seeked.audio.bytes, reference.audio.bytes - 2 * skipped) << "samples after the seek point";
  EXPECT_TRUE(seeked.video.eos && seeked.audio.eos);
}

// A reverse-rate seek mid-utterance is refused before anything flushes
// (issue 14, 6.5): the seek fails, vismorph says why on the bus, no sink sees
// a flush, and the stream goes on to the same output as an unseeked run.
TEST(Soak, ReverseSeekIsRefusedBeforeFlushing) {
  const std::string line = launchLine(kLongSentence);
  const Output full = fullRun(line);
  SoakPipeline p(line);
  ASSERT_FALSE(::testing::Test::HasFailure());
  ASSERT_NE(p.setState(GST_STATE_PLAYING), GST_STATE_CHANGE_FAILURE);
  p.waitVideoBuffers(1);
  EXPECT_FALSE(gst_element_seek(p.pipeline(), -1.0, GST_FORMAT_TIME, GST_SEEK_FLAG_FLUSH, GST_SEEK_TYPE_SET,
                                0, GST_SEEK_TYPE_SET, gint64(GST_SECOND)));
  // Posted while the seek was handled (waiting for EOS would drop it).
  GstBus* bus = gst_element_get_bus(p.pipeline());
  GstMessage* warning = gst_bus_pop_filtered(bus, GST_MESSAGE_WARNING);
  gst_object_unref(bus);
  ASSERT_NE(warning, nullptr) << "no warning on the bus";
  GError* error = nullptr;
  gst_message_parse_warning(warning, &error, nullptr);
  EXPECT_EQ(std::string(GST_OBJECT_NAME(GST_MESSAGE_SRC(warning))), "v");
  EXPECT_STREQ(
      error->message,
      "vismorph cannot play backwards: it refused a seek with rate -1 (nothing was flushed). Seek with a "
      "positive rate.");
  g_clear_error(&error);
  gst_message_unref(warning);
  GstMessage* message = p.waitEosOrError();
  EXPECT_EQ(GST_MESSAGE_TYPE(message), GST_MESSAGE_EOS) << errorText(message);
  gst_message_unref(message);
  const Output out{p.video(), p.audio()};
  EXPECT_EQ(out.video.flush_stops, 0);
  EXPECT_EQ(out.audio.flush_stops, 0);
  expectSameOutput(out, full, "after the refused seek");
  EXPECT_EQ(p.setState(GST_STATE_NULL), GST_STATE_CHANGE_SUCCESS);
}

// festivalsrc alone refuses a reverse seek before GstBaseSrc would flush
// (which left the stream flushed and without a segment): no flush reaches
// the sink, and the stream plays on to EOS.
TEST(Soak, FestivalsrcRefusesAReverseSeekBeforeFlushing) {
  GstElement* pipeline =
      gst_parse_launch("festivalsrc text=\"Hello world.\" ! fakesink name=sink sync=false", nullptr);
  ASSERT_NE(pipeline, nullptr);
  gst_object_ref_sink(pipeline);
  GstElement* sink = gst_bin_get_by_name(GST_BIN(pipeline), "sink");
  GstPad* pad = gst_element_get_static_pad(sink, "sink");
  std::atomic<int> flushes{0};
  gst_pad_add_probe(
      pad, GST_PAD_PROBE_TYPE_EVENT_FLUSH,
      [](GstPad*, GstPadProbeInfo* info, gpointer data) {
        if (GST_EVENT_TYPE(GST_PAD_PROBE_INFO_EVENT(info)) == GST_EVENT_FLUSH_START)
          ++*static_cast<std::atomic<int>*>(data);
        return GST_PAD_PROBE_OK;
      },
      &flushes, nullptr);
  ASSERT_NE(gst_element_set_state(pipeline, GST_STATE_PAUSED), GST_STATE_CHANGE_FAILURE);
  ASSERT_EQ(gst_element_get_state(pipeline, nullptr, nullptr, GST_CLOCK_TIME_NONE), GST_STATE_CHANGE_SUCCESS);
  EXPECT_FALSE(gst_element_seek(pipeline, -1.0, GST_FORMAT_TIME, GST_SEEK_FLAG_FLUSH, GST_SEEK_TYPE_SET, 0,
                                GST_SEEK_TYPE_SET, gint64(GST_SECOND)));
  EXPECT_EQ(flushes.load(), 0);
  ASSERT_NE(gst_element_set_state(pipeline, GST_STATE_PLAYING), GST_STATE_CHANGE_FAILURE);
  GstBus* bus = gst_element_get_bus(pipeline);
  GstMessage* message = gst_bus_timed_pop_filtered(bus, GST_CLOCK_TIME_NONE,
                                                   GstMessageType(GST_MESSAGE_EOS | GST_MESSAGE_ERROR));
  EXPECT_EQ(GST_MESSAGE_TYPE(message), GST_MESSAGE_EOS) << errorText(message);
  gst_message_unref(message);
  gst_object_unref(bus);
  EXPECT_EQ(flushes.load(), 0);
  EXPECT_EQ(gst_element_set_state(pipeline, GST_STATE_NULL), GST_STATE_CHANGE_SUCCESS);
  gst_object_unref(pad);
  gst_object_unref(sink);
  gst_object_unref(pipeline);
}

// What festivalsrc pushes, seen by a probe on its src pad: each buffer's
// samples (before EOS, and how many after), the `samples` of each
// miketalk/utterance event, EOS. `before_buffer` (when set) runs in
// festivalsrc's streaming thread before each buffer goes on, with the
// buffer's index and how many utterance events came before it: the tests
// disturb the stream there, at a point of the text that does not depend on
// how loaded the machine is (from the test thread, Festival sometimes
// finished the whole text first).
class SourceProbe {
 public:
  SourceProbe(SoakPipeline& p, std::function<void(size_t buffer, size_t utterances)> before_buffer)
      : before_buffer_(std::move(before_buffer)) {
    GstElement* src = p.byName("src");
    pad_ = gst_element_get_static_pad(src, "src");
    gst_object_unref(src);
    gst_pad_add_probe(pad_, GstPadProbeType(GST_PAD_PROBE_TYPE_BUFFER | GST_PAD_PROBE_TYPE_EVENT_DOWNSTREAM),
                      &SourceProbe::probe, this, nullptr);
  }
  ~SourceProbe() { gst_object_unref(pad_); }
  SourceProbe(const SourceProbe&) = delete;
  SourceProbe& operator=(const SourceProbe&) = delete;

  std::vector<int64_t> bufferSamples() {
    std::lock_guard<std::mutex> lock(mutex_);
    return buffer_samples_;
  }
  std::vector<int64_t> utteranceSamples() {
    std::lock_guard<std::mutex> lock(mutex_);
    return utterance_samples_;
  }
  bool eos() {
    std::lock_guard<std::mutex> lock(mutex_);
    return eos_;
  }
  int buffersAfterEos() {
    std::lock_guard<std::mutex> lock(mutex_);
    return buffers_after_eos_;
  }

 private:
  static GstPadProbeReturn probe(GstPad*, GstPadProbeInfo* info, gpointer data) {
    auto* self = static_cast<SourceProbe*>(data);
    size_t buffer = 0, utterances = 0;
    bool act = false;
    {
      std::lock_guard<std::mutex> lock(self->mutex_);
      if ((info->type & GST_PAD_PROBE_TYPE_BUFFER) != 0) {
        if (self->eos_) {
          ++self->buffers_after_eos_;
        } else {
          buffer = self->buffer_samples_.size();
          utterances = self->utterance_samples_.size();
          self->buffer_samples_.push_back(int64_t(gst_buffer_get_size(GST_PAD_PROBE_INFO_BUFFER(info)) / 2));
          act = bool(self->before_buffer_);
        }
      } else {
        GstEvent* event = GST_PAD_PROBE_INFO_EVENT(info);
        if (GST_EVENT_TYPE(event) == GST_EVENT_EOS) self->eos_ = true;
        const GstStructure* s = gst_event_get_structure(event);
        gint64 samples = 0;
        if (s != nullptr && gst_structure_has_name(s, "miketalk/utterance") &&
            gst_structure_get_int64(s, "samples", &samples))
          self->utterance_samples_.push_back(samples);
      }
    }
    if (act) self->before_buffer_(buffer, utterances);
    return GST_PAD_PROBE_OK;
  }

  GstPad* pad_ = nullptr;
  const std::function<void(size_t, size_t)> before_buffer_;
  std::mutex mutex_;
  std::vector<int64_t> buffer_samples_;  // before EOS
  int buffers_after_eos_ = 0;
  bool eos_ = false;
  std::vector<int64_t> utterance_samples_;
};

// The 30 fps frame grid from 0 over `samples` at `rate`.
std::vector<GstClockTime> frameGrid(int64_t samples, int rate) {
  const uint64_t frames = gst_util_uint64_scale_ceil(uint64_t(samples), 30, uint64_t(rate));
  std::vector<GstClockTime> grid;
  for (uint64_t k = 0; k < frames; ++k) grid.push_back(gst_util_uint64_scale(k, GST_SECOND, 30));
  return grid;
}

// No streaming thread left in `names`: every src pad task has stopped.
void expectNoPadTaskLeft(SoakPipeline& p, std::initializer_list<const char*> names) {
  for (const char* name : names) {
    GstElement* e = p.byName(name);
    GstIterator* it = gst_element_iterate_src_pads(e);
    GValue item = G_VALUE_INIT;
    while (gst_iterator_next(it, &item) == GST_ITERATOR_OK) {
      GstPad* pad = GST_PAD(g_value_get_object(&item));
      EXPECT_EQ(gst_pad_get_task_state(pad), GST_TASK_STOPPED) << GST_OBJECT_NAME(pad) << " of " << name;
      g_value_reset(&item);
    }
    g_value_unset(&item);
    gst_iterator_free(it);
    gst_object_unref(e);
  }
}

// EOS sent into the pipeline while Festival is mid-text, from festivalsrc's
// streaming thread before its first buffer leaves: inside the first of
// three sentences however loaded the machine. That thread holds its own
// stream lock (recursive), so GstBaseSrc's EOS handling does not wait on
// it. festivalsrc pushes that one buffer and then EOS; vismorph completes
// the cut utterance with silence (docs/vismorph.md, Events) and warns; both
// sinks get EOS, and at NULL no streaming task is left.
TEST(Soak, EosMidUtterance) {
  SoakPipeline p(launchLine(kThreeSentences));
  ASSERT_FALSE(::testing::Test::HasFailure());
  std::atomic<bool> eos_sent{false};
  SourceProbe source(p, [&](size_t buffer, size_t) {
    if (buffer == 0) eos_sent = gst_element_send_event(p.pipeline(), gst_event_new_eos());
  });
  ASSERT_NE(p.setState(GST_STATE_PLAYING), GST_STATE_CHANGE_FAILURE);
  std::vector<std::string> warnings;
  GstMessage* message = p.waitEosOrError(&warnings);
  EXPECT_EQ(GST_MESSAGE_TYPE(message), GST_MESSAGE_EOS) << errorText(message);
  gst_message_unref(message);
  const Output out{p.video(), p.audio()};
  ASSERT_EQ(p.setState(GST_STATE_NULL), GST_STATE_CHANGE_SUCCESS);

  EXPECT_TRUE(eos_sent);
  // One buffer of the default blocksize (4096 bytes), then EOS and nothing
  // after it; the first sentence is longer than that buffer, and it is the
  // only utterance festivalsrc announced.
  EXPECT_EQ(source.bufferSamples(), std::vector<int64_t>{2048});
  EXPECT_TRUE(source.eos());
  EXPECT_EQ(source.buffersAfterEos(), 0);
  const std::vector<int64_t> utterances = source.utteranceSamples();
  ASSERT_EQ(utterances.size(), 1u);
  const int64_t utterance = utterances[0];
  EXPECT_GT(utterance, 2048);
  std::printf("first utterance: %" G_GINT64_FORMAT " samples; out: %zu frames, %" G_GUINT64_FORMAT
              " audio bytes in %zu buffers\n",
              utterance, out.video.pts.size(), out.audio.bytes, out.audio.pts.size());
  EXPECT_TRUE(out.video.eos && out.audio.eos);
  EXPECT_EQ(out.audio.bytes, uint64_t(2 * utterance)) << "the cut utterance, completed with silence";
  EXPECT_EQ(warnings, std::vector<std::string>{"v: utterance 0 ended (end of stream) after 2048 of its " +
                                               std::to_string(utterance) +
                                               " samples; vismorph filled the rest with silence."});
  ASSERT_GT(out.audio.rate, 0);
  EXPECT_EQ(out.video.pts, frameGrid(utterance, out.audio.rate));
  expectNoPadTaskLeft(p, {"src", "v"});
}

// PLAYING -> PAUSED -> PLAYING -> PAUSED -> READY mid-text, then PLAYING to
// EOS: READY ends the stream, so the run after it is the full run, exactly.
TEST(Soak, StateChangesMidUtterance) {
  const std::string line = launchLine(kThreeSentences);
  const Output full = fullRun(line);
  SoakPipeline p(line);
  playUntilFirstAudio(p);
  if (::testing::Test::HasFatalFailure()) return;
  ASSERT_NE(p.setState(GST_STATE_PAUSED), GST_STATE_CHANGE_FAILURE);
  ASSERT_NE(p.setState(GST_STATE_PLAYING), GST_STATE_CHANGE_FAILURE);
  p.waitAudioBuffers(3);
  ASSERT_NE(p.setState(GST_STATE_PAUSED), GST_STATE_CHANGE_FAILURE);
  ASSERT_EQ(p.setState(GST_STATE_READY), GST_STATE_CHANGE_SUCCESS);
  ASSERT_EQ(pendingError(p), "");
  const Output again = runToEos(p);
  expectSameOutput(again, full, "run after READY");
}

// vismorph's audio pad unlinked mid-text: the video still reaches EOS with
// every frame of the full run (the flow combiner only stops when every pad is
// unlinked). The unlinked audio sink is taken out of the pipeline, as an
// application that unlinks a branch must do: a bin posts EOS once every sink
// in it has had EOS, and none can reach a sink that nothing links to (this
// test hung there before, with vismorph and festivalsrc done and paused).
// It is unlinked from an IDLE probe, between two of vismorph's pushes, as an
// application changes a running pipeline: unlinked from the test thread, a
// push already past the peer check reached the sink as it went to NULL and
// came back FLUSHING, vismorph passed that upstream, and festivalsrc paused
// with neither EOS nor an error: the hang seen once at load 15 (found
// 2026-12-22 with gdb on a hung run: video sink at frame 45 of 220, the
// audio sink at its first buffer, every task paused or waiting for data).
TEST(Soak, AudioPadUnlinkedMidUtterance) {
  const std::string line = launchLine(kThreeSentences);
  const Output full = fullRun(line);
  SoakPipeline p(line);
  playUntilFirstAudio(p);
  if (::testing::Test::HasFatalFailure()) return;
  GstElement* v = p.byName("v");
  GstElement* sink = p.byName("audio");
  GstPad* src = gst_element_get_static_pad(v, "audio");
  GstPad* peer = gst_element_get_static_pad(sink, "sink");
  struct Unlink {
    GstPad* src;
    GstPad* peer;
    std::mutex mutex;
    std::condition_variable done_cond;
    bool done = false;
    bool ok = false;
  } unlink{src, peer, {}, {}, false, false};
  gst_pad_add_probe(
      src, GST_PAD_PROBE_TYPE_IDLE,
      [](GstPad*, GstPadProbeInfo*, gpointer data) {
        auto* u = static_cast<Unlink*>(data);
        const bool ok = gst_pad_unlink(u->src, u->peer);
        std::lock_guard<std::mutex> lock(u->mutex);
        u->ok = ok;
        u->done = true;
        u->done_cond.notify_all();
        return GST_PAD_PROBE_REMOVE;
      },
      &unlink, nullptr);
  {
    std::unique_lock<std::mutex> lock(unlink.mutex);
    unlink.done_cond.wait(lock, [&] { return unlink.done; });
    ASSERT_TRUE(unlink.ok);
  }
  ASSERT_EQ(gst_element_set_state(sink, GST_STATE_NULL), GST_STATE_CHANGE_SUCCESS);
  ASSERT_TRUE(gst_bin_remove(GST_BIN(p.pipeline()), sink));
  GstMessage* message = p.waitEosOrError();
  EXPECT_EQ(GST_MESSAGE_TYPE(message), GST_MESSAGE_EOS) << errorText(message);
  gst_message_unref(message);
  const SinkRecord video = p.video();
  EXPECT_TRUE(video.eos);
  EXPECT_EQ(video.pts, full.video.pts);
  EXPECT_EQ(video.hash, full.video.hash);
  EXPECT_EQ(p.setState(GST_STATE_NULL), GST_STATE_CHANGE_SUCCESS);
  gst_object_unref(peer);
  gst_object_unref(src);
  gst_object_unref(sink);
  gst_object_unref(v);
}

// festivalsrc unlinked from vismorph mid-text, in festivalsrc's streaming
// thread before the first buffer of the second sentence leaves (its event
// has gone to vismorph): that buffer finds no peer, festivalsrc stops with a
// not-linked streaming error on the bus, and the pipeline goes to NULL. The
// sinks get the first sentence, all of it, and no EOS. (From the test thread
// after the first audio buffer, festivalsrc had sometimes finished the text,
// and then there was no error.) The unlink waits until the pipeline is
// PLAYING: the test is about a source unlinked while playing, and on a busy
// machine (load 8) setState(PLAYING) returned FAILURE in 2 of about 50 runs,
// 270-460 ms in, about when festivalsrc began the second sentence: the
// not-linked error came before the sinks had prerolled and the state change
// failed with it (not seen again in 150 runs with a diagnostic; the wait
// takes that order out of the test).
TEST(Soak, SourceUnlinkedMidUtterance) {
  SoakPipeline p(launchLine(kThreeSentences));
  ASSERT_FALSE(::testing::Test::HasFailure());
  GstElement* src = p.byName("src");
  GstElement* v = p.byName("v");
  GstElement* pipeline = p.pipeline();
  std::atomic<int> unlinked_at{-1};
  std::atomic<bool> unlinked_while_playing{false};
  SourceProbe source(p, [&](size_t buffer, size_t utterances) {
    if (utterances == 2 && unlinked_at < 0) {
      // Vismorph has the whole first sentence (the second's event came), so
      // its frames preroll the sinks without this thread. get_state sleeps
      // until the pipeline's state change (to PLAYING: its pending state is
      // set before festivalsrc starts streaming) completes or fails, woken by
      // the change itself, so no order of threads is assumed; a minute bounds
      // a pipeline that never gets there (then the test fails below).
      GstState state = GST_STATE_VOID_PENDING, pending = GST_STATE_VOID_PENDING;
      const GstStateChangeReturn ret = gst_element_get_state(pipeline, &state, &pending, 60 * GST_SECOND);
      unlinked_while_playing =
          ret == GST_STATE_CHANGE_SUCCESS && state == GST_STATE_PLAYING && pending == GST_STATE_VOID_PENDING;
      gst_element_unlink(src, v);
      unlinked_at = int(buffer);
    }
  });
  ASSERT_NE(p.setState(GST_STATE_PLAYING), GST_STATE_CHANGE_FAILURE);
  GstMessage* message = p.waitEosOrError();
  ASSERT_EQ(GST_MESSAGE_TYPE(message), GST_MESSAGE_ERROR);
  EXPECT_EQ(std::string(GST_OBJECT_NAME(GST_MESSAGE_SRC(message))), "src");
  EXPECT_NE(errorText(message).find("not-linked"), std::string::npos) << errorText(message);
  gst_message_unref(message);
  EXPECT_TRUE(unlinked_while_playing.load());
  // What vismorph made of the first sentence reaches the sinks (its tasks go
  // on): wait for all of it, then NULL.
  const std::vector<int64_t> utterances = source.utteranceSamples();
  ASSERT_EQ(utterances.size(), 2u);
  const std::vector<int64_t> buffers = source.bufferSamples();
  int64_t first_sentence_buffers = 0;
  for (int64_t left = utterances[0]; left > 0 && size_t(first_sentence_buffers) < buffers.size();)
    left -= buffers[size_t(first_sentence_buffers++)];
  EXPECT_EQ(unlinked_at.load(), int(first_sentence_buffers)) << "the second sentence's first buffer";
  EXPECT_EQ(buffers.size(), size_t(first_sentence_buffers) + 1) << "and none after it";
  p.waitAudioBytes(uint64_t(2 * utterances[0]));
  const SinkRecord audio_seen = p.audio();
  ASSERT_GT(audio_seen.rate, 0);
  const std::vector<GstClockTime> grid = frameGrid(utterances[0], audio_seen.rate);
  p.waitVideoBuffers(grid.size());
  EXPECT_EQ(p.setState(GST_STATE_NULL), GST_STATE_CHANGE_SUCCESS);
  const Output out{p.video(), p.audio()};
  EXPECT_EQ(out.audio.bytes, uint64_t(2 * utterances[0]));
  EXPECT_EQ(out.video.pts, grid);
  EXPECT_FALSE(out.video.eos || out.audio.eos);
  // GstBaseSrc sends EOS after a fatal flow return; unlinked, it reaches no one.
  EXPECT_TRUE(source.eos());
  EXPECT_EQ(source.buffersAfterEos(), 0);
  expectNoPadTaskLeft(p, {"src", "v"});
  gst_object_unref(v);
  gst_object_unref(src);
}

}  // namespace

int main(int argc, char** argv) {
  // Every object and buffer is counted, so that the cycle tests can say
  // whether a cycle left one alive.
  g_setenv("GST_TRACERS", "leaks", FALSE);
  gst_init(&argc, &argv);
  ::testing::InitGoogleTest(&argc, argv);
  const int result = RUN_ALL_TESTS();
  gst_deinit();
  return result;
}
