// SPDX-License-Identifier: LGPL-2.1-or-later
// vismorph's living face (docs/living-face.md) through GstHarness: with it
// all off the frames are the mouth's alone, byte for byte; the same seed
// gives the same bytes; silence keeps moving; malformed accents cost only
// the accents, with a warning naming the field. (Part of test_vismorph.)
#include <gst/check/gstharness.h>
#include <gst/gst.h>
#include <gst/video/video.h>
#include <gtest/gtest.h>

#include <memory>
#include <string>
#include <vector>

#include "morph/morpher.h"
#include "test_face_model.h"
#include "timeline-event.h"
#include "vismorph_harness.h"

namespace miketalk::test {
namespace {

const std::vector<std::pair<std::string, std::string>> kAllOn = {
    {"blinks", "true"}, {"brows", "true"}, {"gaze", "true"}, {"head-motion", "1.0"}};

std::vector<std::pair<std::string, std::string>> withSeed(unsigned seed) {
  auto p = kAllOn;
  p.push_back({"seed", std::to_string(seed)});
  return p;
}

std::string bytes(GstBuffer* b) {
  GstMapInfo map;
  if (!gst_buffer_map(b, &map, GST_MAP_READ)) return "";
  std::string s(reinterpret_cast<const char*>(map.data), map.size);
  gst_buffer_unmap(b, &map);
  return s;
}

// "hello world", then 2 s of announced silence (one 'pau' timeline per
// 20 ms, as a live festivalsrc sends), then "hello world" again: the frames'
// bytes.
std::vector<std::string> render(const std::vector<std::pair<std::string, std::string>>& properties,
                                BusMessages* messages = nullptr) {
  VisMorphHarness h(testModel(), "video/x-raw, format=BGR", true, properties);
  EXPECT_TRUE(h.play());
  EXPECT_TRUE(h.pushStreamHeader());
  GstClockTime at = 0;
  uint64_t id = 1;
  EXPECT_TRUE(h.speak(helloWorld(id++), at));
  for (int i = 0; i < 100; ++i) EXPECT_TRUE(h.speak(makeTimeline(id++, {{"pau", 20}}), at, true));
  EXPECT_TRUE(h.speak(helloWorld(id++), at));
  EXPECT_TRUE(h.pushEos());
  std::vector<GstBuffer*> video = h.takeVideo();
  std::vector<GstBuffer*> audio = h.takeAudioUntilEos();
  std::vector<std::string> frames;
  for (GstBuffer* b : video) frames.push_back(bytes(b));
  unrefAll(video);
  unrefAll(audio);
  if (messages != nullptr) *messages = h.messages();
  return frames;
}

TEST(LivingFace, AllOffIsTheMouthAloneByteForByte) {
  // The harness turns the living face off; the frames are the morpher's
  // render of the (pairwise) plan and nothing else.
  VisMorphHarness h(testModel(), "video/x-raw, format=BGR", true, {{"coarticulation", "0"}});
  ASSERT_TRUE(h.play());
  ASSERT_TRUE(h.pushStreamHeader());
  UtteranceTimeline t = helloWorld();
  ASSERT_TRUE(h.pushUtteranceEvent(t, 0));
  ASSERT_EQ(h.pushAudio(tone(t.samples), 0), GST_FLOW_OK);
  ASSERT_TRUE(h.pushEos());
  std::vector<GstBuffer*> video = h.takeVideo();
  std::vector<GstBuffer*> audio = h.takeAudioUntilEos();
  const FramePlan plan = expectedPlan(t, *testModel(), 30, 1, 0.0, 0.0, AlphaSchedule::kMonotoneCubic, 0, 0.0);
  ASSERT_EQ(video.size(), plan.frames.size());
  Morpher morpher(testModel());
  cv::Mat expected;
  for (size_t k = 0; k < video.size(); ++k) {
    const PlannedFrame& f = plan.frames[k];
    morpher.render(f.from_viseme, f.to_viseme, f.from_viseme == f.to_viseme ? 0.0 : f.alpha, expected);
    ASSERT_TRUE(expected.isContinuous());
    EXPECT_EQ(bytes(video[k]), std::string(reinterpret_cast<const char*>(expected.data),
                                           expected.total() * expected.elemSize()))
        << "frame " << k;
  }
  unrefAll(video);
  unrefAll(audio);
}

TEST(LivingFace, OnDiffersFromOffOnAlmostEveryFrame) {
  const std::vector<std::string> off = render(
      {{"blinks", "false"}, {"brows", "false"}, {"gaze", "false"}, {"head-motion", "0"}, {"seed", "5"}});
  const std::vector<std::string> on = render(withSeed(5));
  ASSERT_EQ(off.size(), on.size());
  size_t differ = 0;
  for (size_t k = 0; k < off.size(); ++k) differ += off[k] != on[k] ? 1 : 0;
  // The head sways on every frame but where the sway passes through rest.
  EXPECT_GT(differ, off.size() * 9 / 10);
}

TEST(LivingFace, SameSeedSameBytesOtherSeedOtherBytes) {
  const std::vector<std::string> a = render(withSeed(7));
  const std::vector<std::string> b = render(withSeed(7));
  const std::vector<std::string> c = render(withSeed(8));
  ASSERT_EQ(a.size(), b.size());
  ASSERT_EQ(a.size(), c.size());
  ASSERT_GT(a.size(), 80u);
  size_t differ = 0;
  for (size_t k = 0; k < a.size(); ++k) {
    EXPECT_EQ(a[k], b[k]) << "frame " << k;
    differ += a[k] != c[k] ? 1 : 0;
  }
  EXPECT_GT(differ, a.size() / 2);
}

TEST(LivingFace, SilenceKeepsMovingAndNoFrameRepeatsAnotherWhileTheHeadSways) {
  const std::vector<std::string> off =
      render({{"blinks", "false"}, {"brows", "false"}, {"gaze", "false"}, {"head-motion", "0"}});
  const std::vector<std::string> on = render(withSeed(1));
  // The silence between the utterances: the face at rest repeats one frame;
  // the living face's frames change from one to the next.
  const size_t first = 30, last = 80;  // inside the 2 s of silence at 30 fps
  size_t changes_off = 0, changes_on = 0;
  for (size_t k = first + 1; k < last; ++k) {
    changes_off += off[k] != off[k - 1] ? 1 : 0;
    changes_on += on[k] != on[k - 1] ? 1 : 0;
  }
  EXPECT_EQ(changes_off, 0u);
  EXPECT_EQ(changes_on, last - first - 1);
}

TEST(LivingFace, MalformedAccentsAreIgnoredWithAWarningAndTheUtteranceIsRendered) {
  VisMorphHarness h(testModel(), "video/x-raw, format=BGR", true, withSeed(0));
  ASSERT_TRUE(h.play());
  ASSERT_TRUE(h.pushStreamHeader());
  UtteranceTimeline t = helloWorld();
  t.accents = {{"H*", 0, t.words[0].start_ns, t.words[0].end_ns}};
  GstStructure* s = utteranceStructureNew(t, 0);
  // accent-words as gint64: the wrong type.
  GValue array = G_VALUE_INIT, e = G_VALUE_INIT;
  g_value_init(&array, GST_TYPE_ARRAY);
  g_value_init(&e, G_TYPE_INT64);
  g_value_set_int64(&e, 0);
  gst_value_array_append_and_take_value(&array, &e);
  gst_structure_take_value(s, "accent-words", &array);
  ASSERT_TRUE(gst_harness_push_event(h.video(), gst_event_new_custom(GST_EVENT_CUSTOM_DOWNSTREAM_STICKY, s)));
  ASSERT_EQ(h.pushAudio(tone(t.samples), 0), GST_FLOW_OK);
  ASSERT_TRUE(h.pushEos());
  std::vector<GstBuffer*> video = h.takeVideo();
  std::vector<GstBuffer*> audio = h.takeAudioUntilEos();
  const FramePlan plan = expectedPlan(t, *testModel(), 30, 1, 0.0);
  EXPECT_EQ(video.size(), plan.frames.size());
  BusMessages m = h.messages();
  ASSERT_EQ(m.warnings.size(), 1u);
  EXPECT_EQ(m.warnings[0],
            "vismorph: miketalk/utterance: field 'accent-words': element 0 is not a gint; the accents are "
            "ignored. The utterance is shown without brow raises and nods on its accents.");
  unrefAll(video);
  unrefAll(audio);
}

}  // namespace
}  // namespace miketalk::test
