// SPDX-License-Identifier: LGPL-2.1-or-later
#include "from_video_background.h"

#include <cstdio>
#include <vector>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/videoio.hpp>

#include "common/error.h"
#include "recording/head_matte.h"
#include "recording/static_plate.h"

namespace miketalk {
namespace {

// A plate that differs from the reference frame on more than this share of
// the picture is another scene (or another camera position): the person of a
// head-and-shoulders framing covers well under it (the synthetic recording's
// head, at 288x360, 0.38 of the frame; a test card as the plate: 1.00).
constexpr double kOtherScene = 0.9;

constexpr int kPlateFrames = 25;

std::string sizeText(cv::Size s) { return std::to_string(s.width) + "x" + std::to_string(s.height); }

}  // namespace

EmptyPlate emptyPlate(const std::string& path, const cv::Mat& reference_frame, const FaceLayout& layout) {
  auto checkSize = [&](const cv::Mat& f) {
    if (f.size() != reference_frame.size())
      throw Error("the background is " + sizeText(f.size()) + " but the recording's frames are " +
                      sizeText(reference_frame.size()) +
                      "; shoot the empty scene with the recording's camera, resolution and position",
                  path);
  };
  // A still image first (imread applies its EXIF orientation), else a video
  // (the container's rotation applied, as for the recording). Only the
  // working image of each frame is kept.
  std::vector<cv::Mat> crops;  // working images
  cv::Mat first = cv::imread(path, cv::IMREAD_COLOR);
  if (!first.empty()) {
    checkSize(first);
    crops.push_back(layout.working_image(first));
  } else {
    cv::VideoCapture cap;
    if (cap.open(path, cv::CAP_FFMPEG)) {
      cap.set(cv::CAP_PROP_ORIENTATION_AUTO, 1);
      cv::Mat f;
      while (int(crops.size()) < kPlateFrames && cap.read(f)) {
        if (first.empty()) {
          checkSize(f);
          first = f.clone();
        }
        crops.push_back(layout.working_image(f));
      }
    }
    if (first.empty())
      throw Error(
          "the background is neither an image nor a video OpenCV can read; give a PNG or JPEG of the empty "
          "scene, or a short video of it",
          path);
  }
  EmptyPlate p;
  p.differing_share = differingShare(reference_frame, first);
  if (p.differing_share > kOtherScene) {
    char b[320];
    std::snprintf(b, sizeof b,
                  "the background differs from the recording's first frame almost everywhere (%.0f%% of the "
                  "picture); it must show the recording's scene, without the person, from the same camera "
                  "position and with the same light",
                  100 * p.differing_share);
    throw Error(b, path);
  }
  p.working = medianImage(crops);
  p.background = p.working(layout.crop).clone();
  const cv::Mat reference = layout.working_image(reference_frame)(layout.crop);
  try {
    p.matte = headMatteFromPlate(reference, p.background, layout.stable - layout.crop.tl());
  } catch (const Error& e) {
    throw Error(e.what(), path);
  }
  return p;
}

cv::Mat shownPerson(const cv::Mat& working, const HeadRegistration& reg, const HeadRegistrar& registrar,
                    const EmptyPlate& plate) {
  // The frame's brightness as the reference's (the plate was shot in the
  // reference's light): the gain registration found on the face.
  std::vector<cv::Mat> ch;
  cv::split(working, ch);
  for (int c = 0; c < 3; ++c) ch[size_t(c)].convertTo(ch[size_t(c)], CV_8U, reg.gain[c]);
  cv::Mat gained;
  cv::merge(ch, gained);
  const cv::Mat shown = differingPixels(gained, plate.working);
  // Registered as the image is (registered() warps three channels, gain 1).
  HeadRegistration geometry = reg;
  geometry.gain = cv::Vec3d(1, 1, 1);
  cv::Mat three, out;
  cv::merge(std::vector<cv::Mat>{shown, shown, shown}, three);
  cv::extractChannel(registrar.registered(three, geometry), out, 0);
  return out > 127;
}

}  // namespace miketalk
