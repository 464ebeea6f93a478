// SPDX-License-Identifier: LGPL-2.1-or-later
// A festivalsrc ! vismorph pipeline, ending in two fakesinks (video and
// audio), that records what reaches each sink: PTS, bytes and a hash of
// every buffer, segments and flushes. The soak and concurrency tests
// (test_soak.cc) drive it through the elements' public interface only.
#pragma once

#include <gst/gst.h>

#include <condition_variable>
#include <cstdint>
#include <functional>
#include <mutex>
#include <string>
#include <vector>

namespace soak {

// What one sink received since the last flush-stop (and in all).
struct SinkRecord {
  std::vector<GstClockTime> pts;           // of the buffers since the last flush-stop
  uint64_t bytes = 0;                      // since the last flush-stop
  uint64_t hash = 1469598103934665603ull;  // FNV-1a over PTS and bytes, since the last flush-stop
  GstClockTime end = GST_CLOCK_TIME_NONE;  // PTS + duration of the last buffer since the last flush-stop
  int rate = 0;                            // the caps' rate (audio)
  uint64_t buffers_total = 0;              // every buffer, flushes or not
  int flush_stops = 0;
  bool eos = false;
  GstSegment segment{};  // the last one
};

class SoakPipeline {
 public:
  // `launch` is a gst-launch description with elements named `video` and
  // `audio` (the two fakesinks); the sinks' pads get the recording probes.
  explicit SoakPipeline(const std::string& launch);
  ~SoakPipeline();
  SoakPipeline(const SoakPipeline&) = delete;
  SoakPipeline& operator=(const SoakPipeline&) = delete;

  GstElement* pipeline() const { return pipeline_; }
  GstElement* byName(const char* name) const;  // caller unrefs

  // Sets the state and waits for the change to complete (no timeout: a hang
  // is a failure the test runner reports). Returns the final result.
  GstStateChangeReturn setState(GstState state);
  // Waits for EOS or ERROR on the bus; returns the message (caller unrefs).
  // The warnings posted before it are appended to `warnings` when it is set,
  // as "element: message" (and dropped, like every other message, when not).
  GstMessage* waitEosOrError(std::vector<std::string>* warnings = nullptr);
  // Waits until `video` has received at least `buffers` buffers in all.
  void waitVideoBuffers(uint64_t buffers);
  // Waits until `audio` has received at least `buffers` buffers in all.
  void waitAudioBuffers(uint64_t buffers);
  // Waits until `audio` has received at least `bytes` since the last flush.
  void waitAudioBytes(uint64_t bytes);

  // Called in the video sink's streaming thread for every buffer, before it
  // is recorded (the seek test uses it to ask for seeks).
  void onVideoBuffer(std::function<void(GstClockTime pts)> callback);

  SinkRecord video() const;
  SinkRecord audio() const;
  // Both records reset (a run after NULL starts clean).
  void resetRecords();

 private:
  static GstPadProbeReturn probe(GstPad* pad, GstPadProbeInfo* info, gpointer user_data);
  void record(bool is_video, GstPadProbeInfo* info);
  void waitBuffers(bool is_video, uint64_t buffers);

  GstElement* pipeline_ = nullptr;
  mutable std::mutex mutex_;
  std::condition_variable changed_;
  SinkRecord video_, audio_;
  std::function<void(GstClockTime)> video_callback_;
};

// Resident set size of this process in KiB (VmRSS of /proc/self/status).
long residentKiB();

// Copies every regular file of directory `from` into the new directory `to`.
void copyDirectory(const std::string& from, const std::string& to);

// The default model of MIKETALK_DATA_DIR (fails the test when it is missing).
std::string defaultModelDir();

}  // namespace soak

namespace soak {

// Objects (GstObject and GstMiniObject) the leaks tracer counts alive now;
// -1 when the leaks tracer is not active (GST_TRACERS=leaks before gst_init).
// When `report` is set, the alive objects' descriptions are appended to it.
long liveObjects(std::string* report = nullptr);

}  // namespace soak
