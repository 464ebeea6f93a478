// SPDX-License-Identifier: LGPL-2.1-or-later
// Morpher over a face model: the same bytes as the pair morph, the flow
// cache, the caller's buffer, errors.
#include <gtest/gtest.h>

#include <atomic>
#include <map>

#include <opencv2/imgproc.hpp>

#include "common/error.h"
#include "morph/morpher.h"
#include "morph/pair_morph.h"

namespace miketalk {
namespace {

// Three visemes: a textured square at three places; exact flows.
class SquareModel final : public FaceModel {
 public:
  SquareModel() {
    cv::RNG rng(9);
    cv::Mat back(size_, CV_8UC3), patch(20, 20, CV_8UC3);
    rng.fill(back, cv::RNG::UNIFORM, 30, 220);
    rng.fill(patch, cv::RNG::UNIFORM, 30, 220);
    for (cv::Point p : places_) {
      cv::Mat img = back.clone();
      patch.copyTo(img(cv::Rect(p, patch.size())));
      images_.push_back(img);
    }
  }
  const std::string& directory() const override { return dir_; }
  cv::Size size() const override { return size_; }
  const std::vector<std::string>& visemes() const override { return names_; }
  int visemeIndex(const std::string& n) const override {
    for (size_t i = 0; i < names_.size(); ++i)
      if (names_[i] == n) return int(i);
    return -1;
  }
  const PhoneMap& phoneMap() const override { return map_; }
  const cv::Mat& image(int v) const override { return images_.at(size_t(v)); }
  void flow(int i, int j, cv::Mat& out) const override {
    ++decodes;
    out.create(size_, CV_32FC2);
    out.setTo(cv::Scalar::all(0));
    const cv::Point d = places_[size_t(j)] - places_[size_t(i)];
    out(cv::Rect(places_[size_t(i)], cv::Size(20, 20))).setTo(cv::Scalar(d.x, d.y));
  }
  double maxDisplacement(int i, int j) const override {
    return cv::norm(places_[size_t(j)] - places_[size_t(i)]);
  }

  mutable std::atomic<int> decodes{0};

 private:
  std::string dir_ = "<square model>";
  cv::Size size_{80, 64};
  std::vector<cv::Point> places_{{10, 10}, {30, 20}, {50, 34}};
  std::vector<std::string> names_{"a", "b", "c"};
  PhoneMap map_;
  std::vector<cv::Mat> images_;
};

bool identical(const cv::Mat& a, const cv::Mat& b) {
  return a.size() == b.size() && a.type() == b.type() && cv::norm(a, b, cv::NORM_INF) == 0.0;
}

TEST(Morpher, RendersThePairMorphOfTheModelsImagesAndFlows) {
  auto model = std::make_shared<SquareModel>();
  Morpher m(model);
  cv::Mat out, c0, c1, expected;
  model->flow(0, 2, c0);
  model->flow(2, 0, c1);
  morph::MorphPair pair;
  pair.prepare(model->image(0), model->image(2), c0, c1, morph::MorphOptions());
  morph::MorphRenderer r;
  for (double alpha : {0.0, 0.3, 0.5, 1.0}) {
    m.render(0, 2, alpha, out);
    r.render(pair, alpha, expected);
    EXPECT_TRUE(identical(out, expected)) << alpha;
  }
  m.render(0, 2, 0.0, out);
  EXPECT_TRUE(identical(out, model->image(0)));
  m.render(0, 2, 1.0, out);
  EXPECT_TRUE(identical(out, model->image(2)));
  m.render(1, 1, 0.4, out);
  EXPECT_TRUE(identical(out, model->image(1)));
}

TEST(Morpher, ConsecutiveFramesOfATransitionDecodeNothing) {
  auto model = std::make_shared<SquareModel>();
  Morpher m(model);
  cv::Mat out;
  m.render(0, 1, 0.1, out);
  EXPECT_EQ(model->decodes, 2);  // C_01 and C_10
  for (int k = 2; k < 10; ++k) m.render(0, 1, k / 10.0, out);
  EXPECT_EQ(model->decodes, 2);
  m.render(1, 2, 0.5, out);
  m.render(2, 0, 0.5, out);
  EXPECT_EQ(model->decodes, 6);
  m.render(0, 1, 0.5, out);  // still cached: six pairs fit
  EXPECT_EQ(model->decodes, 6);
}

TEST(Morpher, WritesIntoTheCallersFrameAndSerialEqualsParallel) {
  auto model = std::make_shared<SquareModel>();
  Morpher serial(model), parallel(model);
  serial.setParallel(false);
  parallel.setParallel(true);
  cv::Mat frame(model->size(), CV_8UC3), reference;
  const uint8_t* data = frame.data;
  for (double alpha : {0.2, 0.6}) {
    parallel.render(2, 1, alpha, frame);
    serial.render(2, 1, alpha, reference);
    EXPECT_EQ(frame.data, data);
    EXPECT_TRUE(identical(frame, reference));
  }
}

TEST(Morpher, RejectsBadIndicesAndAlpha) {
  Morpher m(std::make_shared<SquareModel>());
  cv::Mat out;
  try {
    m.render(0, 3, 0.5, out);
    FAIL();
  } catch (const Error& e) {
    EXPECT_STREQ(e.what(), "Viseme index out of range; the model has 3 visemes.");
    EXPECT_EQ(e.where(), "transition 0 -> 3");
  }
  try {
    m.render(0, 1, -0.01, out);
    FAIL();
  } catch (const Error& e) {
    EXPECT_EQ(e.where(), "alpha = -0.010000");
  }
  EXPECT_THROW(Morpher(nullptr), Error);
}

}  // namespace
}  // namespace miketalk
