// SPDX-License-Identifier: LGPL-2.1-or-later
#include "synth/recorded_take.h"

#include <algorithm>
#include <cmath>

#include <opencv2/imgproc.hpp>

namespace miketalk::synth {

cv::Matx23d CameraPose::matrix() const {
  const double a = rotation_deg * CV_PI / 180, c = scale * std::cos(a), s = scale * std::sin(a);
  // On screen (y down) a counter-clockwise turn is x' = c x + s y, y' = -s x + c y.
  return cv::Matx23d(c, s, centre.x - c * centre.x - s * centre.y + tx, -s, c,
                     centre.y + s * centre.x - c * centre.y + ty);
}

CameraPose takePose(double t, cv::Size size, const TakeSettings& s) {
  const double k = size.height / 480.0;
  const double ph = double(s.seed % 97) * 0.37;  // the seed shifts the phases
  const double tau = 2 * CV_PI;
  CameraPose p;
  p.centre = cv::Point2d(size.width / 2.0, size.height * 0.6);
  // Slow drift (periods of several seconds) plus jitter (a few Hz, small).
  p.rotation_deg = 2.2 * std::sin(tau * t / 6.1 + ph) + 0.5 * std::sin(tau * 3.7 * t + 2 * ph);
  p.tx = k * (6.0 * std::sin(tau * t / 5.3 + 1 + ph) + 1.5 * std::sin(tau * 0.45 * t) +
              1.0 * std::sin(tau * 4.3 * t + ph) + 0.5 * std::sin(tau * 7.9 * t));
  p.ty = k * (4.5 * std::sin(tau * t / 7.7 + 2 + ph) + 2.0 * std::sin(tau * 0.31 * t + ph) +
              1.0 * std::sin(tau * 3.1 * t + 3 * ph) + 0.5 * std::sin(tau * 6.7 * t + 1));
  const double u = s.duration_s > 0 ? std::clamp(t / s.duration_s, 0.0, 1.0) : 0;
  p.gain = 1 - s.brightness_drift * u;
  if (s.scale_amplitude != 0)
    p.scale = 1 + s.scale_amplitude * (0.75 * std::sin(tau * t / 4.1 + 0.5 + ph) + 0.25 * std::sin(tau * t / 1.7 + ph));
  return p;
}

void cameraFrame(const cv::Mat& render, const CameraPose& pose, const TakeSettings& s, int64_t frame,
                 cv::Mat& out) {
  cv::Mat warped;
  cv::warpAffine(render, warped, cv::Mat(pose.matrix()), render.size(), cv::INTER_LINEAR,
                 cv::BORDER_REPLICATE);
  cv::Mat f;
  warped.convertTo(f, CV_32FC3, pose.gain);
  cv::Mat noise(f.size(), CV_32FC3);
  cv::RNG rng(s.seed * 1000003ULL + uint64_t(frame));
  rng.fill(noise, cv::RNG::NORMAL, 0.0, s.noise_sigma);
  f += noise;
  f.convertTo(out, CV_8UC3);  // rounds and saturates
}

}  // namespace miketalk::synth
