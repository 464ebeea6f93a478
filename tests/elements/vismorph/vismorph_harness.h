// SPDX-License-Identifier: LGPL-2.1-or-later
// Helpers of vismorph's element tests: a harness on both src pads, utterance
// timelines and their audio, and the expected plan recomputed with the lib.
#pragma once

#include <gst/check/gstharness.h>
#include <gst/gst.h>

#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "model/face_model.h"
#include "timeline/coarticulation.h"
#include "timeline/frame_plan.h"
#include "timeline/utterance.h"

namespace miketalk::test {

constexpr int kRate = 16000;

// (phone, milliseconds) -> a timeline with contiguous phones at kRate.
UtteranceTimeline makeTimeline(uint64_t id, const std::vector<std::pair<std::string, int>>& phones_ms,
                               int rate = kRate);
// "hello world" in radio phones, 950 ms.
UtteranceTimeline helloWorld(uint64_t id = 1);

// A 200 Hz tone of `samples` samples (any voice-like signal serves).
std::vector<int16_t> tone(int64_t samples, int rate = kRate);

// vismorph's default `coarticulation` (a test checks the property's default).
constexpr double kDefaultCoarticulation = 0.5;

// What vismorph plans for `timeline` with `model` (model order = map order),
// landing `start_ns` after the segment start on the frame grid, with the
// frames' blends at `coarticulation` (data/phonemaps/radio.dominance).
FramePlan expectedPlan(const UtteranceTimeline& timeline, const FaceModel& model, int fps_n, int fps_d,
                       double max_displacement, double max_stretch = 0.0,
                       AlphaSchedule schedule = AlphaSchedule::kMonotoneCubic, int64_t start_ns = 0,
                       double coarticulation = kDefaultCoarticulation);
// The dominance model vismorph uses for `timeline`.
std::shared_ptr<const Coarticulation> expectedCoarticulation(const UtteranceTimeline& timeline);

struct BusMessages {
  std::vector<std::string> errors, warnings;  // first message texts
  std::vector<std::string> error_debug;
  std::vector<GstStructure*> plans;  // miketalk/vismorph-plan (owned)
  int latency = 0;
  // QoS messages: (running time of the dropped frame, dropped count so far).
  std::vector<std::pair<GstClockTime, guint64>> qos;
  ~BusMessages();
};

// Every message on `bus` so far.
BusMessages popMessages(GstBus* bus);

// A vismorph with no harness (the harness starts the element at once), for
// the tests of start-up errors and properties.
struct BareVisMorph {
  // `model` as for VisMorphHarness.
  explicit BareVisMorph(std::shared_ptr<const FaceModel> model,
                        const std::vector<std::pair<std::string, std::string>>& properties = {});
  ~BareVisMorph();
  GstElement* element = nullptr;
  GstBus* bus = nullptr;
};

class VisMorphHarness {
 public:
  // `model`: a model loaded from a directory (writtenModel()), which becomes
  // the `model` property; nullptr leaves the property to `properties`.
  // `video_caps`: what the video sink accepts; `with_audio`: a harness on `audio`.
  // The living face (blinks, brows, gaze, head-motion) is off unless
  // `properties` set them.
  VisMorphHarness(std::shared_ptr<const FaceModel> model, const std::string& video_caps,
                  bool with_audio = true,
                  const std::vector<std::pair<std::string, std::string>>& properties = {});
  ~VisMorphHarness();

  GstElement* element() const { return element_; }
  GstHarness* video() const { return video_; }
  GstHarness* audio() const { return audio_; }

  // Moves the element to PLAYING; false when the state change failed.
  bool play();

  // stream-start, caps (S16LE mono at `rate`), a TIME segment from `start`.
  bool pushStreamHeader(int rate = kRate, GstClockTime segment_start = 0);
  // The miketalk/utterance event of `timeline` starting at `start`.
  bool pushUtteranceEvent(const UtteranceTimeline& timeline, GstClockTime start);
  // `samples` in buffers of `chunk` samples, the first at `start`.
  GstFlowReturn pushAudio(const std::vector<int16_t>& samples, GstClockTime start, int64_t chunk = 800,
                          int rate = kRate);
  bool pushEos();
  // `timeline`'s utterance event and then its audio, both at `at` (a tone
  // of its length, or silence when `silent`), and `at` moved to its end, as
  // festivalsrc sends one utterance after another: false when a push failed.
  bool speak(const UtteranceTimeline& timeline, GstClockTime& at, bool silent = false);

  // Each pad's task pushes its buffers and then EOS, in order: these wait
  // for EOS and return every buffer before it.
  std::vector<GstBuffer*> takeVideo();
  std::vector<GstBuffer*> takeAudioUntilEos();
  // The buffers on `src` so far, without waiting.
  std::vector<GstBuffer*> takeVideoNow();
  // Events seen on a pad so far, in order (the harness keeps them).
  std::vector<GstEvent*> takeEvents(GstHarness* h);

  BusMessages messages();

 private:
  GstElement* element_ = nullptr;
  GstBus* bus_ = nullptr;
  GstHarness* video_ = nullptr;
  GstHarness* audio_ = nullptr;
  std::vector<GstBuffer*> takeUntilEos(GstHarness* h, std::vector<GstEvent*>& events);
  std::vector<GstEvent*> audio_events_, video_events_;  // pulled while waiting for EOS
};

void unrefAll(std::vector<GstBuffer*>& buffers);
void unrefAll(std::vector<GstEvent*>& events);

}  // namespace miketalk::test
