// SPDX-License-Identifier: LGPL-2.1-or-later
// Head stabilisation (docs/recording.md): every working image is registered to
// one reference on the stable part of the face (eyes, brows, nose, forehead;
// the mouth and jaw move with speech and are left out) with a rigid motion or
// a similarity (rotation, scale and translation: the head also comes closer
// to the camera and goes back) estimated by OpenCV's ECC, coarse to fine
// after a phase-correlation start, then resampled; each colour channel's gain
// is normalised to the reference on the same region.
#pragma once

#include <vector>

#include <opencv2/core.hpp>

#include "recording/face_layout.h"

namespace miketalk {

struct HeadRegistration {
  // Maps reference working coordinates to the frame's: frame(w(p)) ~ reference(p).
  cv::Matx23d warp = cv::Matx23d(1, 0, 0, 0, 1, 0);
  cv::Vec3d gain = cv::Vec3d(1, 1, 1);  // per B, G, R: applied to the frame
  double residual = 0;  // RMS grey-level difference to the reference on the stable region, after both
  double ecc = 0;       // ECC's correlation coefficient (1 = identical up to gain and offset)
  // Share of the stable region left out as changed (a blink, a glance, raised
  // brows): the residual and the final estimate are over the rest.
  double outlier_fraction = 0;
  bool converged = false;
};

struct RegistrationSettings {
  // Off: rigid ECC on the whole stable region (phase-correlation start, half
  // then full resolution), as before expressions and scale. On: the eyes and
  // brows (`moving`) left out of the first estimate, the parts that changed
  // left out of the refinement, the previous frame's warp as a second start
  // (for recordings with blinks, glances and raised brows; docs/recording.md).
  bool robust = false;
  // A similarity (the head toward and away from the camera) instead of a
  // rigid motion; only with `robust`. Off by default: on a take without scale
  // changes the extra freedom costs accuracy (measured: mean error over the
  // mouth box 0.035 px rigid, 0.135 px with it).
  bool scale = false;
};

class HeadRegistrar {
 public:
  // `moving`: parts of the stable region that move by themselves (the eyes
  // and brows, working coordinates), left out of the first estimate when robust.
  HeadRegistrar(const cv::Mat& reference_working, const FaceLayout& layout,
                const RegistrationSettings& settings = {}, const std::vector<cv::Rect>& moving = {});

  // `near`: the registration of a frame shortly before (its warp is the
  // start, when robust), or none.
  HeadRegistration estimate(const cv::Mat& working, const HeadRegistration* near = nullptr) const;

  // The model image of a working image: the layout's crop of the frame
  // resampled through the warp, gains applied.
  cv::Mat registered(const cv::Mat& working, const HeadRegistration& r) const;

 private:
  HeadRegistration estimateRigid(const cv::Mat& working) const;
  // The start of both estimates: phase correlation of the stable region
  // (Hann window) for the translation, robust to the 10+ px a head moves
  // between takes where ECC alone could settle in a wrong basin, then rigid
  // ECC at half resolution (CV_32F 2x3, full-resolution coordinates). `rho`:
  // ECC's correlation there.
  cv::Mat startWarp(const cv::Mat& grey, double* rho) const;
  // `warp32` (CV_32F 2x3) into r.warp, and the gains and residual on the
  // stable region of the registered working image: the gains over `mask`
  // less the eyes and brows (the first estimate's region), the residual over
  // `mask`; `mask` empty: both over the whole stable region (the rigid
  // estimate). `shown`: the registered grey of the stable region, gain applied.
  void measure(const cv::Mat& working, const cv::Mat& warp32, const cv::Mat& mask, HeadRegistration& r,
               cv::Mat* shown) const;

  FaceLayout layout_;
  RegistrationSettings settings_;
  cv::Mat ref_grey_, ref_half_;  // CV_32F
  cv::Mat ref_lo_, ref_hi_;      // the reference under a half-pixel shift, least and greatest (CV_32F)
  cv::Mat mask_, first_mask_, mask_half_;
  cv::Scalar ref_mean_;
  cv::Mat ref_bgr_;  // the reference working image (CV_8UC3): its means over the gains' regions
};

// The warp in frame pixel coordinates (reference frame -> this frame).
cv::Matx23d toFramePixels(const cv::Matx23d& working_warp, const FaceLayout& layout);

}  // namespace miketalk
