// SPDX-License-Identifier: LGPL-2.1-or-later
// A small in-memory face model for vismorph's element tests, so that they do
// not depend on the default model: 64x48 images, one per viseme of a phone map,
// each a grey face with a dark mouth whose height is the viseme's openness,
// and a 4x4 code block in the top-left corner whose blue value is 10 * viseme
// index. The flows open and close the mouth; the code block does not move, so
// a morphed frame's block is the cross-dissolve of the two visemes' codes.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "model/face_model.h"

namespace miketalk::test {

class TestFaceModel : public FaceModel {
 public:
  // `drop`: visemes of the map to leave out (for the coverage error).
  TestFaceModel(const PhoneMap& map, const std::vector<std::string>& drop = {});

  const std::string& directory() const override { return directory_; }
  cv::Size size() const override { return size_; }
  const std::vector<std::string>& visemes() const override { return visemes_; }
  int visemeIndex(const std::string& name) const override;
  const PhoneMap& phoneMap() const override { return map_; }
  const cv::Mat& image(int v) const override { return images_.at(static_cast<size_t>(v)); }
  void flow(int i, int j, cv::Mat& out) const override;
  double maxDisplacement(int i, int j) const override;

  // Mouth height in pixels of model viseme v.
  int openness(int v) const { return openness_.at(static_cast<size_t>(v)); }
  // Blue value of the code block of model viseme v.
  static int code(int v) { return 10 * v; }

  static constexpr int kWidth = 64;
  static constexpr int kHeight = 48;
  static constexpr int kMouthX = 32, kMouthY = 32, kMouthHalfWidth = 12;

 private:
  std::string directory_ = "(in-memory test model)";
  cv::Size size_{kWidth, kHeight};
  PhoneMap map_;
  std::vector<std::string> visemes_;
  std::vector<int> openness_;
  std::vector<cv::Mat> images_;
};

// The phone map the tests use: data/phonemaps/radio.phonemap of the source tree.
const PhoneMap& radioMap();

// `model` written as a face model directory (docs/model-format.md) in a new
// temporary directory, with radio.phonemap, and loaded back (FaceModel::load):
// what vismorph's `model` property reads. The flows are stored through the
// model format's codec, so the loaded model (its flows and max displacements)
// is the one to compute expectations from. `drop_from_manifest`: visemes left
// out of the written model while its phone map keeps them (the loader must
// refuse it); nullptr is returned then, and `*dir` says where it is.
std::shared_ptr<const FaceModel> writtenModel(const FaceModel& model, std::string* dir = nullptr,
                                              const std::vector<std::string>& drop_from_manifest = {});

// Removes a directory writtenModel() made, and what is in it.
void removeModelDirectory(const std::string& dir);

// TestFaceModel(radioMap()) written once per process (writtenModel()) and
// loaded back; its directory is removed at exit.
std::shared_ptr<const FaceModel> testModel();

}  // namespace miketalk::test
