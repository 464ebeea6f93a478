// SPDX-License-Identifier: LGPL-2.1-or-later
#include "from_video_expressions.h"

#include <cstdio>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>

#include "common/error.h"
#include "recording/expression_layer.h"
#include "recording/static_plate.h"

namespace miketalk {

std::optional<double> ExpressionOptions::mark(const std::string& name) const {
  const double v = name == "blink"        ? blink
                   : name == "brow"       ? brow
                   : name == "gaze-left"  ? gaze_left
                   : name == "gaze-right" ? gaze_right
                                          : -1;
  if (v < 0) return std::nullopt;
  return v;
}

std::vector<GOptionEntry> expressionOptionEntries(ExpressionOptions& o) {
  return {
      {"expressions", 0, 0, G_OPTION_ARG_NONE, &o.find,
       "also build the expression layers (blink, brows raised, gaze left and right) from the frames that "
       "show "
       "them, found in the recording (docs/recording.md, Expressions); a switch: the layers go into the "
       "model in OUTDIR (unlike build's --expressions, which takes the folder of layer images)",
       nullptr},
      {"blink", 0, 0, G_OPTION_ARG_DOUBLE, &o.blink,
       "the blink layer from the blink within 0.4 s of this time (seconds into the recording); implies "
       "--expressions",
       "S"},
      {"brow", 0, 0, G_OPTION_ARG_DOUBLE, &o.brow,
       "the raised-brows layer from the raise within 0.4 s of this time (seconds); implies --expressions",
       "S"},
      {"gaze-left", 0, 0, G_OPTION_ARG_DOUBLE, &o.gaze_left,
       "the gaze-left layer (irises to the image's left) from the glance within 0.4 s of this time "
       "(seconds); "
       "implies --expressions",
       "S"},
      {"gaze-right", 0, 0, G_OPTION_ARG_DOUBLE, &o.gaze_right,
       "the gaze-right layer from the glance within 0.4 s of this time (seconds); implies --expressions",
       "S"},
  };
}

std::string RecordingExpressions::bandPng(int index) const {
  char name[64];
  std::snprintf(name, sizeof name, "/band-%06d.png", index);
  return dir_ + name;
}

void RecordingExpressions::addFrame(int index, const cv::Mat& registered, const HeadRegistration& reg) {
  // PNG's fastest compression: lossless, read back once.
  if (!cv::imwrite(bandPng(index), expressionBand(registered, regions_), {cv::IMWRITE_PNG_COMPRESSION, 1}))
    throw Error("cannot write a frame into the work folder; is the disk full?", dir_);
  regs_[index] = reg;
}

void RecordingExpressions::choose(const cv::Mat& plate, const std::function<void(const std::string&)>& warn) {
  if (regs_.empty()) return;
  const ExpressionMeter meter(expressionBand(plate, regions_), regions_);
  const int last = regs_.rbegin()->first;
  std::vector<ExpressionSample> samples(size_t(last) + 1);
  ExpressionSearch search;
  search.fps = fps_;
  // Frames ECC could not register are no evidence of anything.
  for (const auto& [f, reg] : regs_) {
    if (!reg.converged) continue;
    const cv::Mat band = cv::imread(bandPng(f), cv::IMREAD_GRAYSCALE);
    if (band.empty())
      throw Error("cannot read a registered frame back from the work folder; was it removed?", bandPng(f));
    samples[size_t(f)] = meter.measure(band);
    search.usable.push_back(f);
  }
  for (const auto& name : expressionNames()) {
    const std::optional<double> mark = options_.mark(name);
    if (!options_.find && !mark) continue;
    std::string why;
    const auto e = findExpression(name, samples, search, mark, &why);
    if (e) {
      found_.push_back(*e);
      continue;
    }
    if (mark) {
      char b[96];
      std::snprintf(b, sizeof b, "--%s %.2f", name.c_str(), *mark);
      throw Error("no " + name + " within 0.4 s of the time given: " + why +
                      "; give the time (seconds into the recording) where it is at its strongest",
                  b);
    }
    warn("no " + name + " found in the recording (" + why + "); the model has no " + name +
         " layer. Record one (docs/recording.md, Expressions) or mark its time with --" + name + " SECONDS");
  }
}

size_t RecordingExpressions::writeLayers(const std::string& recording, const std::string& dir,
                                         const cv::Mat& rest, const cv::Mat& plate, const FaceLayout& layout,
                                         const HeadRegistrar& registrar) {
  if (found_.empty()) return 0;
  std::set<int> needed;
  for (const auto& e : found_) needed.insert(e.frames.begin(), e.frames.end());
  // Their frames again, warped by the registration the first pass found.
  std::map<int, cv::Mat> images;
  cv::VideoCapture cap;
  if (!cap.open(recording, cv::CAP_FFMPEG))
    throw Error("OpenCV cannot read the recording's video", recording);
  cap.set(cv::CAP_PROP_ORIENTATION_AUTO, 1);
  cv::Mat frame;
  for (int i = 0; i <= *needed.rbegin() && cap.read(frame); ++i) {
    if (needed.count(i)) images[i] = registrar.registered(layout.working_image(frame), regs_.at(i));
  }
  size_t written = 0;
  for (const auto& e : found_) {
    std::vector<cv::Mat> peak;
    for (int f : e.frames)
      if (images.count(f)) peak.push_back(images[f]);
    if (peak.empty()) throw Error("the recording ended before the frames of '" + e.name + "'", recording);
    const ExpressionLayer layer = expressionLayer(peak, plate, rest, regions_, layout.speech);
    ReportedExpression r;
    r.name = e.name;
    r.peak = e.peak;
    r.time_s = e.peak / fps_;
    r.frames = e.frames;
    r.strength = e.strength;
    r.marked = e.marked;
    r.reg = regs_.at(e.peak);
    r.warp_frame_px = toFramePixels(r.reg.warp, layout);
    r.mask_pixels = cv::countNonZero(layer.mask);
    r.mask_box = cv::boundingRect(layer.mask);
    r.image = layer.image;
    if (r.mask_pixels == 0) {
      // Nothing differs enough from the still face: no layer (the builder refuses an empty mask).
      reported_.push_back(r);
      continue;
    }
    if (!cv::imwrite(dir + "/" + e.name + ".png", layer.image) ||
        !cv::imwrite(dir + "/" + e.name + "-mask.png", layer.mask))
      throw Error("cannot write an expression layer into the work folder; is the disk full?", dir);
    reported_.push_back(r);
    ++written;
  }
  return written;
}

}  // namespace miketalk
