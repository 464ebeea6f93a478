// SPDX-License-Identifier: LGPL-2.1-or-later
// vismorph through GstHarness with a small in-memory face model: caps, every
// buffer's PTS and duration against the frame plan recomputed with the lib,
// the pixels of every frame, the audio on `audio`, events, flushing, latency,
// state cycling and the bad-input errors. The element is linked into this
// program and registered statically (see main()).
#include <gst/check/gstharness.h>
#include <gst/check/gsttestclock.h>
#include <gst/gst.h>
#include <gst/video/video.h>
#include <gtest/gtest.h>

#include <glib/gstdio.h>
#include <unistd.h>

#include <algorithm>
#include <map>
#include <memory>
#include <string>

#include "morph/blend_renderer.h"
#include "morph/morpher.h"
#include "test_face_model.h"
#include "timeline-event.h"
#include "timeline/coarticulated_plan.h"
#include "timeline/exposure.h"
#include "timeline/output_clock.h"
#include "vismorph.h"
#include "timeline/timeline_remainder.h"
#include "vismorph_harness.h"

namespace miketalk::test {
namespace {

GstClockTime frameTime(int64_t k, int n, int d) { return gst_util_uint64_scale(k, d * GST_SECOND, n); }

bool contains(const std::vector<std::string>& texts, const std::string& part) {
  return std::any_of(texts.begin(), texts.end(),
                     [&](const std::string& t) { return t.find(part) != std::string::npos; });
}

int countContaining(const std::vector<std::string>& texts, const std::string& part) {
  return static_cast<int>(std::count_if(
      texts.begin(), texts.end(), [&](const std::string& t) { return t.find(part) != std::string::npos; }));
}

// The BGR pixel (x, y) of a BGR video buffer of the test model's size.
cv::Vec3b pixel(GstBuffer* buffer, int x, int y) {
  GstVideoInfo info;
  gst_video_info_set_format(&info, GST_VIDEO_FORMAT_BGR, TestFaceModel::kWidth, TestFaceModel::kHeight);
  GstVideoFrame frame;
  EXPECT_TRUE(gst_video_frame_map(&frame, &info, buffer, GST_MAP_READ));
  const guint8* row = static_cast<const guint8*>(GST_VIDEO_FRAME_PLANE_DATA(&frame, 0)) +
                      y * GST_VIDEO_FRAME_PLANE_STRIDE(&frame, 0);
  cv::Vec3b px(row[3 * x], row[3 * x + 1], row[3 * x + 2]);
  gst_video_frame_unmap(&frame);
  return px;
}

bool equalsImage(GstBuffer* buffer, const cv::Mat& image) {
  GstVideoInfo info;
  gst_video_info_set_format(&info, GST_VIDEO_FORMAT_BGR, image.cols, image.rows);
  GstVideoFrame frame;
  if (!gst_video_frame_map(&frame, &info, buffer, GST_MAP_READ)) return false;
  bool same = true;
  for (int y = 0; y < image.rows && same; ++y) {
    const guint8* row = static_cast<const guint8*>(GST_VIDEO_FRAME_PLANE_DATA(&frame, 0)) +
                        y * GST_VIDEO_FRAME_PLANE_STRIDE(&frame, 0);
    same = std::equal(row, row + 3 * image.cols, image.ptr<guint8>(y));
  }
  gst_video_frame_unmap(&frame);
  return same;
}

int64_t totalSamples(const std::vector<GstBuffer*>& audio) {
  int64_t n = 0;
  for (GstBuffer* b : audio) n += static_cast<int64_t>(gst_buffer_get_size(b) / 2);
  return n;
}

// Every audio buffer starts where the last ended, at start + samples / rate.
void expectContinuousAudio(const std::vector<GstBuffer*>& audio, GstClockTime start, int rate = kRate) {
  int64_t at = 0;
  for (GstBuffer* b : audio) {
    int64_t n = static_cast<int64_t>(gst_buffer_get_size(b) / 2);
    ASSERT_EQ(GST_BUFFER_PTS(b), start + samplesToNs(at, rate)) << "audio buffer at sample " << at;
    ASSERT_EQ(GST_BUFFER_DURATION(b), samplesToNs(at + n, rate) - samplesToNs(at, rate));
    at += n;
  }
}

// Video: frame k of the plan is grid frame n = first_grid_frame + k, at the
// segment start (start - plan.start_ns) + n/F, lasting one period to the
// next grid frame; the code block shows the plan's (from, to, alpha), or its
// blend's weighted codes (coarticulation: the code block does not move, so
// every warp covers it and the multi-way morph blends it by the weights),
// with the shutter the mean over its sub-frame samples; a frame of one
// viseme is that viseme's image exactly. `timeline` gives the dominance
// model of a coarticulated plan's sub-frame blends.
// The code colour of a blend as vismorph renders it: the multi-way morph's
// weight floor applied first (blends of 3 or 4: entries under 2% left out,
// tapered to 4%, docs/morph.md "The weight floor"; before it, the plan's
// weights as they were, and a dropped 1.5% of a distant code moved the
// colour by just over the 1.0 allowed).
double codeOf(const std::vector<WeightedViseme>& blend) {
  std::vector<morph::VisemeWeight> given;
  for (const WeightedViseme& e : blend) given.push_back({e.viseme, e.weight});
  double code = 0.0;
  for (const morph::VisemeWeight& e : morph::floorWeights(given, morph::kDefaultWeightFloor))
    code += e.weight * TestFaceModel::code(e.viseme);
  return code;
}

void expectVideoFollowsPlan(const std::vector<GstBuffer*>& video, size_t first, const FramePlan& plan,
                            GstClockTime start, const FaceModel& model, double shutter = 0.0,
                            const UtteranceTimeline* timeline = nullptr,
                            double coarticulation = kDefaultCoarticulation) {
  ASSERT_GE(video.size(), first + plan.frames.size());
  const GstClockTime origin = start - static_cast<GstClockTime>(plan.start_ns);
  ExposureSettings exposure;
  exposure.shutter = shutter;
  const bool blended = !plan.frames.empty() && !plan.frames[0].blend.empty();
  std::shared_ptr<const Coarticulation> coart;
  if (blended && shutter > 0.0) {
    ASSERT_NE(timeline, nullptr) << "a coarticulated plan with a shutter needs its timeline";
    coart = expectedCoarticulation(*timeline);
  }
  for (size_t k = 0; k < plan.frames.size(); ++k) {
    GstBuffer* b = video[first + k];
    const int64_t n = plan.first_grid_frame + static_cast<int64_t>(k);
    GstClockTime pts = origin + frameTime(n, plan.fps_n, plan.fps_d);
    GstClockTime next = origin + frameTime(n + 1, plan.fps_n, plan.fps_d);
    ASSERT_EQ(GST_BUFFER_PTS(b), pts) << "frame " << k;
    ASSERT_EQ(GST_BUFFER_DURATION(b), next - pts) << "frame " << k;
    const PlannedFrame& f = plan.frames[k];
    double code = 0.0;
    size_t count = 0;
    if (blended) {
      std::vector<std::vector<WeightedViseme>> samples = {f.blend};
      if (coart)
        samples = blendedExposureSamples(plan, *coart, coarticulation, static_cast<int64_t>(k), exposure,
                                         [&](int i, int j) { return model.maxDisplacement(i, j); });
      for (const auto& s : samples) code += codeOf(s) / static_cast<double>(samples.size());
      count = samples.size();
      if (f.blend.size() == 1 && count == 1) {
        ASSERT_TRUE(equalsImage(b, model.image(f.blend[0].viseme))) << "frame " << k << " of one viseme";
      }
    } else {
      const std::vector<PlannedFrame> samples = exposureSamples(plan, static_cast<int64_t>(k), exposure);
      for (const PlannedFrame& s : samples) {
        const double a = s.from_viseme == s.to_viseme ? 0.0 : s.alpha;
        code += ((1 - a) * TestFaceModel::code(s.from_viseme) + a * TestFaceModel::code(s.to_viseme)) /
                static_cast<double>(samples.size());
      }
      count = samples.size();
      if (f.from_viseme == f.to_viseme && count == 1) {
        ASSERT_TRUE(equalsImage(b, model.image(f.from_viseme))) << "hold frame " << k;
      }
    }
    ASSERT_NEAR(pixel(b, 1, 1)[0], code, 1.0) << "frame " << k << ": " << f.from_viseme << "->" << f.to_viseme
                                              << " alpha " << f.alpha << ", blend of " << f.blend.size()
                                              << ", " << count << " samples";
  }
}

const FaceModel& model() { return *testModel(); }

// After a flushing seek into an utterance, upstream sends the utterance's
// event again (its stream-start the utterance's first sample, before the
// segment) and its audio from the seek point: vismorph plans the rest of the
// utterance from there (lib/timeline/timeline_remainder.h), no silence after
// it and no warning (issue 14, 6.5).
TEST(VisMorph, UtteranceEnteredAfterItsStartIsPlannedFromWhereItsAudioStarts) {
  VisMorphHarness h(testModel(), "video/x-raw, format=BGR");
  ASSERT_TRUE(h.play());
  const UtteranceTimeline t = helloWorld();     // 900 ms at 16 kHz
  const GstClockTime seek = 300 * GST_MSECOND;  // inside "l" (260-330 ms)
  const int64_t from = 4800;                    // the sample at 300 ms
  ASSERT_TRUE(h.pushStreamHeader(16000, seek));
  ASSERT_TRUE(h.pushUtteranceEvent(t, 0));
  const std::vector<int16_t> all = tone(t.samples);
  ASSERT_EQ(h.pushAudio(std::vector<int16_t>(all.begin() + from, all.end()), seek), GST_FLOW_OK);
  ASSERT_TRUE(h.pushEos());

  const UtteranceTimeline rest = remainingTimeline(t, from);
  ASSERT_EQ(rest.phones.front().name, "l");
  FramePlan plan = expectedPlan(rest, model(), 30, 1, 0.0);
  std::vector<GstBuffer*> video = h.takeVideo();
  std::vector<GstBuffer*> audio = h.takeAudioUntilEos();
  ASSERT_EQ(video.size(), plan.frames.size());
  expectVideoFollowsPlan(video, 0, plan, seek, model());
  EXPECT_EQ(totalSamples(audio), t.samples - from);
  EXPECT_EQ(plan.output_samples, t.samples - from);
  expectContinuousAudio(audio, seek);
  BusMessages m = h.messages();
  EXPECT_TRUE(m.warnings.empty()) << m.warnings[0];
  unrefAll(video);
  unrefAll(audio);
}

TEST(VisMorph, TimedUtteranceFramesAndAudioFollowThePlan) {
  VisMorphHarness h(testModel(), "video/x-raw, format=BGR");
  ASSERT_TRUE(h.play());
  UtteranceTimeline t = helloWorld();
  GstClockTime start = 0;
  ASSERT_TRUE(h.pushStreamHeader());
  ASSERT_TRUE(h.pushUtteranceEvent(t, start));
  ASSERT_EQ(h.pushAudio(tone(t.samples), start), GST_FLOW_OK);
  ASSERT_TRUE(h.pushEos());

  FramePlan plan = expectedPlan(t, model(), 30, 1, 0.0);
  std::vector<GstBuffer*> video = h.takeVideo();
  std::vector<GstBuffer*> audio = h.takeAudioUntilEos();
  ASSERT_EQ(video.size(), plan.frames.size());
  expectVideoFollowsPlan(video, 0, plan, start, model());
  EXPECT_EQ(totalSamples(audio), plan.output_samples);
  expectContinuousAudio(audio, start);
  // The last frame is the last grid frame before the audio's end and lasts
  // one period, to where the next frame of the stream would be.
  GstBuffer* last = video.back();
  EXPECT_LT(GST_BUFFER_PTS(last), start + plan.outputDurationNs());
  EXPECT_GE(GST_BUFFER_PTS(last) + GST_BUFFER_DURATION(last), start + plan.outputDurationNs());
  EXPECT_EQ(GST_BUFFER_PTS(last) + GST_BUFFER_DURATION(last),
            frameTime(static_cast<int64_t>(video.size()), 30, 1));

  // The video caps are the model's size at the default 30/1.
  GstCaps* caps = gst_pad_get_current_caps(h.video()->sinkpad);
  GstCaps* want = gst_caps_from_string("video/x-raw, format=BGR, width=64, height=48, framerate=30/1");
  EXPECT_TRUE(gst_caps_is_subset(caps, want)) << gst_caps_to_string(caps);
  gst_caps_unref(want);
  gst_caps_unref(caps);

  // Sticky events on both pads: stream-start (derived ids), caps, segment, EOS.
  for (GstHarness* pad : {h.video(), h.audio()}) {
    std::vector<GstEvent*> events = h.takeEvents(pad);
    std::vector<GstEventType> types;
    for (GstEvent* e : events)
      if (GST_EVENT_TYPE(e) != GST_EVENT_EOS || pad == h.video()) types.push_back(GST_EVENT_TYPE(e));
    ASSERT_GE(types.size(), 3u);
    EXPECT_EQ(types[0], GST_EVENT_STREAM_START);
    EXPECT_EQ(types[1], GST_EVENT_CAPS);
    EXPECT_EQ(types[2], GST_EVENT_SEGMENT);
    const gchar* id = nullptr;
    gst_event_parse_stream_start(events[0], &id);
    EXPECT_STREQ(id, pad == h.video() ? "test-voice/video" : "test-voice/audio");
    if (pad == h.video()) {
      EXPECT_EQ(types.back(), GST_EVENT_EOS);
    }
    unrefAll(events);
  }

  // One plan message with the counts.
  BusMessages m = h.messages();
  ASSERT_EQ(m.plans.size(), 1u);
  gint64 frames = 0, out_samples = 0;
  ASSERT_TRUE(gst_structure_get_int64(m.plans[0], "frames", &frames));
  ASSERT_TRUE(gst_structure_get_int64(m.plans[0], "output-samples", &out_samples));
  EXPECT_EQ(frames, static_cast<gint64>(plan.frames.size()));
  EXPECT_EQ(out_samples, plan.output_samples);
  EXPECT_TRUE(m.errors.empty()) << m.errors[0];
  EXPECT_TRUE(m.warnings.empty()) << m.warnings[0];
  unrefAll(video);
  unrefAll(audio);
}

// shutter=0.5: each moving frame is the mean of its sub-frame morphs (the
// code block's value is the mean of theirs), on the same grid; still frames
// stay the viseme's image exactly.
TEST(VisMorph, ShutterFramesAreTheMeanOfTheirExposure) {
  VisMorphHarness h(testModel(), "video/x-raw, format=BGR", true, {{"shutter", "0.5"}, {"coarticulation", "0"}});
  ASSERT_TRUE(h.play());
  UtteranceTimeline t = helloWorld();
  ASSERT_TRUE(h.pushStreamHeader());
  ASSERT_TRUE(h.pushUtteranceEvent(t, 0));
  ASSERT_EQ(h.pushAudio(tone(t.samples), 0), GST_FLOW_OK);
  ASSERT_TRUE(h.pushEos());
  FramePlan plan = expectedPlan(t, model(), 30, 1, 0.0, 0.0, AlphaSchedule::kMonotoneCubic, 0, 0.0);
  std::vector<GstBuffer*> video = h.takeVideo();
  std::vector<GstBuffer*> audio = h.takeAudioUntilEos();
  ASSERT_EQ(video.size(), plan.frames.size());
  expectVideoFollowsPlan(video, 0, plan, 0, model(), 0.5);
  ExposureSettings exposure;
  exposure.shutter = 0.5;
  size_t blurred = 0;
  for (size_t k = 0; k < plan.frames.size(); ++k)
    blurred += exposureSamples(plan, static_cast<int64_t>(k), exposure).size() > 1 ? 1 : 0;
  EXPECT_EQ(blurred, 5u) << "hello world with the test model has 5 frames that need sub-frame morphs";
  EXPECT_EQ(totalSamples(audio), t.samples);  // speech at its own pace
  unrefAll(video);
  unrefAll(audio);
}

// Phones with closures (m, b, p) and lip tucks (f, v) between short vowels
// and consonants that coarticulate.
UtteranceTimeline closuresAndTucks(uint64_t id = 1) {
  return makeTimeline(id, {{"pau", 150}, {"f", 70}, {"ay", 120}, {"v", 60}, {"b", 60}, {"ih", 70}, {"g", 60},
                           {"m", 60}, {"aa", 120}, {"p", 70}, {"s", 80}, {"t", 40}, {"uw", 130}, {"pau", 150}});
}

// Pushes one utterance through a harness and returns its video frames.
std::vector<GstBuffer*> runOne(VisMorphHarness& h, const UtteranceTimeline& t) {
  EXPECT_TRUE(h.play());
  EXPECT_TRUE(h.pushStreamHeader());
  EXPECT_TRUE(h.pushUtteranceEvent(t, 0));
  EXPECT_EQ(h.pushAudio(tone(t.samples), 0), GST_FLOW_OK);
  EXPECT_TRUE(h.pushEos());
  std::vector<GstBuffer*> audio = h.takeAudioUntilEos();
  unrefAll(audio);
  return h.takeVideo();
}

// coarticulation=0 is today's pairwise plan exactly: every frame is the 2-way
// morph of the plan's (from, to, alpha), byte for byte, and no frame has a blend.
TEST(VisMorph, CoarticulationZeroIsThePairwisePlanByteForByte) {
  for (const UtteranceTimeline& t : {helloWorld(), closuresAndTucks()}) {
    VisMorphHarness h(testModel(), "video/x-raw, format=BGR", true, {{"coarticulation", "0"}});
    std::vector<GstBuffer*> video = runOne(h, t);
    FramePlan plan = expectedPlan(t, model(), 30, 1, 0.0, 0.0, AlphaSchedule::kMonotoneCubic, 0, 0.0);
    ASSERT_EQ(video.size(), plan.frames.size());
    Morpher morpher(testModel());
    cv::Mat want;
    for (size_t k = 0; k < plan.frames.size(); ++k) {
      const PlannedFrame& f = plan.frames[k];
      ASSERT_TRUE(f.blend.empty());
      morpher.render(f.from_viseme, f.to_viseme, f.from_viseme == f.to_viseme ? 0.0 : f.alpha, want);
      ASSERT_TRUE(equalsImage(video[k], want)) << "frame " << k;
    }
    expectVideoFollowsPlan(video, 0, plan, 0, model());
    EXPECT_TRUE(h.messages().warnings.empty());
    unrefAll(video);
  }
}

// Coarticulation 1 (and the default, 0.5): every frame is its plan blend rendered by the
// blend renderer (one viseme: its image; two: the 2-way morph; three or four:
// the multi-way morph), byte for byte; every closure and tuck is a frame of
// the closed-lip or tucked viseme alone.
TEST(VisMorph, CoarticulatedFramesAreTheirBlendsAndShowEveryClosure) {
  for (const double amount : {1.0, kDefaultCoarticulation}) {
    const UtteranceTimeline t = closuresAndTucks();
    VisMorphHarness h(testModel(), "video/x-raw, format=BGR", true,
                      {{"coarticulation", amount == 1.0 ? "1" : "0.5"}});
    std::vector<GstBuffer*> video = runOne(h, t);
    FramePlan plan = expectedPlan(t, model(), 30, 1, 0.0, 0.0, AlphaSchedule::kMonotoneCubic, 0, amount);
    ASSERT_EQ(video.size(), plan.frames.size());
    expectVideoFollowsPlan(video, 0, plan, 0, model());
    Morpher pair(testModel());
    morph::BlendRenderer blender(testModel(), &pair);
    cv::Mat want;
    size_t sizes[5] = {0, 0, 0, 0, 0};
    for (size_t k = 0; k < plan.frames.size(); ++k) {
      std::vector<morph::VisemeWeight> blend;
      for (const WeightedViseme& e : plan.frames[k].blend) blend.push_back({e.viseme, e.weight});
      blender.render(blend, want);
      ASSERT_TRUE(equalsImage(video[k], want)) << "frame " << k << ", blend of " << blend.size();
      ++sizes[blend.size()];
    }
    // The dominance tails overlap: nearly every frame blends four visemes;
    // closures and tucks are one.
    EXPECT_GT(sizes[4], plan.frames.size() / 2) << "the multi-way morph rendered most frames";
    EXPECT_GE(sizes[1], 5u);
    const std::shared_ptr<const Coarticulation> c = expectedCoarticulation(t);
    int reached = 0;
    for (const CoarticulationTarget& target : c->targets()) {
      if (!target.params.must_reach) continue;
      // The frame nearest the centre shows the viseme alone: its image exactly.
      const size_t k = static_cast<size_t>((target.centre_ns * 30 + 500000000) / 1000000000);
      ASSERT_LT(k, video.size());
      ASSERT_TRUE(equalsImage(video[k], model().image(target.viseme)))
          << radioMap().visemes()[target.viseme] << " at " << target.centre_ns << " ns, frame " << k;
      ++reached;
    }
    EXPECT_EQ(reached, 5);  // f, v, b, m, p
    EXPECT_TRUE(h.messages().warnings.empty());
    unrefAll(video);
  }
}

TEST(VisMorph, CoarticulationPropertyDefaultsToHalfAndExplainsItself) {
  BareVisMorph v(testModel());
  GParamSpec* spec = g_object_class_find_property(G_OBJECT_GET_CLASS(v.element), "coarticulation");
  ASSERT_NE(spec, nullptr);
  EXPECT_EQ(G_PARAM_SPEC_DOUBLE(spec)->default_value, kDefaultCoarticulation);
  EXPECT_EQ(G_PARAM_SPEC_DOUBLE(spec)->minimum, 0.0);
  EXPECT_EQ(G_PARAM_SPEC_DOUBLE(spec)->maximum, 1.0);
  const std::string blurb = g_param_spec_get_blurb(spec);
  EXPECT_NE(blurb.find("0 is the paper's pairwise plan exactly"), std::string::npos) << blurb;
  EXPECT_NE(blurb.find("0.5, the default"), std::string::npos) << blurb;
}

// The shutter on the coarticulated path: each moving frame is the mean of its
// sub-frame blends, no two more than 1 px apart; closures and tucks stay sharp.
TEST(VisMorph, ShutterOnCoarticulatedFramesIsTheMeanOfTheirSubFrameBlends) {
  const UtteranceTimeline t = closuresAndTucks();
  VisMorphHarness h(testModel(), "video/x-raw, format=BGR", true, {{"shutter", "0.5"}});
  std::vector<GstBuffer*> video = runOne(h, t);
  FramePlan plan = expectedPlan(t, model(), 30, 1, 0.0);
  ASSERT_EQ(video.size(), plan.frames.size());
  expectVideoFollowsPlan(video, 0, plan, 0, model(), 0.5, &t);
  ExposureSettings exposure;
  exposure.shutter = 0.5;
  const std::shared_ptr<const Coarticulation> c = expectedCoarticulation(t);
  size_t blurred = 0;
  for (size_t k = 0; k < plan.frames.size(); ++k)
    blurred += blendedExposureSamples(plan, *c, kDefaultCoarticulation, static_cast<int64_t>(k), exposure,
                                      [&](int i, int j) { return model().maxDisplacement(i, j); })
                           .size() > 1
                   ? 1
                   : 0;
  EXPECT_GT(blurred, 3u);
  unrefAll(video);
}

TEST(VisMorph, OversampledTransitionsLengthenTheAudio) {
  VisMorphHarness h(testModel(), "video/x-raw, format=BGR", true, {{"max-displacement", "0.4"}});
  ASSERT_TRUE(h.play());
  UtteranceTimeline t = helloWorld();
  FramePlan plan = expectedPlan(t, model(), 30, 1, 0.4);
  ASSERT_GT(plan.output_samples, t.samples) << "the test needs a plan that oversamples";
  ASSERT_TRUE(h.pushStreamHeader());
  ASSERT_TRUE(h.pushUtteranceEvent(t, 0));
  ASSERT_EQ(h.pushAudio(tone(t.samples), 0), GST_FLOW_OK);
  ASSERT_TRUE(h.pushEos());
  std::vector<GstBuffer*> video = h.takeVideo();
  std::vector<GstBuffer*> audio = h.takeAudioUntilEos();
  ASSERT_EQ(video.size(), plan.frames.size());
  expectVideoFollowsPlan(video, 0, plan, 0, model());
  EXPECT_EQ(totalSamples(audio), plan.output_samples);
  expectContinuousAudio(audio, 0);
  unrefAll(video);
  unrefAll(audio);
}

TEST(VisMorph, MaxStretchCapsTheLengthening) {
  VisMorphHarness h(testModel(), "video/x-raw, format=BGR", true,
                    {{"max-displacement", "0.4"}, {"max-stretch", "1.2"}});
  ASSERT_TRUE(h.play());
  UtteranceTimeline t = helloWorld();
  FramePlan capped = expectedPlan(t, model(), 30, 1, 0.4, 1.2);
  FramePlan free = expectedPlan(t, model(), 30, 1, 0.4);
  ASSERT_LT(capped.output_samples, free.output_samples) << "the test needs a cap that bites";
  ASSERT_TRUE(h.pushStreamHeader());
  ASSERT_TRUE(h.pushUtteranceEvent(t, 0));
  ASSERT_EQ(h.pushAudio(tone(t.samples), 0), GST_FLOW_OK);
  ASSERT_TRUE(h.pushEos());
  std::vector<GstBuffer*> video = h.takeVideo();
  std::vector<GstBuffer*> audio = h.takeAudioUntilEos();
  ASSERT_EQ(video.size(), capped.frames.size());
  expectVideoFollowsPlan(video, 0, capped, 0, model());
  EXPECT_EQ(totalSamples(audio), capped.output_samples);
  unrefAll(video);
  unrefAll(audio);
}

TEST(VisMorph, NextUtteranceStartsWhereTheStretchedOutputEnded) {
  VisMorphHarness h(testModel(), "video/x-raw, format=BGR", true, {{"max-displacement", "0.4"}});
  ASSERT_TRUE(h.play());
  UtteranceTimeline a = helloWorld(1), b = helloWorld(2);
  FramePlan pa = expectedPlan(a, model(), 30, 1, 0.4);
  // b lands where a's stretched output ends, on the same frame grid.
  FramePlan pb =
      expectedPlan(b, model(), 30, 1, 0.4, 0.0, AlphaSchedule::kMonotoneCubic, pa.outputDurationNs());
  ASSERT_EQ(pb.first_grid_frame, static_cast<int64_t>(pa.frames.size()));
  ASSERT_TRUE(h.pushStreamHeader());
  ASSERT_TRUE(h.pushUtteranceEvent(a, 0));
  ASSERT_EQ(h.pushAudio(tone(a.samples), 0), GST_FLOW_OK);
  GstClockTime b_in = samplesToNs(a.samples, kRate);  // input: b follows a
  ASSERT_TRUE(h.pushUtteranceEvent(b, b_in));
  ASSERT_EQ(h.pushAudio(tone(b.samples), b_in), GST_FLOW_OK);
  ASSERT_TRUE(h.pushEos());
  std::vector<GstBuffer*> video = h.takeVideo();
  std::vector<GstBuffer*> audio = h.takeAudioUntilEos();
  ASSERT_EQ(video.size(), pa.frames.size() + pb.frames.size());
  GstClockTime b_out = static_cast<GstClockTime>(pa.outputDurationNs());
  ASSERT_GT(b_out, b_in);
  expectVideoFollowsPlan(video, 0, pa, 0, model());
  expectVideoFollowsPlan(video, pa.frames.size(), pb, b_out, model());
  // One frame grid across both: frame i at i/30 s, one period long.
  for (size_t i = 0; i < video.size(); ++i) {
    ASSERT_EQ(GST_BUFFER_PTS(video[i]), frameTime(static_cast<int64_t>(i), 30, 1)) << "frame " << i;
    ASSERT_EQ(GST_BUFFER_DURATION(video[i]),
              frameTime(static_cast<int64_t>(i + 1), 30, 1) - GST_BUFFER_PTS(video[i]));
  }
  EXPECT_EQ(totalSamples(audio), pa.output_samples + pb.output_samples);
  // Audio of b starts right after a's stretched audio.
  int64_t at = 0;
  for (GstBuffer* buf : audio) {
    if (at == pa.output_samples) {
      EXPECT_EQ(GST_BUFFER_PTS(buf), b_out);
    }
    at += static_cast<int64_t>(gst_buffer_get_size(buf) / 2);
  }
  unrefAll(video);
  unrefAll(audio);
}

TEST(VisMorph, NegotiatesTheFrameRateAndFormatDownstreamAsksFor) {
  VisMorphHarness h(testModel(), "video/x-raw, format=I420, framerate=25/1");
  ASSERT_TRUE(h.play());
  UtteranceTimeline t = helloWorld();
  ASSERT_TRUE(h.pushStreamHeader());
  ASSERT_TRUE(h.pushUtteranceEvent(t, 0));
  ASSERT_EQ(h.pushAudio(tone(t.samples), 0), GST_FLOW_OK);
  ASSERT_TRUE(h.pushEos());
  FramePlan plan = expectedPlan(t, model(), 25, 1, 0.0);
  std::vector<GstBuffer*> video = h.takeVideo();
  ASSERT_EQ(video.size(), plan.frames.size());
  GstVideoInfo info;
  gst_video_info_set_format(&info, GST_VIDEO_FORMAT_I420, 64, 48);
  for (size_t k = 0; k < video.size(); ++k) {
    EXPECT_EQ(GST_BUFFER_PTS(video[k]), frameTime(static_cast<int64_t>(k), 25, 1));
    EXPECT_EQ(gst_buffer_get_size(video[k]), GST_VIDEO_INFO_SIZE(&info));
  }
  GstCaps* caps = gst_pad_get_current_caps(h.video()->sinkpad);
  GstCaps* want = gst_caps_from_string("video/x-raw, format=I420, width=64, height=48, framerate=25/1");
  EXPECT_TRUE(gst_caps_is_subset(caps, want)) << gst_caps_to_string(caps);
  gst_caps_unref(want);
  gst_caps_unref(caps);
  std::vector<GstBuffer*> audio = h.takeAudioUntilEos();
  unrefAll(video);
  unrefAll(audio);
}

TEST(VisMorph, CapsThatCannotBeMetFailWithWhatVismorphOffers) {
  VisMorphHarness h(testModel(), "video/x-raw, format=GRAY8");
  ASSERT_TRUE(h.play());
  h.pushStreamHeader();  // the caps event fails inside; a sticky push still says TRUE
  EXPECT_EQ(h.pushAudio(tone(1600), 0), GST_FLOW_NOT_NEGOTIATED);
  BusMessages m = h.messages();
  ASSERT_FALSE(m.errors.empty());
  EXPECT_TRUE(contains(m.errors,
                       "vismorph offers video/x-raw at the face model's size 64x48 in the formats I420, "
                       "YV12, NV12, Y42B, Y444, BGR, RGB"))
      << m.errors[0];
  EXPECT_TRUE(contains(m.error_debug, "downstream accepts video/x-raw, format=(string)GRAY8"))
      << m.error_debug[0];
}

TEST(VisMorph, AudioWithoutTimelineShowsTheSilenceVisemeAndWarnsOnce) {
  VisMorphHarness h(testModel(), "video/x-raw, format=BGR");
  ASSERT_TRUE(h.play());
  ASSERT_TRUE(h.pushStreamHeader());
  std::vector<int16_t> audio_in = tone(8000);  // 0.5 s in 10 buffers
  ASSERT_EQ(h.pushAudio(audio_in, 0), GST_FLOW_OK);
  ASSERT_TRUE(h.pushEos());
  std::vector<GstBuffer*> video = h.takeVideo();
  std::vector<GstBuffer*> audio = h.takeAudioUntilEos();
  ASSERT_EQ(static_cast<int64_t>(video.size()), framesStartingBefore(500000000, 30, 1));  // 15
  int silence = model().visemeIndex("#");
  for (size_t k = 0; k < video.size(); ++k) {
    EXPECT_EQ(GST_BUFFER_PTS(video[k]), frameTime(static_cast<int64_t>(k), 30, 1));
    EXPECT_TRUE(equalsImage(video[k], model().image(silence))) << "frame " << k;
  }
  GstBuffer* last = video.back();
  EXPECT_EQ(GST_BUFFER_PTS(last) + GST_BUFFER_DURATION(last), 500000000u);
  EXPECT_EQ(totalSamples(audio), 8000);
  expectContinuousAudio(audio, 0);
  BusMessages m = h.messages();
  EXPECT_EQ(countContaining(m.warnings, "no miketalk/utterance timeline"), 1);
  EXPECT_EQ(m.warnings.size(), 1u);
  unrefAll(video);
  unrefAll(audio);
}

TEST(VisMorph, MalformedTimelineEventIsIgnoredWithAWarningAndAudioFlows) {
  VisMorphHarness h(testModel(), "video/x-raw, format=BGR");
  ASSERT_TRUE(h.play());
  ASSERT_TRUE(h.pushStreamHeader());
  GstStructure* s = gst_structure_new(kUtteranceEventName, "id", G_TYPE_STRING, "not a number", "phones",
                                      G_TYPE_STRING, "garbage", nullptr);
  EXPECT_TRUE(gst_harness_push_event(h.video(), gst_event_new_custom(GST_EVENT_CUSTOM_DOWNSTREAM_STICKY, s)));
  ASSERT_EQ(h.pushAudio(tone(4800), 0), GST_FLOW_OK);
  ASSERT_TRUE(h.pushEos());
  std::vector<GstBuffer*> video = h.takeVideo();
  std::vector<GstBuffer*> audio = h.takeAudioUntilEos();
  EXPECT_EQ(totalSamples(audio), 4800);
  EXPECT_EQ(static_cast<int64_t>(video.size()), framesStartingBefore(300000000, 30, 1));
  BusMessages m = h.messages();
  EXPECT_TRUE(contains(m.warnings, "vismorph ignored a malformed miketalk/utterance event"));
  EXPECT_TRUE(m.errors.empty());
  unrefAll(video);
  unrefAll(audio);
}

// An event's counts are outside input (docs/vismorph.md, "Limits"): a claim
// beyond what its audio can carry is refused with a warning before anything
// is allocated or planned for it, and the audio that does come flows as
// untimed audio. One second of audio follows each claim.
void expectClaimRefused(const UtteranceTimeline& t, const std::string& warning) {
  VisMorphHarness h(testModel(), "video/x-raw, format=BGR");
  ASSERT_TRUE(h.play());
  ASSERT_TRUE(h.pushStreamHeader());
  ASSERT_TRUE(h.pushUtteranceEvent(t, 0));
  ASSERT_EQ(h.pushAudio(tone(kRate), 0), GST_FLOW_OK);
  ASSERT_TRUE(h.pushEos());
  std::vector<GstBuffer*> video = h.takeVideo();
  std::vector<GstBuffer*> audio = h.takeAudioUntilEos();
  EXPECT_EQ(totalSamples(audio), kRate);
  expectContinuousAudio(audio, 0);
  EXPECT_EQ(video.size(), 30u);  // one second of the silence viseme at 30/1
  BusMessages m = h.messages();
  EXPECT_TRUE(contains(m.warnings, warning)) << (m.warnings.empty() ? "(no warning)" : m.warnings[0]);
  EXPECT_TRUE(m.errors.empty()) << m.errors[0];
  unrefAll(video);
  unrefAll(audio);
}

TEST(VisMorph, AnEventClaiming3e9SamplesIsRefusedWithoutAllocating) {
  UtteranceTimeline t = makeTimeline(7, {{"pau", 187500000}});  // 3e9 samples at 16 kHz
  ASSERT_EQ(t.samples, 3000000000);
  expectClaimRefused(t,
                     "utterance 7: it claims 3000000000 samples at 16000 Hz, more than the 600 s (9600000 "
                     "samples) an utterance may last");
}

TEST(VisMorph, AnEventClaiming3e8SamplesIsRefusedWithoutAllocating) {
  UtteranceTimeline t = makeTimeline(8, {{"pau", 18750000}});  // 3e8 samples at 16 kHz
  ASSERT_EQ(t.samples, 300000000);
  expectClaimRefused(t, "utterance 8: it claims 300000000 samples at 16000 Hz");
}

TEST(VisMorph, HundredThousandPhonesOverOneSecondAreRefused) {
  UtteranceTimeline t;
  t.id = 9;
  t.voice = "kal_diphone";
  t.phone_set = "radio";
  t.sample_rate = kRate;
  t.samples = kRate;
  for (int64_t i = 0; i < 100000; ++i)
    t.phones.push_back({i % 2 == 0 ? "p" : "aa", i * 10000, (i + 1) * 10000});
  ASSERT_EQ(t.phones.back().end_ns, t.duration_ns());
  expectClaimRefused(t, "utterance 9: it has 100000 phones over 16000 samples at 16000 Hz, more than the 66");
}

TEST(VisMorph, UtteranceWithPhonesTheMapLacksIsIgnoredWithAWarning) {
  VisMorphHarness h(testModel(), "video/x-raw, format=BGR");
  ASSERT_TRUE(h.play());
  ASSERT_TRUE(h.pushStreamHeader());
  UtteranceTimeline t = makeTimeline(5, {{"pau", 100}, {"zzz", 100}, {"pau", 100}});
  ASSERT_TRUE(h.pushUtteranceEvent(t, 0));
  ASSERT_EQ(h.pushAudio(tone(t.samples), 0), GST_FLOW_OK);
  ASSERT_TRUE(h.pushEos());
  std::vector<GstBuffer*> video = h.takeVideo();
  std::vector<GstBuffer*> audio = h.takeAudioUntilEos();
  EXPECT_EQ(totalSamples(audio), t.samples);
  EXPECT_EQ(static_cast<int64_t>(video.size()), framesStartingBefore(300000000, 30, 1));
  BusMessages m = h.messages();
  EXPECT_TRUE(contains(m.warnings, "vismorph ignored the miketalk/utterance event of utterance 5"));
  unrefAll(video);
  unrefAll(audio);
}

TEST(VisMorph, UtteranceCutShortIsFilledWithSilenceAtEos) {
  VisMorphHarness h(testModel(), "video/x-raw, format=BGR");
  ASSERT_TRUE(h.play());
  UtteranceTimeline t = helloWorld();
  ASSERT_TRUE(h.pushStreamHeader());
  ASSERT_TRUE(h.pushUtteranceEvent(t, 0));
  ASSERT_EQ(h.pushAudio(tone(t.samples / 2), 0), GST_FLOW_OK);
  EXPECT_TRUE(h.takeVideoNow().empty());  // nothing is planned to show before the utterance is complete
  ASSERT_TRUE(h.pushEos());
  FramePlan plan = expectedPlan(t, model(), 30, 1, 0.0);
  std::vector<GstBuffer*> video = h.takeVideo();
  std::vector<GstBuffer*> audio = h.takeAudioUntilEos();
  EXPECT_EQ(video.size(), plan.frames.size());
  EXPECT_EQ(totalSamples(audio), plan.output_samples);
  BusMessages m = h.messages();
  EXPECT_TRUE(contains(m.warnings, "ended (end of stream) after 7600 of its 15200 samples"));
  unrefAll(video);
  unrefAll(audio);
}

TEST(VisMorph, FlushingResetsBothPadsAndTheTimeline) {
  VisMorphHarness h(testModel(), "video/x-raw, format=BGR");
  ASSERT_TRUE(h.play());
  UtteranceTimeline t = helloWorld();
  ASSERT_TRUE(h.pushStreamHeader());
  ASSERT_TRUE(h.pushUtteranceEvent(t, 0));
  ASSERT_EQ(h.pushAudio(tone(t.samples / 2), 0), GST_FLOW_OK);
  ASSERT_TRUE(gst_harness_push_event(h.video(), gst_event_new_flush_start()));
  ASSERT_TRUE(gst_harness_push_event(h.video(), gst_event_new_flush_stop(TRUE)));
  // After the seek: a segment from 2 s and the whole utterance again.
  GstSegment segment;
  gst_segment_init(&segment, GST_FORMAT_TIME);
  segment.start = segment.time = segment.position = 2 * GST_SECOND;
  ASSERT_TRUE(gst_harness_push_event(h.video(), gst_event_new_segment(&segment)));
  ASSERT_TRUE(h.pushUtteranceEvent(t, 2 * GST_SECOND));
  ASSERT_EQ(h.pushAudio(tone(t.samples), 2 * GST_SECOND), GST_FLOW_OK);
  ASSERT_TRUE(h.pushEos());

  FramePlan plan = expectedPlan(t, model(), 30, 1, 0.0);
  std::vector<GstBuffer*> video = h.takeVideo();
  std::vector<GstBuffer*> audio = h.takeAudioUntilEos();
  ASSERT_EQ(video.size(), plan.frames.size());
  expectVideoFollowsPlan(video, 0, plan, 2 * GST_SECOND, model());
  EXPECT_EQ(totalSamples(audio), plan.output_samples);
  expectContinuousAudio(audio, 2 * GST_SECOND);
  for (GstHarness* pad : {h.video(), h.audio()}) {
    std::vector<GstEvent*> events = h.takeEvents(pad);
    int starts = 0, stops = 0, segments_after = 0;
    for (GstEvent* e : events) {
      if (GST_EVENT_TYPE(e) == GST_EVENT_FLUSH_START) ++starts;
      if (GST_EVENT_TYPE(e) == GST_EVENT_FLUSH_STOP) ++stops;
      if (GST_EVENT_TYPE(e) == GST_EVENT_SEGMENT && stops == 1) {
        const GstSegment* seg = nullptr;
        gst_event_parse_segment(e, &seg);
        EXPECT_EQ(seg->start, 2 * GST_SECOND);
        ++segments_after;
      }
    }
    EXPECT_EQ(starts, 1);
    EXPECT_EQ(stops, 1);
    EXPECT_EQ(segments_after, 1);
    unrefAll(events);
  }
  unrefAll(video);
  unrefAll(audio);
}

// The element's clock is the harness's test clock: time passes only when the
// test says so.
void advanceClock(VisMorphHarness& h, GstClockTime by) {
  GstClock* clock = gst_element_get_clock(h.video()->element);
  ASSERT_TRUE(clock != nullptr && GST_IS_TEST_CLOCK(clock));
  gst_test_clock_advance_time(GST_TEST_CLOCK(clock), static_cast<GstClockTimeDiff>(by));
  gst_object_unref(clock);
}

TEST(VisMorph, LatencyIsUpstreamsPlusItsSetting) {
  VisMorphHarness h(testModel(), "video/x-raw, format=BGR");
  gst_harness_set_upstream_latency(h.video(), 10 * GST_MSECOND);
  ASSERT_TRUE(h.play());
  EXPECT_EQ(gst_harness_query_latency(h.video()), 10 * GST_MSECOND + 30 * GST_MSECOND);
  EXPECT_EQ(gst_harness_query_latency(h.audio()), 10 * GST_MSECOND + 30 * GST_MSECOND);
  // An utterance whose audio comes at once (festivalsrc's way) holds nothing back.
  UtteranceTimeline t = helloWorld();
  ASSERT_TRUE(h.pushStreamHeader());
  ASSERT_TRUE(h.pushUtteranceEvent(t, 0));
  ASSERT_EQ(h.pushAudio(tone(t.samples), 0), GST_FLOW_OK);
  EXPECT_EQ(gst_harness_query_latency(h.video()), 10 * GST_MSECOND + 30 * GST_MSECOND);
  EXPECT_EQ(h.messages().latency, 0);
  g_object_set(h.video()->element, "latency", 120u, nullptr);
  EXPECT_EQ(gst_harness_query_latency(h.video()), 10 * GST_MSECOND + 120 * GST_MSECOND);
  EXPECT_EQ(h.messages().latency, 1);
  ASSERT_TRUE(h.pushEos());
  std::vector<GstBuffer*> video = h.takeVideo();
  unrefAll(video);
}

TEST(VisMorph, LatencyGrowsToTheLongestAnUtteranceWasHeldBack) {
  VisMorphHarness h(testModel(), "video/x-raw, format=BGR");
  gst_harness_set_upstream_latency(h.video(), 10 * GST_MSECOND);
  ASSERT_TRUE(h.play());
  // Audio at the pace of the clock: the utterance is held until its last sample.
  UtteranceTimeline t = helloWorld();
  std::vector<int16_t> audio = tone(t.samples);
  std::vector<int16_t> head(audio.begin(), audio.begin() + 800), rest(audio.begin() + 800, audio.end());
  ASSERT_TRUE(h.pushStreamHeader());
  ASSERT_TRUE(h.pushUtteranceEvent(t, 0));
  ASSERT_EQ(h.pushAudio(head, 0), GST_FLOW_OK);
  advanceClock(h, 900 * GST_MSECOND);
  ASSERT_EQ(h.pushAudio(rest, samplesToNs(800, kRate)), GST_FLOW_OK);
  EXPECT_EQ(gst_harness_query_latency(h.video()), 10 * GST_MSECOND + 900 * GST_MSECOND);
  EXPECT_EQ(gst_harness_query_latency(h.audio()), 10 * GST_MSECOND + 900 * GST_MSECOND);
  EXPECT_EQ(h.messages().latency, 1);
  ASSERT_TRUE(h.pushEos());
  std::vector<GstBuffer*> video = h.takeVideo();
  unrefAll(video);
}

// A live festivalsrc's silence: one `pau` timeline per block.
GstFlowReturn pushLiveSilence(VisMorphHarness& h, GstClockTime at, int64_t blocks, int64_t block_samples) {
  for (int64_t i = 0; i < blocks; ++i) {
    UtteranceTimeline s = makeTimeline(100 + static_cast<uint64_t>(i), {{"pau", 20}});
    s.samples = block_samples;
    s.phones[0].end_ns = s.duration_ns();
    GstClockTime pts = at + samplesToNs(i * block_samples, kRate);
    if (!h.pushUtteranceEvent(s, pts)) return GST_FLOW_ERROR;
    GstFlowReturn r = h.pushAudio(std::vector<int16_t>(static_cast<size_t>(block_samples)), pts);
    if (r != GST_FLOW_OK) return r;
  }
  return GST_FLOW_OK;
}

TEST(VisMorph, LiveSilenceTakesBackWhatStretchingAdded) {
  VisMorphHarness h(testModel(), "video/x-raw, format=BGR", true, {{"max-displacement", "0.4"}});
  ASSERT_TRUE(h.play());  // the harness upstream answers the LATENCY query as live
  UtteranceTimeline t = helloWorld();
  FramePlan plan = expectedPlan(t, model(), 30, 1, 0.4);
  const int64_t added = plan.output_samples - t.samples;
  const int64_t block = kRate / 50;
  const int64_t blocks = added / block + 10;  // more silence than the stretch added
  ASSERT_GT(added, 0) << "the test needs a plan that oversamples";
  ASSERT_TRUE(h.pushStreamHeader());
  ASSERT_TRUE(h.pushUtteranceEvent(t, 0));
  ASSERT_EQ(h.pushAudio(tone(t.samples), 0), GST_FLOW_OK);
  const GstClockTime silence_in = samplesToNs(t.samples, kRate);
  ASSERT_EQ(pushLiveSilence(h, silence_in, blocks, block), GST_FLOW_OK);
  const int64_t in_samples = t.samples + blocks * block;
  // The next utterance lands where its input is: the stretch was all taken back.
  UtteranceTimeline next = helloWorld(2);
  const GstClockTime next_in = samplesToNs(in_samples, kRate);
  ASSERT_TRUE(h.pushUtteranceEvent(next, next_in));
  ASSERT_EQ(h.pushAudio(tone(next.samples), next_in), GST_FLOW_OK);
  ASSERT_TRUE(h.pushEos());
  std::vector<GstBuffer*> video = h.takeVideo();
  std::vector<GstBuffer*> audio = h.takeAudioUntilEos();

  // Out: the stretched utterance, the silence less what the stretch added
  // (to the sample: the lead is dropped rounded down), the next utterance.
  const int64_t dropped = static_cast<int64_t>(gst_util_uint64_scale_int(
      static_cast<guint64>(samplesToNs(plan.output_samples, kRate) - samplesToNs(t.samples, kRate)), kRate,
      GST_SECOND));
  EXPECT_GE(dropped, added - 1);
  EXPECT_LE(dropped, added);
  const int64_t kept = blocks * block - dropped;
  const int64_t next_out = samplesToNs(plan.output_samples + kept, kRate);
  FramePlan next_plan = expectedPlan(next, model(), 30, 1, 0.4, 0.0, AlphaSchedule::kMonotoneCubic, next_out);
  EXPECT_EQ(totalSamples(audio), plan.output_samples + kept + next_plan.output_samples);
  expectContinuousAudio(audio, 0);
  // The next utterance's audio starts on its input time, within a sample.
  int64_t at = 0;
  bool found = false;
  for (GstBuffer* buf : audio) {
    if (at == plan.output_samples + kept) {
      found = true;
      EXPECT_LE(next_in - GST_BUFFER_PTS(buf), samplesToNs(1, kRate) + 1);
    }
    at += static_cast<int64_t>(gst_buffer_get_size(buf) / 2);
  }
  EXPECT_TRUE(found) << "no audio buffer starts where the next utterance does";
  // Frames: the first utterance's plan, '#' frames over the kept silence,
  // the next utterance's plan from its input time.
  expectVideoFollowsPlan(video, 0, plan, 0, model());
  ASSERT_GE(video.size(), plan.frames.size() + next_plan.frames.size());
  const size_t next_first = video.size() - next_plan.frames.size();
  expectVideoFollowsPlan(video, next_first, next_plan, static_cast<GstClockTime>(next_out), model());
  EXPECT_GE(GST_BUFFER_PTS(video[next_first]), static_cast<GstClockTime>(next_out));
  // One frame grid through the utterance, the silence and the next: frame i at i/30 s.
  for (size_t i = 0; i < video.size(); ++i) {
    ASSERT_EQ(GST_BUFFER_PTS(video[i]), frameTime(static_cast<int64_t>(i), 30, 1)) << "frame " << i;
    ASSERT_EQ(GST_BUFFER_DURATION(video[i]),
              frameTime(static_cast<int64_t>(i + 1), 30, 1) - GST_BUFFER_PTS(video[i]));
  }
  unrefAll(video);
  unrefAll(audio);
}

TEST(VisMorph, AudioWithoutATimelineIsNeverDroppedToTakeBackTheStretch) {
  VisMorphHarness h(testModel(), "video/x-raw, format=BGR", true, {{"max-displacement", "0.4"}});
  ASSERT_TRUE(h.play());
  UtteranceTimeline t = helloWorld();
  FramePlan plan = expectedPlan(t, model(), 30, 1, 0.4);
  ASSERT_TRUE(h.pushStreamHeader());
  ASSERT_TRUE(h.pushUtteranceEvent(t, 0));
  ASSERT_EQ(h.pushAudio(tone(t.samples), 0), GST_FLOW_OK);
  ASSERT_EQ(h.pushAudio(tone(16000), samplesToNs(t.samples, kRate)), GST_FLOW_OK);  // no timeline
  ASSERT_TRUE(h.pushEos());
  std::vector<GstBuffer*> video = h.takeVideo();
  std::vector<GstBuffer*> audio = h.takeAudioUntilEos();
  EXPECT_EQ(totalSamples(audio), plan.output_samples + 16000);
  expectContinuousAudio(audio, 0);
  unrefAll(video);
  unrefAll(audio);
}

// The video sink's QoS: 100 ms late at running time 200 ms, so frames up to
// 300 ms would be too late.
bool sinkReportsLate(VisMorphHarness& h) {
  return gst_harness_push_upstream_event(
      h.video(), gst_event_new_qos(GST_QOS_TYPE_UNDERFLOW, 1.5, 100 * GST_MSECOND, 200 * GST_MSECOND));
}

TEST(VisMorph, FramesQosSaysWouldBeLateAreDroppedWithAQosMessageAndTheAudioKept) {
  VisMorphHarness h(testModel(), "video/x-raw, format=BGR");
  ASSERT_TRUE(h.play());
  UtteranceTimeline t = helloWorld();
  FramePlan plan = expectedPlan(t, model(), 30, 1, 0.0);
  ASSERT_GT(plan.frames.size(), 20u);
  ASSERT_TRUE(h.pushStreamHeader());
  ASSERT_TRUE(sinkReportsLate(h));
  ASSERT_TRUE(h.pushUtteranceEvent(t, 0));
  ASSERT_EQ(h.pushAudio(tone(t.samples), 0), GST_FLOW_OK);
  ASSERT_TRUE(h.pushEos());
  std::vector<GstBuffer*> video = h.takeVideo();
  std::vector<GstBuffer*> audio = h.takeAudioUntilEos();
  const size_t dropped = 10;  // frames 0..9 start at or before 300 ms (frame 9 exactly at it)
  ASSERT_EQ(video.size(), plan.frames.size() - dropped);
  EXPECT_EQ(GST_BUFFER_PTS(video[0]), static_cast<GstClockTime>(frameStartNs(dropped, 30, 1)));
  EXPECT_TRUE(GST_BUFFER_FLAG_IS_SET(video[0], GST_BUFFER_FLAG_DISCONT));
  EXPECT_FALSE(GST_BUFFER_FLAG_IS_SET(video[1], GST_BUFFER_FLAG_DISCONT));
  for (size_t i = 0; i < video.size(); ++i)
    EXPECT_EQ(GST_BUFFER_PTS(video[i]), static_cast<GstClockTime>(frameStartNs(dropped + i, 30, 1))) << i;
  EXPECT_EQ(totalSamples(audio), plan.output_samples);  // the voice is all there
  BusMessages m = h.messages();
  ASSERT_EQ(m.qos.size(), dropped);
  for (size_t i = 0; i < dropped; ++i) {
    EXPECT_EQ(m.qos[i].first, static_cast<GstClockTime>(frameStartNs(i, 30, 1)));
    EXPECT_EQ(m.qos[i].second, i + 1);
  }
  unrefAll(video);
  unrefAll(audio);
}

TEST(VisMorph, QosOffRendersEveryFrame) {
  VisMorphHarness h(testModel(), "video/x-raw, format=BGR", true, {{"qos", "false"}});
  ASSERT_TRUE(h.play());
  UtteranceTimeline t = helloWorld();
  FramePlan plan = expectedPlan(t, model(), 30, 1, 0.0);
  ASSERT_TRUE(h.pushStreamHeader());
  ASSERT_TRUE(sinkReportsLate(h));
  ASSERT_TRUE(h.pushUtteranceEvent(t, 0));
  ASSERT_EQ(h.pushAudio(tone(t.samples), 0), GST_FLOW_OK);
  ASSERT_TRUE(h.pushEos());
  std::vector<GstBuffer*> video = h.takeVideo();
  EXPECT_EQ(video.size(), plan.frames.size());
  EXPECT_TRUE(h.messages().qos.empty());
  unrefAll(video);
}

TEST(VisMorph, AnUnlinkedAudioPadIsNormal) {
  VisMorphHarness h(testModel(), "video/x-raw, format=BGR", false);
  ASSERT_TRUE(h.play());
  UtteranceTimeline t = helloWorld();
  ASSERT_TRUE(h.pushStreamHeader());
  ASSERT_TRUE(h.pushUtteranceEvent(t, 0));
  ASSERT_EQ(h.pushAudio(tone(t.samples), 0), GST_FLOW_OK);
  ASSERT_TRUE(h.pushUtteranceEvent(helloWorld(2), samplesToNs(t.samples, kRate)));
  ASSERT_EQ(h.pushAudio(tone(t.samples), samplesToNs(t.samples, kRate)), GST_FLOW_OK);
  ASSERT_TRUE(h.pushEos());
  FramePlan plan = expectedPlan(t, model(), 30, 1, 0.0);
  FramePlan second = expectedPlan(helloWorld(2), model(), 30, 1, 0.0, 0.0, AlphaSchedule::kMonotoneCubic,
                                  plan.outputDurationNs());
  std::vector<GstBuffer*> video = h.takeVideo();
  EXPECT_EQ(video.size(), plan.frames.size() + second.frames.size());
  unrefAll(video);
}

TEST(VisMorph, ReadOnlyPropertiesDescribeTheLoadedModel) {
  BareVisMorph v(testModel());
  gint width = -1, height = -1;
  gchar* visemes = nullptr;
  g_object_get(v.element, "model-width", &width, "visemes", &visemes, nullptr);
  EXPECT_EQ(width, 0);
  EXPECT_EQ(visemes, nullptr);
  ASSERT_EQ(gst_element_set_state(v.element, GST_STATE_READY), GST_STATE_CHANGE_SUCCESS);
  gchar* loaded = nullptr;
  gdouble max_displacement = 0;
  g_object_get(v.element, "model-width", &width, "model-height", &height, "visemes", &visemes, "loaded-model",
               &loaded, "max-displacement", &max_displacement, nullptr);
  EXPECT_EQ(width, 64);
  EXPECT_EQ(height, 48);
  EXPECT_STREQ(visemes, "p, f, t, w, ch, k, i, e, aa, uh, @@, oo, u, w-au, o-ou, #");
  EXPECT_EQ(std::string(loaded), testModel()->directory());
  EXPECT_EQ(max_displacement, 0.0);
  g_free(visemes);
  g_free(loaded);
  // Back in NULL the model is released.
  ASSERT_EQ(gst_element_set_state(v.element, GST_STATE_NULL), GST_STATE_CHANGE_SUCCESS);
  g_object_get(v.element, "model-width", &width, nullptr);
  EXPECT_EQ(width, 0);
}

TEST(VisMorph, ModelWithoutThePhoneMapsVisemesFailsAtStartNamingThem) {
  std::string dir;
  EXPECT_EQ(writtenModel(TestFaceModel(radioMap()), &dir, {"ch", "w-au"}), nullptr);
  {
    BareVisMorph v(nullptr, {{"model", dir}});
    EXPECT_EQ(gst_element_set_state(v.element, GST_STATE_READY), GST_STATE_CHANGE_FAILURE);
    BusMessages m = popMessages(v.bus);
    ASSERT_EQ(m.errors.size(), 1u);
    EXPECT_EQ(m.errors[0], "vismorph could not load the face model in " + dir +
                               ": the model lacks viseme(s) 'ch', 'w-au' that its phone map radio.phonemap "
                               "uses; add an image for each and rebuild the model");
  }
  removeModelDirectory(dir);
}

TEST(VisMorph, NoModelAtTheGivenPathSaysWhereItLookedAndHowToSetModel) {
  BareVisMorph v(nullptr, {{"model", "/nonexistent/face"}});
  EXPECT_EQ(gst_element_set_state(v.element, GST_STATE_READY), GST_STATE_CHANGE_FAILURE);
  BusMessages m = popMessages(v.bus);
  ASSERT_EQ(m.errors.size(), 1u);
  EXPECT_EQ(
      m.errors[0].rfind("vismorph found no face model at /nonexistent/face: no such directory. Set model= "
                        "to a face model directory",
                        0),
      0u)
      << m.errors[0];
}

TEST(VisMorph, NoDefaultModelSaysWhereItLookedAndHowToSetModel) {
  gchar* empty = g_dir_make_tmp("vismorph-test-XXXXXX", nullptr);
  std::string old = g_getenv("MIKETALK_DATA_DIR") != nullptr ? g_getenv("MIKETALK_DATA_DIR") : "";
  g_setenv("MIKETALK_DATA_DIR", empty, TRUE);
  {
    BareVisMorph v(nullptr);
    EXPECT_EQ(gst_element_set_state(v.element, GST_STATE_READY), GST_STATE_CHANGE_FAILURE);
    BusMessages m = popMessages(v.bus);
    ASSERT_EQ(m.errors.size(), 1u);
    std::string where = std::string(empty) + "/models/default";
    EXPECT_EQ(m.errors[0], "vismorph found no face model: the default model " + where +
                               " does not exist. Set the model property to a face model directory "
                               "(model=/path/to/model), or set MIKETALK_DATA_DIR to a data directory holding "
                               "models/default.");
    EXPECT_TRUE(contains(m.error_debug, "MIKETALK_DATA_DIR=" + std::string(empty)));
  }
  if (old.empty())
    g_unsetenv("MIKETALK_DATA_DIR");
  else
    g_setenv("MIKETALK_DATA_DIR", old.c_str(), TRUE);
  g_rmdir(empty);
  g_free(empty);
}

// One full run: an utterance through both pads, to EOS.
void oneRun() {
  VisMorphHarness h(testModel(), "video/x-raw, format=I420");
  ASSERT_TRUE(h.play());
  UtteranceTimeline t = helloWorld();
  ASSERT_TRUE(h.pushStreamHeader());
  ASSERT_TRUE(h.pushUtteranceEvent(t, 0));
  ASSERT_EQ(h.pushAudio(tone(t.samples), 0), GST_FLOW_OK);
  ASSERT_TRUE(h.pushEos());
  std::vector<GstBuffer*> video = h.takeVideo();
  std::vector<GstBuffer*> audio = h.takeAudioUntilEos();
  EXPECT_FALSE(video.empty());
  unrefAll(video);
  unrefAll(audio);
  // Cycle the states a few times with the element in place.
  for (int i = 0; i < 3; ++i) {
    ASSERT_NE(gst_element_set_state(h.element(), GST_STATE_NULL), GST_STATE_CHANGE_FAILURE);
    ASSERT_NE(gst_element_set_state(h.element(), GST_STATE_PLAYING), GST_STATE_CHANGE_FAILURE);
  }
  std::vector<GstEvent*> events = h.takeEvents(h.video());
  unrefAll(events);
}

TEST(VisMorph, StateCyclingLeaksNoGstObjects) {
  GstTracer* leaks = nullptr;
  GList* tracers = gst_tracing_get_active_tracers();
  for (GList* l = tracers; l != nullptr; l = l->next)
    if (g_str_has_prefix(GST_OBJECT_NAME(l->data), "leaks")) leaks = GST_TRACER(gst_object_ref(l->data));
  g_list_free_full(tracers, gst_object_unref);
  ASSERT_NE(leaks, nullptr) << "main() enables the leaks tracer";

  oneRun();                // first: global objects (task pool, formats) come into being
  gst_task_cleanup_all();  // the pad tasks' threads have let go of their GstTasks
  g_signal_emit_by_name(leaks, "activity-start-tracking");
  oneRun();
  gst_task_cleanup_all();
  GstStructure* checkpoint = nullptr;
  g_signal_emit_by_name(leaks, "activity-get-checkpoint", &checkpoint);
  g_signal_emit_by_name(leaks, "activity-stop-tracking");
  ASSERT_NE(checkpoint, nullptr);
  // Per type: objects created since tracking started minus objects freed
  // since. By type, not address: a pad task's GstTask is freed by its thread
  // a moment after the join, so one from the warm-up run may go while one of
  // this run is still on its way out; a leak makes a type's count grow.
  std::map<std::string, int> alive;
  for (const char* field : {"objects-created-list", "objects-removed-list"}) {
    const GValue* list = gst_structure_get_value(checkpoint, field);
    ASSERT_NE(list, nullptr) << field;
    for (guint i = 0; i < gst_value_list_get_size(list); ++i) {
      const GstStructure* s = gst_value_get_structure(gst_value_list_get_value(list, i));
      const gchar* type = gst_structure_get_string(s, "type-name");
      gchar* address = g_strdup_value_contents(gst_structure_get_value(s, "address"));
      std::string key = type != nullptr ? type : "?";
      g_free(address);
      alive[key] += field[8] == 'c' ? 1 : -1;
    }
  }
  std::string leaked;
  for (const auto& [key, count] : alive)
    if (count > 0) leaked += key + " (" + std::to_string(count) + ") ";
  EXPECT_TRUE(leaked.empty()) << "still alive: " << leaked;
  gst_structure_free(checkpoint);
  gst_object_unref(leaks);
}

}  // namespace
}  // namespace miketalk::test

int main(int argc, char** argv) {
  // This program links the element: it must not also load the plugin from
  // the build tree (the type would exist twice), so it keeps a registry of its
  // own that knows only GStreamer's core tracers (for the leaks tracer).
  // MIKETALK_DATA_DIR stays as the element tests' environment sets it.
  gchar* dir = g_dir_make_tmp("vismorph-element-test-XXXXXX", nullptr);
  gchar* tracers = g_build_filename(dir, "libgstcoretracers.so", nullptr);
  gchar* registry = g_build_filename(dir, "registry.bin", nullptr);
  if (symlink(GST_PLUGINS_DIR "/libgstcoretracers.so", tracers) != 0) g_printerr("no core tracers\n");
  g_setenv("GST_PLUGIN_PATH", dir, TRUE);
  g_unsetenv("GST_PLUGIN_PATH_1_0");
  g_setenv("GST_PLUGIN_SYSTEM_PATH_1_0", "", TRUE);
  g_setenv("GST_REGISTRY_1_0", registry, TRUE);
  g_setenv("GST_TRACERS", "leaks", TRUE);
  gst_init(&argc, &argv);
  GST_ELEMENT_REGISTER(vismorph, nullptr);
  ::testing::InitGoogleTest(&argc, argv);
  int ret = RUN_ALL_TESTS();
  gst_deinit();
  g_unlink(registry);
  g_unlink(tracers);
  g_rmdir(dir);
  g_free(registry);
  g_free(tracers);
  g_free(dir);
  return ret;
}
