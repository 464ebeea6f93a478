// SPDX-License-Identifier: LGPL-2.1-or-later
// Building a model and loading it back: every file byte-exact, flows exactly
// what the codec makes of the estimated flow, builds independent of threads.
#include <gtest/gtest.h>

#include <cmath>

#include "common/error.h"
#include "flow/flow_codec.h"
#include "flow/flow_estimator.h"
#include "flow/flow_metrics.h"
#include "model/flow_database.h"
#include "model/loaded_face_model.h"
#include "model_fixture.h"

using namespace miketalk;
using testing_model::readText;
using testing_model::TempModel;

TEST(ModelBuild, LoadsBackWhatWasBuilt) {
  TempModel t;
  const BuildSummary summary = t.build();
  EXPECT_EQ(summary.flows, 6u);
  EXPECT_EQ(summary.concatenated, 0u);
  auto model = LoadedFaceModel::open(t.dir);
  EXPECT_EQ(model->visemes(), (std::vector<std::string>{"a", "b", "#"}));
  EXPECT_EQ(model->size(), cv::Size(96, 64));
  EXPECT_EQ(model->visemeIndex("#"), 2);
  EXPECT_EQ(model->visemeIndex("zz"), -1);
  EXPECT_EQ(model->phoneMap().phoneSet(), "test");
  EXPECT_EQ(model->manifest().images, (std::vector<std::string>{"00-a.png", "01-b.png", "02-x23.png"}));
  EXPECT_EQ(model->manifest().flow_method, FlowEstimator::defaultMethod());
  EXPECT_EQ(uint64_t(model->manifest().flow_database_size), summary.flow_database_bytes);

  auto estimator = FlowEstimator::create(FlowEstimator::defaultMethod());
  for (int i = 0; i < 3; ++i) {
    const cv::Mat input = cv::imread(t.images[size_t(i)].path, cv::IMREAD_COLOR);
    EXPECT_EQ(cv::norm(model->image(i), input, cv::NORM_INF), 0.0) << i;
    for (int j = 0; j < 3; ++j) {
      cv::Mat got;
      model->flow(i, j, got);
      ASSERT_EQ(got.type(), CV_32FC2);
      ASSERT_EQ(got.size(), cv::Size(96, 64));
      if (i == j) {
        EXPECT_EQ(cv::countNonZero(got.reshape(1)), 0);
        EXPECT_EQ(model->maxDisplacement(i, j), 0.0);
        continue;
      }
      // The stored flow is the codec's round trip of the estimated flow, bit for bit.
      cv::Mat direct, expected;
      cv::setNumThreads(1);
      estimator->compute(model->image(i), model->image(j), direct);
      cv::setNumThreads(-1);
      const EncodedFlow e = encodeFlow(direct, FlowCodecSettings{});
      decodeFlow(e.box, e.fraction_bits, e.bytes.data(), got.size(), 1, expected);
      EXPECT_EQ(cv::norm(got, expected, cv::NORM_INF), 0.0) << i << ">" << j;
      EXPECT_NEAR(model->maxDisplacement(i, j), maxDisplacement(got), 0.0005);
    }
  }
  // The jaw of '#' is 8 px down from 'a': the flow says so.
  EXPECT_GT(model->maxDisplacement(0, 2), 6.0);
  EXPECT_LT(model->maxDisplacement(0, 2), 10.0);
  cv::Mat none;
  EXPECT_THROW(model->flow(0, 3, none), Error);
}

TEST(ModelBuild, SameBytesWhateverTheThreadCount) {
  TempModel t;
  t.build(1, t.root + "/one");
  t.build(2, t.root + "/two");
  for (const char* name :
       {"manifest.ini", "flows.mtfdb", "00-a.png", "01-b.png", "02-x23.png", "test.phonemap"}) {
    const std::string a = readText(t.root + "/one/" + name), b = readText(t.root + "/two/" + name);
    EXPECT_FALSE(a.empty()) << name;
    EXPECT_EQ(a, b) << name;
  }
  EXPECT_NO_THROW(verifyModel(t.root + "/one"));
}

TEST(ModelBuild, ReadsTheVisemeListOfMiketalkSynth) {
  TempModel t;
  const auto list = readVisemeList(t.src + "/visemes.txt");
  ASSERT_EQ(list.size(), 3u);
  EXPECT_EQ(list[2].viseme, "#");
  EXPECT_EQ(list[2].path, t.src + "/in-2.png");
  testing_model::writeText(t.src + "/bad.txt", "a\tin-0.png\nb in-1.png\n");
  try {
    readVisemeList(t.src + "/bad.txt");
    FAIL();
  } catch (const Error& e) {
    EXPECT_EQ(e.describe(), t.src + "/bad.txt: line 2 is not '<viseme><TAB><image file>'");
  }
}

TEST(ModelBuild, ReadsAnIntermediatesList) {
  TempModel t;
  testing_model::writeText(t.src + "/inter.txt", "a\t#\tf1.png\na\t#\tf2.png\nb\ta\tg.png\n");
  const auto pairs = readIntermediatesList(t.src + "/inter.txt");
  ASSERT_EQ(pairs.size(), 2u);
  EXPECT_EQ(pairs[0].from, "a");
  EXPECT_EQ(pairs[0].to, "#");
  EXPECT_EQ(pairs[0].paths, (std::vector<std::string>{t.src + "/f1.png", t.src + "/f2.png"}));
  EXPECT_EQ(pairs[1].paths, (std::vector<std::string>{t.src + "/g.png"}));
}

// With intermediate frames, the pair's flow is the concatenation through
// them (both directions); the manifest says which pairs were concatenated.
TEST(ModelBuild, ConcatenatesThroughIntermediateFrames) {
  TempModel t;
  std::vector<IntermediateFrames> inter{{"a", "#", {}}};
  for (int k = 1; k <= 3; ++k) {
    const std::string p = t.src + "/mid-" + std::to_string(k) + ".png";
    cv::imwrite(p, testing_model::texturedFace(cv::Size(96, 64), 2.0 * k));
    inter[0].paths.push_back(p);
  }
  BuildSettings s;
  s.threads = 2;
  const BuildSummary summary = buildModel(t.images, t.phone_map, inter, s, t.dir);
  EXPECT_EQ(summary.concatenated, 2u);
  auto model = LoadedFaceModel::open(t.dir);
  EXPECT_EQ(model->manifest().concatenated, (std::vector<std::string>{"a>#", "#>a"}));
  EXPECT_GT(model->maxDisplacement(0, 2), 6.0);
  EXPECT_LT(model->maxDisplacement(0, 2), 10.0);
}
