// SPDX-License-Identifier: LGPL-2.1-or-later
// from-video's report: PREFIX.json (which frame became which viseme, its time,
// registration and candidate counts, the face layout) and PREFIX.png (a
// contact sheet of the 16 chosen images, each labelled).
#pragma once

#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "recording/face_layout.h"
#include "recording/head_registration.h"

namespace miketalk {

struct ReportedViseme {
  std::string viseme, phone;
  int frame = 0;
  double time_s = 0;
  int candidates = 0, usable = 0;
  int averaged = 0;  // frames showing the same mouth averaged into the image
  HeadRegistration reg;
  cv::Matx23d warp_frame_px;  // reference frame -> this frame, frame pixels
  cv::Mat image;              // the model image (for the contact sheet)
};

// An expression layer from the recording (tools/model/from_video_expressions.h).
struct ReportedExpression {
  std::string name;
  int peak = 0;  // the frame where it is strongest
  double time_s = 0;
  std::vector<int> frames;  // the frames at full strength whose median is the layer
  double strength = 0;      // blink: the eyes' mean change (grey levels); others: px of the shift
  bool marked = false;      // near a time the user gave
  HeadRegistration reg;     // the peak frame's
  cv::Matx23d warp_frame_px;
  cv::Rect mask_box;
  int mask_pixels = 0;  // 0: nothing changed enough, no layer
  cv::Mat image;        // the expression image (for the contact sheet)
};

struct ReportedTransition {
  std::string from, to;
  std::vector<int> frames;
};

// One phone of the alignment (so a user can check where the aligner put it).
struct ReportedPhone {
  std::string name;
  double start_s = 0, end_s = 0;
};

struct RecordingReport {
  std::string recording;
  double fps = 0, audio_seconds = 0;
  int frames = 0, rotation = 0, reference_frame = 0;
  cv::Size frame_size;
  FaceLayout layout;
  std::vector<ReportedViseme> visemes;
  std::vector<ReportedTransition> transitions;
  std::vector<ReportedPhone> phones;
  std::vector<ReportedExpression> expressions;
  bool expression_regions_found = false;  // the eye cascade placed the eyes (else face proportions)
  size_t concatenated = 0;
  long peak_rss_kb = 0;
  // --background: the head mask's pixels (over half coverage), the share of the frame that differs from
  // the empty scene; -1: no head mask.
  int head_mask_pixels = -1;
  double background_differing_share = 0;
};

// Throws miketalk::Error naming the file it cannot write.
void writeRecordingReport(const RecordingReport& report, const std::string& prefix);

}  // namespace miketalk
