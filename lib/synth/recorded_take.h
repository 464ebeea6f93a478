// SPDX-License-Identifier: LGPL-2.1-or-later
// A hard synthetic "recording" of the subject (docs/recording.md, "Ground
// truth"): what a camera adds to the rendered face. The head moves by a
// rotation (at most 3 degrees) and a translation (at most 10 px at 480 px
// height) made of a slow drift and a small jitter, the brightness drifts by
// 10% over the take, and every pixel gets sensor noise. Everything is a
// function of time and a seed, so the truth of every frame is known.
#pragma once

#include <cstdint>

#include <opencv2/core.hpp>

namespace miketalk::synth {

struct CameraPose {
  double rotation_deg = 0;  // about the image point `centre`, counter-clockwise on screen
  double tx = 0, ty = 0;    // px
  double gain = 1;          // brightness factor
  cv::Point2d centre;       // rotation centre, px
  double scale = 1;         // the head toward (> 1) or away from (< 1) the camera, about `centre`
  // Maps a point of the rendered face to the frame: scale R (p - centre) + centre + t.
  cv::Matx23d matrix() const;
};

struct TakeSettings {
  double duration_s = 10;  // of the take: the brightness drifts from 1 to 1 - brightness_drift over it
  double brightness_drift = 0.10;
  double noise_sigma = 2.0;  // grey levels, per channel, Gaussian
  uint64_t seed = 1;
  // The head moving toward and away from the camera: the scale swings within
  // 1 +- scale_amplitude (0: always 1, the take as before).
  double scale_amplitude = 0;
};

// The pose at time t (s) for a face image of `size`: rotation drift 2.2 deg +
// jitter 0.5 deg, translation drift 7.5 px + jitter 1.5 px (both scaled with
// the height / 480), never over 3 deg and 10 px; the scale a slow swing of
// scale_amplitude (periods of 4.1 s and 1.7 s, weights 0.75 and 0.25).
CameraPose takePose(double t, cv::Size size, const TakeSettings& s);

// The camera's frame of a rendered face: warped by the pose (bilinear,
// edges replicated), times the gain, plus noise from a generator seeded by
// (seed, frame index): the same bytes on every run.
void cameraFrame(const cv::Mat& render, const CameraPose& pose, const TakeSettings& s, int64_t frame,
                 cv::Mat& out);

}  // namespace miketalk::synth
