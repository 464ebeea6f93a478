// SPDX-License-Identifier: LGPL-2.1-or-later
// from-video's expression layers (docs/recording.md, "Expressions"): with
// --expressions, or a time marked with --blink, --brow, --gaze-left or
// --gaze-right, every frame is registered and its eyes and brows measured
// against the still face; the frames of a blink, raised brows and a glance to
// each side are found (or taken near the marks), and their layers written as
// `miketalk-model build --expressions` reads them.
#pragma once

#include <glib.h>

#include <functional>
#include <map>
#include <optional>
#include <set>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "recording/expression_finder.h"
#include "recording/face_layout.h"
#include "recording/head_registration.h"
#include "recording_report.h"

namespace miketalk {

struct ExpressionOptions {
  gboolean find = FALSE;
  // Marks, seconds into the recording; negative: not given.
  gdouble blink = -1, brow = -1, gaze_left = -1, gaze_right = -1;
  bool any() const { return find || blink >= 0 || brow >= 0 || gaze_left >= 0 || gaze_right >= 0; }
  std::optional<double> mark(const std::string& name) const;
};

// The option entries (they write into `o`); end with no terminator.
std::vector<GOptionEntry> expressionOptionEntries(ExpressionOptions& o);

class RecordingExpressions {
 public:
  RecordingExpressions(const ExpressionOptions& options, double fps) : options_(options), fps_(fps) {}
  bool enabled() const { return options_.any(); }

  // Where the eyes and brows are (found on the reference), and the folder
  // the frames' bands are kept in until choose() (the run's work folder).
  void start(const EyeRegions& regions, const std::string& dir) { regions_ = regions, dir_ = dir; }
  // Every registered frame, in order. Its band goes to a file, not into
  // memory: every frame of a take has one, and memory would grow with the
  // take's length (docs/recording.md, "Memory").
  void addFrame(int index, const cv::Mat& registered, const HeadRegistration& reg);
  // After the still face: which frames show each expression. A marked one that
  // is not there throws miketalk::Error; one only looked for is reported by
  // `warn` and left out.
  void choose(const cv::Mat& plate, const std::function<void(const std::string&)>& warn);
  // Writes NAME.png and NAME-mask.png into `dir` for each one chosen,
  // their frames registered again from `recording`; returns how many.
  size_t writeLayers(const std::string& recording, const std::string& dir, const cv::Mat& rest,
                     const cv::Mat& plate, const FaceLayout& layout, const HeadRegistrar& registrar);
  const std::vector<ReportedExpression>& reported() const { return reported_; }
  const EyeRegions& regions() const { return regions_; }

 private:
  ExpressionOptions options_;
  double fps_;
  EyeRegions regions_;
  std::string bandPng(int index) const;  // a registered frame's grey eye-and-brow band
  std::string dir_;
  std::map<int, HeadRegistration> regs_;  // every registered frame's
  std::vector<FoundExpression> found_;
  std::vector<ReportedExpression> reported_;
};

}  // namespace miketalk
