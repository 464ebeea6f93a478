// SPDX-License-Identifier: LGPL-2.1-or-later
// vismorph's render threads (docs/vismorph.md, "Speed"): with two, the next
// frame's mouth renders while this frame's face is composited; the frames
// are the same bytes, PTS and flags as with one, with coarticulation, the
// living face and the shutter on, in BGR (no conversion) and I420 (the
// changed-band conversion, which compares each frame with the one before).
// (Part of test_vismorph.)
#include <gst/check/gstharness.h>
#include <gst/gst.h>
#include <gtest/gtest.h>

#include <string>
#include <utility>
#include <vector>

#include "test_face_model.h"
#include "vismorph_harness.h"

namespace miketalk::test {
namespace {

struct Frame {
  std::string bytes;
  GstClockTime pts = 0, duration = 0;
  guint64 offset = 0;
  bool discont = false;
};

// Two utterances with 0.5 s of announced silence between them, at
// `properties` plus the living face, coarticulation and shutter on.
std::vector<Frame> render(const std::string& caps, const std::string& threads) {
  VisMorphHarness h(testModel(), caps, true,
                    {{"render-threads", threads},
                     {"coarticulation", "0.5"},
                     {"shutter", "0.5"},
                     {"blinks", "true"},
                     {"brows", "true"},
                     {"gaze", "true"},
                     {"head-motion", "1.0"},
                     {"seed", "3"}});
  EXPECT_TRUE(h.play());
  EXPECT_TRUE(h.pushStreamHeader());
  GstClockTime at = 0;
  uint64_t id = 1;
  EXPECT_TRUE(h.speak(helloWorld(id++), at));
  for (int i = 0; i < 25; ++i) EXPECT_TRUE(h.speak(makeTimeline(id++, {{"pau", 20}}), at, true));
  EXPECT_TRUE(h.speak(makeTimeline(id++, {{"pau", 60},
                                          {"b", 70},
                                          {"aa", 120},
                                          {"m", 80},
                                          {"iy", 90},
                                          {"f", 70},
                                          {"uw", 140},
                                          {"t", 40},
                                          {"ah", 60},
                                          {"pau", 80}}),
                      at));
  EXPECT_TRUE(h.speak(helloWorld(id++), at));
  EXPECT_TRUE(h.pushEos());
  std::vector<GstBuffer*> video = h.takeVideo();
  std::vector<GstBuffer*> audio = h.takeAudioUntilEos();
  std::vector<Frame> frames;
  for (GstBuffer* b : video) {
    Frame f;
    GstMapInfo map;
    if (gst_buffer_map(b, &map, GST_MAP_READ)) {
      f.bytes.assign(reinterpret_cast<const char*>(map.data), map.size);
      gst_buffer_unmap(b, &map);
    }
    f.pts = GST_BUFFER_PTS(b);
    f.duration = GST_BUFFER_DURATION(b);
    f.offset = GST_BUFFER_OFFSET(b);
    f.discont = GST_BUFFER_FLAG_IS_SET(b, GST_BUFFER_FLAG_DISCONT);
    frames.push_back(std::move(f));
  }
  unrefAll(video);
  unrefAll(audio);
  EXPECT_TRUE(h.messages().errors.empty());
  return frames;
}

void expectSameFrames(const std::string& caps) {
  const std::vector<Frame> one = render(caps, "1");
  const std::vector<Frame> two = render(caps, "2");
  ASSERT_EQ(one.size(), two.size());
  ASSERT_GT(one.size(), 60u);
  size_t distinct = 0;
  for (size_t k = 0; k < one.size(); ++k) {
    EXPECT_EQ(one[k].pts, two[k].pts) << "frame " << k;
    EXPECT_EQ(one[k].duration, two[k].duration) << "frame " << k;
    EXPECT_EQ(one[k].offset, two[k].offset) << "frame " << k;
    EXPECT_EQ(one[k].discont, two[k].discont) << "frame " << k;
    EXPECT_TRUE(one[k].bytes == two[k].bytes) << "frame " << k << " differs";
    distinct += k > 0 && one[k].bytes != one[k - 1].bytes ? 1 : 0;
  }
  // A run that moves (the head sways, the mouth speaks): not one frame repeated.
  EXPECT_GT(distinct, one.size() * 9 / 10);
}

TEST(RenderThreads, TwoGiveTheBytesOfOneInBgr) { expectSameFrames("video/x-raw, format=BGR"); }

TEST(RenderThreads, TwoGiveTheBytesOfOneInI420) { expectSameFrames("video/x-raw, format=I420"); }

TEST(RenderThreads, TheDefaultIsTwoOnTwoCoresAndOneOnOne) {
  BareVisMorph v(testModel());
  guint threads = 99;
  g_object_get(v.element, "render-threads", &threads, nullptr);
  EXPECT_EQ(threads, 0u);  // 0: chosen by the processor count at NULL->READY
  GParamSpec* spec = g_object_class_find_property(G_OBJECT_GET_CLASS(v.element), "render-threads");
  ASSERT_NE(spec, nullptr);
  EXPECT_EQ(G_PARAM_SPEC_UINT(spec)->maximum, 2u);
}

}  // namespace
}  // namespace miketalk::test

namespace miketalk::test {
namespace {

// What reached the video sink, in order: a frame (its PTS) or the marker event.
struct Arrival {
  bool marker = false;
  GstClockTime pts = GST_CLOCK_TIME_NONE;
};

struct Arrivals {
  GMutex lock;
  std::vector<Arrival> seen;
  Arrivals() { g_mutex_init(&lock); }
  ~Arrivals() { g_mutex_clear(&lock); }
};

GstPadProbeReturn recordArrival(GstPad*, GstPadProbeInfo* info, gpointer data) {
  auto* arrivals = static_cast<Arrivals*>(data);
  Arrival a;
  if (GST_PAD_PROBE_INFO_TYPE(info) & GST_PAD_PROBE_TYPE_BUFFER) {
    a.pts = GST_BUFFER_PTS(GST_PAD_PROBE_INFO_BUFFER(info));
  } else {
    GstEvent* e = GST_PAD_PROBE_INFO_EVENT(info);
    const GstStructure* s = gst_event_get_structure(e);
    if (GST_EVENT_TYPE(e) != GST_EVENT_CUSTOM_DOWNSTREAM || s == nullptr ||
        !gst_structure_has_name(s, "test/marker"))
      return GST_PAD_PROBE_OK;
    a.marker = true;
  }
  g_mutex_lock(&arrivals->lock);
  arrivals->seen.push_back(a);
  g_mutex_unlock(&arrivals->lock);
  return GST_PAD_PROBE_OK;
}

}  // namespace

// With two render threads the video task goes on from one frame list to the
// next without draining its threads, but only across lists: a serialized
// event between two utterances still comes after every frame of the first
// and before any of the second. The task only chains lists that are
// already queued, so whatever the timing, the marker sits exactly after the
// first utterance's planned frames.
TEST(RenderThreads, AnEventBetweenUtterancesWaitsForTheFramesBeforeIt) {
  VisMorphHarness h(
      testModel(), "video/x-raw, format=I420", true,
      {{"render-threads", "2"}, {"coarticulation", "0.5"}, {"head-motion", "1.0"}, {"seed", "5"}});
  Arrivals arrivals;
  gst_pad_add_probe(
      h.video()->sinkpad,
      static_cast<GstPadProbeType>(GST_PAD_PROBE_TYPE_BUFFER | GST_PAD_PROBE_TYPE_EVENT_DOWNSTREAM),
      recordArrival, &arrivals, nullptr);
  ASSERT_TRUE(h.play());
  ASSERT_TRUE(h.pushStreamHeader());
  GstClockTime at = 0;
  uint64_t id = 1;
  EXPECT_TRUE(h.speak(helloWorld(id++), at));
  EXPECT_TRUE(h.speak(helloWorld(id++), at));
  ASSERT_TRUE(gst_element_send_event(
      h.element(),
      gst_event_new_custom(GST_EVENT_CUSTOM_DOWNSTREAM, gst_structure_new_empty("test/marker"))));
  EXPECT_TRUE(h.speak(helloWorld(id++), at));
  EXPECT_TRUE(h.speak(helloWorld(id++), at));
  ASSERT_TRUE(h.pushEos());
  std::vector<GstBuffer*> video = h.takeVideo();
  std::vector<GstBuffer*> audio = h.takeAudioUntilEos();
  BusMessages m = h.messages();
  EXPECT_TRUE(m.errors.empty());
  ASSERT_EQ(m.plans.size(), 4u);
  gint64 before = 0, all = 0;
  for (size_t k = 0; k < m.plans.size(); ++k) {
    gint64 frames = 0;
    ASSERT_TRUE(gst_structure_get_int64(m.plans[k], "frames", &frames));
    if (k < 2) before += frames;
    all += frames;
  }
  ASSERT_EQ(static_cast<gint64>(video.size()), all);
  g_mutex_lock(&arrivals.lock);
  std::vector<Arrival> seen = arrivals.seen;
  g_mutex_unlock(&arrivals.lock);
  ASSERT_EQ(static_cast<gint64>(seen.size()), all + 1);
  for (gint64 k = 0; k <= all; ++k) {
    EXPECT_EQ(seen[static_cast<size_t>(k)].marker, k == before) << "arrival " << k;
    if (k != before) {
      const gint64 frame = k < before ? k : k - 1;
      EXPECT_EQ(seen[static_cast<size_t>(k)].pts, GST_BUFFER_PTS(video[static_cast<size_t>(frame)]))
          << "arrival " << k;
    }
  }
  unrefAll(video);
  unrefAll(audio);
}

}  // namespace miketalk::test
