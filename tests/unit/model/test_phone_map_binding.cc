// SPDX-License-Identifier: LGPL-2.1-or-later
// bindPhoneMap: the map's viseme indices -> a model's, and its refusals.
#include <gtest/gtest.h>

#include <memory>

#include "common/error.h"
#include "model/phone_map_binding.h"

namespace miketalk {
namespace {

// A model that has only names, in an order of its own, and a displacement
// that encodes the pair.
class NamesOnlyModel : public FaceModel {
 public:
  explicit NamesOnlyModel(std::vector<std::string> visemes, PhoneMap map)
      : visemes_(std::move(visemes)), map_(std::move(map)) {}
  const std::string& directory() const override { return dir_; }
  cv::Size size() const override { return {2, 2}; }
  const std::vector<std::string>& visemes() const override { return visemes_; }
  int visemeIndex(const std::string& name) const override {
    for (size_t i = 0; i < visemes_.size(); ++i)
      if (visemes_[i] == name) return static_cast<int>(i);
    return -1;
  }
  const PhoneMap& phoneMap() const override { return map_; }
  const cv::Mat& image(int) const override { return image_; }
  void flow(int, int, cv::Mat&) const override {}
  double maxDisplacement(int i, int j) const override { return 10 * i + j; }

 private:
  std::string dir_ = "/models/names";
  std::vector<std::string> visemes_;
  PhoneMap map_;
  cv::Mat image_;
};

const char* kMap =
    "[map]\nversion=1\nphone-set=test\nvisemes=a;b;#\nsilence-viseme=#\n[phones]\nx=a\ny=b\npau=#\n";

TEST(PhoneMapBinding, MapsMapIndicesToTheModelsOrder) {
  const PhoneMap map = PhoneMap::parse(kMap, "test.phonemap");
  auto model = std::make_shared<NamesOnlyModel>(std::vector<std::string>{"#", "extra", "b", "a"}, map);
  PhoneMapBinding b = bindPhoneMap(*model, map, NeedSilence::kYes);
  EXPECT_EQ(b.to_model, (std::vector<int>{3, 2, 0}));
  EXPECT_EQ(b.silence, 2);
  MaxDisplacementFn d = boundDisplacement(model, b);
  EXPECT_EQ(d(0, 1), 32.0);  // a -> b is the model's 3 -> 2
  EXPECT_EQ(d(2, 0), 3.0);   // # -> a is 0 -> 3
}

TEST(PhoneMapBinding, NamesEveryVisemeTheModelLacks) {
  const PhoneMap map = PhoneMap::parse(kMap, "test.phonemap");
  NamesOnlyModel model({"b"}, map);
  try {
    bindPhoneMap(model, map);
    FAIL() << "no error";
  } catch (const Error& e) {
    EXPECT_STREQ(
        e.what(),
        "the face model in /models/names lacks visemes its phone map uses: a, #. Give the model an image "
        "for each (rebuild it), or use a model made for this phone map.");
    EXPECT_EQ(e.where(), "/models/names");
  }
}

}  // namespace
}  // namespace miketalk
