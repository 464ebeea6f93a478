// SPDX-License-Identifier: LGPL-2.1-or-later
// ExposureAverage (lib/morph/exposure_average.h): the rounded mean of the
// samples' images, the same bytes when the samples are cut into runs for
// several renderers side by side, each renderer given only its own run, and
// a renderer's error rethrown.
#include <gtest/gtest.h>

#include <atomic>
#include <cstring>
#include <stdexcept>
#include <vector>

#include "common/error.h"
#include "morph/exposure_average.h"

using namespace miketalk;

namespace {

// Sample i's image: every byte a function of i and the position, so that the
// means round up, down and exactly.
void imageOf(const MorphSample& s, cv::Mat& out) {
  out.create(7, 13, CV_8UC3);
  for (int y = 0; y < out.rows; ++y)
    for (int x = 0; x < out.cols * 3; ++x)
      out.ptr<uint8_t>(y)[x] = uint8_t((s.from * 97 + y * 31 + x * 17) % 256);
}

std::vector<MorphSample> samplesOf(int n) {
  std::vector<MorphSample> v(static_cast<size_t>(n));
  for (int i = 0; i < n; ++i) v[size_t(i)].from = i;
  return v;
}

}  // namespace

TEST(ExposureAverage, IsTheRoundedMean) {
  ExposureAverage average;
  cv::Mat out;
  average.render(imageOf, samplesOf(3), out);
  cv::Mat a, b, c;
  imageOf(samplesOf(3)[0], a);
  imageOf(samplesOf(3)[1], b);
  imageOf(samplesOf(3)[2], c);
  for (int y = 0; y < out.rows; ++y)
    for (int x = 0; x < out.cols * 3; ++x) {
      const int sum = a.ptr<uint8_t>(y)[x] + b.ptr<uint8_t>(y)[x] + c.ptr<uint8_t>(y)[x];
      ASSERT_EQ(out.ptr<uint8_t>(y)[x], uint8_t(cvRound(sum / 3.0))) << y << " " << x;
    }
}

TEST(ExposureAverage, RunsOnSeveralRenderersGiveTheBytesOfOne) {
  for (int n = 1; n <= 9; ++n) {
    for (size_t renderers = 1; renderers <= 3; ++renderers) {
      ExposureAverage one, several;
      cv::Mat want, got;
      one.render(imageOf, samplesOf(n), want);
      // Each renderer records the samples it was given: one run, in order.
      std::vector<std::vector<int>> given(renderers);
      std::vector<ExposureAverage::RenderFn> fns;
      for (size_t k = 0; k < renderers; ++k)
        fns.push_back([&given, k](const MorphSample& s, cv::Mat& o) {
          given[k].push_back(s.from);
          imageOf(s, o);
        });
      several.render(fns, samplesOf(n), got);
      ASSERT_EQ(got.size(), want.size());
      EXPECT_EQ(std::memcmp(got.data, want.data, want.total() * want.elemSize()), 0)
          << n << " samples, " << renderers << " renderers";
      std::vector<int> all;
      for (const auto& g : given) all.insert(all.end(), g.begin(), g.end());
      std::vector<int> expected;
      for (int i = 0; i < n; ++i) expected.push_back(i);
      EXPECT_EQ(all, expected) << n << " samples, " << renderers << " renderers";
      if (n >= int(renderers))
        for (const auto& g : given) EXPECT_FALSE(g.empty()) << n << " samples, " << renderers << " renderers";
    }
  }
}

TEST(ExposureAverage, ARenderersErrorIsRethrown) {
  ExposureAverage average;
  cv::Mat out;
  std::vector<ExposureAverage::RenderFn> fns = {
      imageOf, [](const MorphSample&, cv::Mat&) { throw Error("the second renderer failed", "test"); }};
  try {
    average.render(fns, samplesOf(4), out);
    FAIL() << "no error";
  } catch (const Error& e) {
    EXPECT_STREQ(e.what(), "the second renderer failed");
  }
  EXPECT_THROW(average.render(fns, {}, out), Error);
  EXPECT_THROW(average.render(std::vector<ExposureAverage::RenderFn>{}, samplesOf(2), out), Error);
}
