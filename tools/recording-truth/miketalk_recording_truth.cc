// SPDX-License-Identifier: LGPL-2.1-or-later
// miketalk-recording-truth: a synthetic recording with known truth, and the
// measures of a model built from it (docs/recording.md, "Measured on ground truth").
//   render TIMELINE TRUTH.tsv [--fps N] [--size WxH] [--seed N] [--ideal]
//          [--expressions] [--scale F]
//       raw BGR frames of the synthetic subject reading TIMELINE (Festival's
//       phones, coarticulated by lib/timeline/coarticulation unless --ideal)
//       to stdout, with head motion, brightness drift and noise; TRUTH.tsv
//       holds every frame's pose and articulation. --expressions adds blinks,
//       a brow raise and glances at known times (take_expressions.h), --scale
//       the head moving toward and away from the camera by up to F (0.05:
//       +-5%); with either, TRUTH.tsv has four more columns (blink, brow,
//       gaze, scale). --still-camera PLATE.png: the camera stands still and
//       the head moves over the unmoved backdrop (neck, shoulders, wall;
//       SyntheticFace::renderMovedHead), and PLATE.png is the empty scene
//       (the backdrop, its own noise) for from-video --background; TRUTH.tsv
//       then starts with "# still-camera".
//   evaluate REPORT.json TRUTH.tsv MODEL [--size WxH] [--pairs N] [--timeline TIMELINE]
//       exemplar PSNR in the mouth box (against the ideal viseme, its frame's
//       true render, and the best frame of its own phones in TIMELINE),
//       registration error against the true head pose, and flow EPE against
//       the true correspondences beside the same flow method on clean
//       stills; JSON to stdout. --flicker FRAMES.bgr: also the flicker of
//       the still face in a sentence the model rendered (raw BGR frames of
//       the model's size; still_flicker.h).
#include <glib.h>
#include <json-glib/json-glib.h>
#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "common/data_dir.h"
#include "common/error.h"
#include "flow/flow_estimator.h"
#include "model/loaded_face_model.h"
#include "model/model_files.h"
#include "morph/pair_morph.h"
#include "phones/phone_map.h"
#include "recording/face_layout.h"
#include "synth/expression_set.h"
#include "synth/recorded_take.h"
#include "synth/synthetic_face.h"
#include "timeline/coarticulation.h"
#include "timeline/timeline_text.h"
#include "still_camera_truth.h"
#include "still_flicker.h"
#include "take_expressions.h"

using namespace miketalk;
using synth::Articulation;

namespace {

const char* kUsage =
    "miketalk-recording-truth render TIMELINE TRUTH.tsv [--fps N] [--size WxH] [--seed N] [--ideal] "
    "[--expressions] [--scale F] [--still-camera PLATE.png] > frames.bgr\n"
    "miketalk-recording-truth evaluate REPORT.json TRUTH.tsv MODEL [--size WxH] [--pairs N] [--timeline "
    "TIMELINE] [--flicker FRAMES.bgr]\n";

std::string readAll(const std::string& path, const char* what) {
  const std::vector<uint8_t> b = readModelFile(path, what);
  return std::string(b.begin(), b.end());
}

Articulation weighted(const std::vector<WeightedViseme>& w, const PhoneMap& map) {
  Articulation a;
  float* out = &a.jaw_open;
  for (const auto& x : w) {
    const Articulation& v = synth::visemeArticulation(map.visemes()[size_t(x.viseme)]);
    const float* in = &v.jaw_open;
    for (int k = 0; k < 9; ++k) out[k] += float(x.weight) * in[k];
  }
  return a;
}

struct TruthFrame {
  double t = 0;
  synth::CameraPose pose;
  Articulation a;
  bool extended = false;  // the line had the expression and scale columns
};

std::vector<TruthFrame> readTruth(const std::string& path) {
  std::istringstream in(readAll(path, "truth table"));
  std::string line;
  std::vector<TruthFrame> frames;
  while (std::getline(in, line)) {
    if (line.empty() || line[0] == '#') continue;
    std::istringstream f(line);
    int index;
    TruthFrame tf;
    float* a = &tf.a.jaw_open;
    f >> index >> tf.t >> tf.pose.rotation_deg >> tf.pose.tx >> tf.pose.ty >> tf.pose.gain >>
        tf.pose.centre.x >> tf.pose.centre.y;
    for (int k = 0; k < 9; ++k) f >> a[k];
    if (!f || index != int(frames.size())) throw Error("bad truth line", path + ": " + line);
    // Written by render --expressions or --scale: blink, brow, gaze, scale.
    if (f >> tf.a.blink >> tf.a.brow >> tf.a.gaze >> tf.pose.scale) tf.extended = true;
    frames.push_back(tf);
  }
  return frames;
}

int render(const std::string& timeline_path, const std::string& truth_path, double fps, cv::Size size,
           uint64_t seed, bool ideal, bool expressions, double scale, const std::string& still_plate) {
  const UtteranceTimeline tl = parseTimelineText(readAll(timeline_path, "timeline"), timeline_path);
  const PhoneMap map = PhoneMap::load(phoneMapPath("radio"));
  const DominanceTable table = DominanceTable::load(dominancePath("radio"), map);
  const Coarticulation coart(tl, map, table);
  synth::SyntheticFace face(size);
  synth::TakeSettings s;
  s.seed = seed;
  s.duration_s = double(tl.duration_ns()) * 1e-9;
  s.scale_amplitude = scale;
  if (expressions && s.duration_s < kExpressionTakeMinSeconds)
    throw Error("--expressions needs a take of at least 6.5 s (its last glance ends at 6.2 s)", timeline_path);
  if (!(scale >= 0 && scale <= 0.2)) throw Error("--scale must be 0..0.2", std::to_string(scale));
  const bool extended = expressions || scale > 0;
  const int frames = int(std::ceil(s.duration_s * fps));
  std::ofstream truth(truth_path);
  const bool still_camera = !still_plate.empty();
  // The camera's own motion is none: only the gain and the noise.
  auto stillPose = [](synth::CameraPose p) {
    p.rotation_deg = 0, p.tx = 0, p.ty = 0, p.scale = 1;
    return p;
  };
  if (still_camera) {
    truth << "# still-camera\n";
    cv::Mat back, plate;
    face.renderBackground(back);
    // Shot before the take (gain 1), with its own noise (frame index -1).
    synth::cameraFrame(back, stillPose(synth::takePose(0, size, s)), s, -1, plate);
    if (!cv::imwrite(still_plate, plate)) throw Error("cannot write the empty plate", still_plate);
  }
  truth << "# frame\ttime_s\trotation_deg\ttx\tty\tgain\tcentre_x\tcentre_y\tjaw_open\tlip_spread\trounding\t"
           "protrusion\tupper_lip_raise\tlower_lip_raise\tlower_lip_tuck\tteeth\ttongue"
        << (extended ? "\tblink\tbrow\tgaze\tscale\n" : "\n");
  truth.precision(10);
  cv::Mat img, frame;
  const int64_t half = int64_t(0.5e9 / fps);
  for (int k = 0; k < frames; ++k) {
    const double t = k / fps;
    const int64_t tn = int64_t(std::llround(t * 1e9));
    Articulation a = weighted(ideal ? coart.pairwiseAt(tn) : coart.atFrame(tn, half), map);
    if (expressions) takeExpressions(tn, a);
    const synth::CameraPose p = synth::takePose(t, size, s);
    if (still_camera) {
      face.renderMovedHead(a, p.matrix(), img);
      synth::cameraFrame(img, stillPose(p), s, k, frame);
    } else {
      face.render(a, img);
      synth::cameraFrame(img, p, s, k, frame);
    }
    if (std::fwrite(frame.data, 1, frame.total() * 3, stdout) != frame.total() * 3)
      throw Error("cannot write the frames to stdout");
    const float* v = &a.jaw_open;
    truth << k << '\t' << t << '\t' << p.rotation_deg << '\t' << p.tx << '\t' << p.ty << '\t' << p.gain
          << '\t' << p.centre.x << '\t' << p.centre.y;
    for (int j = 0; j < 9; ++j) truth << '\t' << v[j];
    if (extended) truth << '\t' << a.blink << '\t' << a.brow << '\t' << a.gaze << '\t' << p.scale;
    truth << '\n';
    if (isatty(STDERR_FILENO)) std::fprintf(stderr, "\rframe %d/%d", k + 1, frames);
  }
  if (isatty(STDERR_FILENO)) std::fputc('\n', stderr);
  return 0;
}

// ---- evaluate

double num(JsonArray* a, guint k) { return json_array_get_double_element(a, k); }

struct Exemplar {
  std::string viseme;
  int frame = 0;
  cv::Matx23d warp;
};

// An expression layer the report names (from-video --expressions).
struct ReportedLayer {
  std::string name;
  int frame = 0;
  std::vector<int> frames;
  cv::Matx23d warp;
};

double psnr(const cv::Mat& a, const cv::Mat& b) {
  const double mse = cv::norm(a, b, cv::NORM_L2SQR) / double(a.total() * a.channels());
  return mse <= 0 ? 99.0 : 10 * std::log10(255.0 * 255.0 / mse);
}

cv::Matx23d invert(const cv::Matx23d& m) {
  cv::Matx23d out;
  cv::invertAffineTransform(m, out);
  return out;
}

cv::Point2d apply(const cv::Matx23d& m, cv::Point2d p) {
  return {m(0, 0) * p.x + m(0, 1) * p.y + m(0, 2), m(1, 0) * p.x + m(1, 1) * p.y + m(1, 2)};
}

int evaluate(const std::string& report_path, const std::string& truth_path, const std::string& model_dir,
             cv::Size size, int max_pairs, const std::string& timeline_path, const std::string& flicker_raw) {
  const std::string text = readAll(report_path, "report");
  JsonParser* parser = json_parser_new();
  GError* err = nullptr;
  if (!json_parser_load_from_data(parser, text.data(), gssize(text.size()), &err))
    throw Error(std::string("the report is not JSON: ") + err->message, report_path);
  JsonObject* root = json_node_get_object(json_parser_get_root(parser));
  JsonObject* lo = json_object_get_object_member(root, "layout");
  FaceLayout l;
  JsonArray* src = json_object_get_array_member(lo, "source");
  l.source = cv::Rect2d(num(src, 0), num(src, 1), num(src, 2), num(src, 3));
  l.scale = json_object_get_double_member(lo, "scale");
  JsonArray* wk = json_object_get_array_member(lo, "working");
  l.working = cv::Size(int(num(wk, 0)), int(num(wk, 1)));
  JsonArray* cr = json_object_get_array_member(lo, "crop");
  l.crop = cv::Rect(int(num(cr, 0)), int(num(cr, 1)), int(num(cr, 2)), int(num(cr, 3)));
  JsonArray* mo = json_object_get_array_member(lo, "mouth");
  l.mouth = cv::Rect(int(num(mo, 0)), int(num(mo, 1)), int(num(mo, 2)), int(num(mo, 3)));
  if (json_object_has_member(lo, "speech")) {
    JsonArray* sp = json_object_get_array_member(lo, "speech");
    l.speech = cv::Rect(int(num(sp, 0)), int(num(sp, 1)), int(num(sp, 2)), int(num(sp, 3)));
  }
  const int ref = int(json_object_get_int_member(root, "reference_frame"));
  std::vector<Exemplar> ex;
  JsonArray* vs = json_object_get_array_member(root, "visemes");
  for (guint k = 0; k < json_array_get_length(vs); ++k) {
    JsonObject* v = json_array_get_object_element(vs, k);
    Exemplar e;
    e.viseme = json_object_get_string_member(v, "viseme");
    e.frame = int(json_object_get_int_member(v, "frame"));
    JsonArray* w = json_object_get_array_member(v, "warp_frame_px");
    for (int j = 0; j < 6; ++j) e.warp(j / 3, j % 3) = num(w, guint(j));
    ex.push_back(e);
  }
  std::vector<ReportedLayer> layers;
  if (json_object_has_member(root, "expressions")) {
    JsonArray* es = json_object_get_array_member(root, "expressions");
    for (guint k = 0; k < json_array_get_length(es); ++k) {
      JsonObject* e = json_array_get_object_element(es, k);
      if (json_object_get_int_member(e, "mask_pixels") == 0) continue;
      ReportedLayer x;
      x.name = json_object_get_string_member(e, "name");
      x.frame = int(json_object_get_int_member(e, "frame"));
      JsonArray* fr = json_object_get_array_member(e, "frames");
      for (guint j = 0; j < json_array_get_length(fr); ++j) x.frames.push_back(int(json_array_get_int_element(fr, j)));
      JsonArray* w = json_object_get_array_member(e, "warp_frame_px");
      for (int j = 0; j < 6; ++j) x.warp(j / 3, j % 3) = num(w, guint(j));
      layers.push_back(x);
    }
  }
  g_object_unref(parser);

  const std::vector<TruthFrame> truth = readTruth(truth_path);
  const bool still_camera = readAll(truth_path, "truth table").rfind("# still-camera\n", 0) == 0;
  synth::SyntheticFace face(size);
  const auto model = LoadedFaceModel::open(model_dir);
  if (model->size() != l.crop.size()) throw Error("the model's size is not the report's crop", model_dir);
  const synth::CameraPose& rp = truth.at(size_t(ref)).pose;
  const cv::Matx23d tr = rp.matrix(), tr_inv = invert(tr);

  // The clean still of a pose, in the model's geometry: rendered, moved to the
  // reference's pose and brightness (no noise), cut as the tool cuts.
  synth::TakeSettings clean;
  clean.noise_sigma = 0;
  // A still camera's take moves the head alone, over the unmoved backdrop.
  auto still = [&](const Articulation& a) {
    cv::Mat img, frame;
    if (still_camera) {
      face.renderMovedHead(a, tr, frame);
    } else {
      face.render(a, img);
      cv::warpAffine(img, frame, cv::Mat(tr), size, cv::INTER_LINEAR, cv::BORDER_REPLICATE);
    }
    frame.convertTo(frame, CV_8UC3, rp.gain);
    return l.working_image(frame)(l.crop).clone();
  };

  // Registration error: the estimated reference -> frame map against the
  // true one (T_frame T_ref^-1), over `box` (crop coordinates), frame pixels.
  auto registrationError = [&](const cv::Matx23d& warp, const synth::CameraPose& pose, cv::Rect box,
                               double* mean, double* max) {
    const cv::Matx23d tf_m = pose.matrix();
    double sum = 0;
    int n = 0;
    *max = 0;
    for (int y = box.y; y <= box.y + box.height; y += 4) {
      for (int x = box.x; x <= box.x + box.width; x += 4) {
        const cv::Point2d fp = l.toFrame({double(x + l.crop.x), double(y + l.crop.y)});
        const cv::Point2d est = apply(warp, fp), tru = apply(tf_m, apply(tr_inv, fp));
        const double d = std::hypot(est.x - tru.x, est.y - tru.y);
        sum += d, *max = std::max(*max, d), ++n;
      }
    }
    *mean = sum / n;
  };
  // The ceiling of the ideal-viseme measure: for each viseme, the frame of the
  // whole recording whose true mouth is nearest the ideal render (no noise, no
  // compression). With coarticulation no frame need show the ideal viseme.
  // Also the best frame inside the viseme's own phones (the true timeline's:
  // what a chooser that trusts the alignment can reach), and the chosen
  // frame's own noise-free truth (what the choice alone costs).
  std::vector<double> best_ideal(ex.size(), 0), best_own(ex.size(), 0), chosen_truth(ex.size(), 0);
  std::vector<int> best_frame(ex.size(), -1), best_own_frame(ex.size(), -1);
  {
    const PhoneMap map = PhoneMap::load(phoneMapPath("radio"));
    std::vector<std::vector<std::pair<double, double>>> spans(ex.size());  // s, per exemplar
    if (!timeline_path.empty()) {
      const UtteranceTimeline tl = parseTimelineText(readAll(timeline_path, "timeline"), timeline_path);
      for (const TimedPhone& ph : tl.phones) {
        const std::vector<int>* targets = map.targets(ph.name);
        if (targets == nullptr) continue;
        const double s0 = double(ph.start_ns) * 1e-9, d = double(ph.end_ns - ph.start_ns) * 1e-9;
        const double n = double(targets->size());
        for (size_t t = 0; t < targets->size(); ++t)
          for (size_t k = 0; k < ex.size(); ++k)
            if (map.visemeIndex(ex[k].viseme) == (*targets)[t])
              spans[k].push_back({s0 + d * double(t) / n, s0 + d * double(t + 1) / n});
      }
    }
    std::vector<cv::Mat> ideal_mouths;
    for (const Exemplar& e : ex) ideal_mouths.push_back(still(synth::visemeArticulation(e.viseme))(l.mouth));
    for (size_t f = 0; f < truth.size(); ++f) {
      const cv::Mat s = still(truth[f].a);
      for (size_t k = 0; k < ex.size(); ++k) {
        // Noise-free renders can be identical (99 dB); 50 dB keeps the means readable.
        const double p = std::min(50.0, psnr(s(l.mouth), ideal_mouths[k]));
        if (p > best_ideal[k]) best_ideal[k] = p, best_frame[k] = int(f);
        if (int(f) == ex[k].frame) chosen_truth[k] = p;
        for (const auto& [a, b] : spans[k])
          if (truth[f].t >= a && truth[f].t < b && p > best_own[k])
            best_own[k] = p, best_own_frame[k] = int(f);
      }
    }
  }

  std::printf("{\n  \"visemes\": [");
  double min_psnr_ideal = 1e9, min_psnr_true = 1e9, sum_ideal = 0, sum_true = 0, max_reg = 0, sum_reg = 0;
  double sum_image = 0, sum_best = 0, min_best = 1e9, sum_own = 0, min_own = 1e9, sum_chosen = 0,
         min_chosen = 1e9;
  std::vector<Articulation> actual;
  std::vector<cv::Mat> stills;
  for (size_t k = 0; k < ex.size(); ++k) {
    const Exemplar& e = ex[k];
    const int v = model->visemeIndex(e.viseme);
    const cv::Mat& img = model->image(v);
    const TruthFrame& tf = truth.at(size_t(e.frame));
    actual.push_back(tf.a);
    const cv::Mat ideal_still = still(synth::visemeArticulation(e.viseme));
    const cv::Mat true_still = still(tf.a);
    stills.push_back(true_still);
    const double p_ideal = psnr(img(l.mouth), ideal_still(l.mouth));
    const double p_true = psnr(img(l.mouth), true_still(l.mouth));
    // The whole image against its frame's truth: the morphs below start and
    // end on these images, so their noise bounds the morph measure.
    const double p_image = psnr(img, true_still);
    sum_image += p_image;
    // Registration error: the estimated reference -> frame map against the
    // true one (T_frame T_ref^-1), over the mouth box in frame pixels.
    double reg_mean = 0, reg_max = 0;
    registrationError(e.warp, tf.pose, l.mouth, &reg_mean, &reg_max);
    min_psnr_ideal = std::min(min_psnr_ideal, p_ideal), min_psnr_true = std::min(min_psnr_true, p_true);
    sum_ideal += p_ideal, sum_true += p_true, sum_reg += reg_mean, max_reg = std::max(max_reg, reg_max);
    std::printf(
        "%s\n    {\"viseme\": \"%s\", \"frame\": %d, \"psnr_mouth_vs_viseme\": %.3f, "
        "\"psnr_mouth_vs_true_pose\": %.3f, \"registration_error_mean_px\": %.4f, "
        "\"registration_error_max_px\": %.4f, \"psnr_frame_truth_vs_viseme\": %.3f, "
        "\"best_frame_vs_viseme\": %d, "
        "\"psnr_best_frame_vs_viseme\": %.3f, \"best_own_frame_vs_viseme\": %d, "
        "\"psnr_best_own_frame_vs_viseme\": %.3f}",
        k ? "," : "", e.viseme.c_str(), e.frame, p_ideal, p_true, reg_mean, reg_max, chosen_truth[k],
        best_frame[k], best_ideal[k], best_own_frame[k], best_own[k]);
    sum_best += best_ideal[k], min_best = std::min(min_best, best_ideal[k]);
    sum_own += best_own[k], min_own = std::min(min_own, best_own[k]);
    sum_chosen += chosen_truth[k], min_chosen = std::min(min_chosen, chosen_truth[k]);
  }
  // Expression layers: each against the subject's true render of the rest
  // exemplar's true mouth with that expression at full strength, over the
  // whole image and over the region the expression truly changes; beside it
  // the rest image itself (what the face shows without the layer); the
  // truth's strength over the frames the layer was made of; the
  // registration error at its peak frame over the changed region's box.
  std::printf("\n  ],\n");
  if (!layers.empty()) std::printf("  \"expressions\": [");
  double expr_psnr_min = 1e9, expr_region_min = 1e9, expr_reg_max = 0, expr_strength_min = 1e9;
  if (!layers.empty()) {
    if (!truth.at(0).extended)
      throw Error("the report has expression layers but the truth table has no expression columns", truth_path);
    const int rest_index = model->visemeIndex("#");
    size_t rest_k = 0;
    for (size_t k = 0; k < ex.size(); ++k)
      if (ex[k].viseme == "#") rest_k = k;
    Articulation rest = truth.at(size_t(ex[rest_k].frame)).a;
    rest.blink = rest.brow = rest.gaze = 0;
    for (size_t k = 0; k < layers.size(); ++k) {
      const ReportedLayer& e = layers[k];
      Articulation pose = rest;
      const Articulation full = synth::expressionPose(e.name);
      pose.blink = full.blink, pose.brow = full.brow, pose.gaze = full.gaze;
      const cv::Mat img = cv::imread(model_dir + "/expr-" + e.name + ".png");
      if (img.size() != l.crop.size())
        throw Error("the model has no expression image of the report's crop size", e.name);
      const cv::Mat truth_img = still(pose);
      cv::Mat region_full, moved, region;
      synth::changedRegion(face, rest, pose, region_full);
      cv::warpAffine(region_full, moved, cv::Mat(tr), size, cv::INTER_NEAREST, cv::BORDER_CONSTANT);
      region = l.working_image(moved)(l.crop) > 127;
      auto psnrIn = [&](const cv::Mat& a, const cv::Mat& b, const cv::Mat& m) {
        cv::Mat d;
        cv::absdiff(a, b, d);
        d.convertTo(d, CV_32FC3);
        d = d.mul(d);
        const cv::Scalar mean = cv::mean(d, m);
        const double mse = (mean[0] + mean[1] + mean[2]) / 3;
        return mse <= 0 ? 99.0 : 10 * std::log10(255.0 * 255.0 / mse);
      };
      const double p_all = psnr(img, truth_img), p_region = psnrIn(img, truth_img, region);
      const double p_rest = psnrIn(model->image(rest_index), truth_img, region);
      double lo = 1e9;
      for (int f : e.frames) {
        const Articulation& a = truth.at(size_t(f)).a;
        const double v = e.name == "blink"       ? a.blink
                         : e.name == "brow"      ? a.brow
                         : e.name == "gaze-left" ? -a.gaze
                                                 : a.gaze;
        lo = std::min(lo, v);
      }
      double reg_mean = 0, reg_max = 0;
      registrationError(e.warp, truth.at(size_t(e.frame)).pose, cv::boundingRect(region), &reg_mean, &reg_max);
      expr_psnr_min = std::min(expr_psnr_min, p_all), expr_region_min = std::min(expr_region_min, p_region);
      expr_reg_max = std::max(expr_reg_max, reg_max), expr_strength_min = std::min(expr_strength_min, lo);
      std::printf(
          "%s\n    {\"name\": \"%s\", \"frame\": %d, \"true_strength_min\": %.4f, \"psnr\": %.3f, "
          "\"psnr_region\": %.3f, \"psnr_region_rest_image\": %.3f, \"region_pixels\": %d, "
          "\"registration_error_mean_px\": %.4f, \"registration_error_max_px\": %.4f}",
          k ? "," : "", e.name.c_str(), e.frame, lo, p_all, p_region, p_rest, cv::countNonZero(region), reg_mean,
          reg_max);
    }
  }
  if (!layers.empty())
    std::printf("\n  ],\n"
                
        "  \"expression_psnr_min\": %.3f, \"expression_psnr_region_min\": %.3f, "
        "\"expression_registration_error_max_px\": %.4f, \"expression_true_strength_min\": %.4f,\n",
        expr_psnr_min, expr_region_min, expr_reg_max, expr_strength_min);
  const double nvis = double(ex.size());
  std::printf(
      "  \"psnr_mouth_vs_viseme_min\": %.3f, \"psnr_mouth_vs_viseme_mean\": %.3f,\n"
      "  \"psnr_mouth_vs_true_pose_min\": %.3f, \"psnr_mouth_vs_true_pose_mean\": %.3f,\n"
      "  \"registration_error_mean_px\": %.4f, \"registration_error_max_px\": %.4f,\n"
      "  \"psnr_best_frame_vs_viseme_min\": %.3f, \"psnr_best_frame_vs_viseme_mean\": %.3f,\n"
      "  \"psnr_best_own_frame_vs_viseme_min\": %.3f, \"psnr_best_own_frame_vs_viseme_mean\": %.3f,\n"
      "  \"psnr_frame_truth_vs_viseme_min\": %.3f, \"psnr_frame_truth_vs_viseme_mean\": %.3f,\n"
      "  \"psnr_image_vs_true_pose_mean\": %.3f,\n",
      min_psnr_ideal, sum_ideal / nvis, min_psnr_true, sum_true / nvis, sum_reg / nvis, max_reg, min_best,
      sum_best / nvis, min_own, sum_own / nvis, min_chosen, sum_chosen / nvis, sum_image / nvis);

  {
    // The end images against their truth over the pixels that do not move
    // with speech (stillPixels: where every exemplar's truth agrees) and over
    // the rest: where a clean still face can help, and where it cannot.
    const cv::Mat still_px = stillPixels(stills), moving_px = still_px == 0;
    auto psnrOver = [](const cv::Mat& a, const cv::Mat& b, const cv::Mat& m) {
      const double se = cv::norm(a, b, cv::NORM_L2SQR, m), n = 3.0 * cv::countNonZero(m);
      return se <= 0 ? 99.0 : 10 * std::log10(255.0 * 255.0 * n / se);
    };
    double sum_still = 0, sum_moving = 0;
    for (size_t k = 0; k < ex.size(); ++k) {
      const cv::Mat& img = model->image(model->visemeIndex(ex[k].viseme));
      sum_still += psnrOver(img, stills[k], still_px), sum_moving += psnrOver(img, stills[k], moving_px);
    }
    std::printf("  \"psnr_image_still_vs_true_pose_mean\": %.3f, \"psnr_image_moving_vs_true_pose_mean\": %.3f,\n",
                sum_still / double(ex.size()), sum_moving / double(ex.size()));
  }
  if (!flicker_raw.empty()) {
    const StillFlicker f = measureStillFlicker(flicker_raw, l.crop.size(), stillPixels(stills), l.speech);
    std::printf(
        "  \"flicker_frames\": %d, \"flicker_still_pixels\": %d, \"flicker_still_speech_pixels\": %d,\n"
        "  \"flicker_still\": %.4f, \"flicker_still_speech\": %.4f,\n",
        f.frames, f.still_pixels, f.still_speech_pixels, f.whole, f.speech);
  }

  // Flow EPE against the true correspondence between the exemplars' true poses.
  std::vector<std::pair<int, int>> pairs;
  for (size_t i = 0; i < ex.size(); ++i)
    for (size_t j = 0; j < ex.size(); ++j)
      if (i != j) pairs.push_back({int(i), int(j)});
  if (max_pairs > 0 && size_t(max_pairs) < pairs.size()) {
    std::vector<std::pair<int, int>> spread;
    for (int k = 0; k < max_pairs; ++k) spread.push_back(pairs[size_t(k) * pairs.size() / size_t(max_pairs)]);
    pairs = spread;
  }
  auto estimator = FlowEstimator::create(model->manifest().flow_method);
  double epe_model = 0, epe_clean = 0, epe_model_moving = 0, epe_clean_moving = 0, epe_model_mouth = 0,
         epe_clean_mouth = 0, epe_direct_mouth = 0, epe_direct = 0;
  size_t count = 0, count_moving = 0, count_mouth = 0;
  cv::Mat cflow, cvalid, mflow, sflow, dflow;
  for (const auto& [i, j] : pairs) {
    face.correspondence(actual[size_t(i)], actual[size_t(j)], cflow, cvalid);
    model->flow(model->visemeIndex(ex[size_t(i)].viseme), model->visemeIndex(ex[size_t(j)].viseme), mflow);
    estimator->compute(stills[size_t(i)], stills[size_t(j)], sflow);
    // The same method directly between the model's own images: what noise and
    // compression cost, without the concatenation.
    estimator->compute(model->image(model->visemeIndex(ex[size_t(i)].viseme)),
                       model->image(model->visemeIndex(ex[size_t(j)].viseme)), dflow);
    const cv::Matx22d r(tr(0, 0), tr(0, 1), tr(1, 0), tr(1, 1));
    for (int y = 0; y < mflow.rows; ++y) {
      for (int x = 0; x < mflow.cols; ++x) {
        const cv::Point2d fp = l.toFrame({double(x + l.crop.x), double(y + l.crop.y)});
        const cv::Point2d u = apply(tr_inv, fp);
        const int ux = int(std::lround(u.x)), uy = int(std::lround(u.y));
        if (ux < 1 || uy < 1 || ux >= size.width - 2 || uy >= size.height - 2) continue;
        if (cvalid.at<uint8_t>(uy, ux) == 0) continue;
        // Bilinear truth at u, turned by the reference pose and scaled to model pixels.
        const int x0 = int(std::floor(u.x)), y0 = int(std::floor(u.y));
        const double fx = u.x - x0, fy = u.y - y0;
        auto at = [&](int yy, int xx) { return cflow.at<cv::Vec2f>(yy, xx); };
        const cv::Vec2f f = at(y0, x0) * float((1 - fx) * (1 - fy)) + at(y0, x0 + 1) * float(fx * (1 - fy)) +
                            at(y0 + 1, x0) * float((1 - fx) * fy) + at(y0 + 1, x0 + 1) * float(fx * fy);
        const cv::Vec2d t = (r * cv::Vec2d(f[0], f[1])) * l.scale;
        const cv::Vec2f m = mflow.at<cv::Vec2f>(y, x), s = sflow.at<cv::Vec2f>(y, x);
        const double em = std::hypot(m[0] - t[0], m[1] - t[1]), es = std::hypot(s[0] - t[0], s[1] - t[1]);
        const cv::Vec2f dd = dflow.at<cv::Vec2f>(y, x);
        const double ed = std::hypot(dd[0] - t[0], dd[1] - t[1]);
        epe_model += em, epe_clean += es, epe_direct += ed, ++count;
        if (std::hypot(t[0], t[1]) > 0.5) epe_model_moving += em, epe_clean_moving += es, ++count_moving;
        if (l.mouth.contains(cv::Point(x, y)))
          epe_model_mouth += em, epe_clean_mouth += es, epe_direct_mouth += ed, ++count_mouth;
      }
    }
  }
  // Morph quality: the model's morph of each pair at alpha 0.25, 0.5, 0.75
  // against the true in-between (the still of lerp of the two true poses),
  // beside the same morph of the clean stills along their own flows (what a
  // model built from clean stills would show at this size).
  double psnr_model = 0, psnr_clean = 0, psnr_model_mouth = 0, psnr_clean_mouth = 0;
  int morphs = 0;
  {
    morph::MorphPair mp, cp;
    morph::MorphRenderer mr, cr;
    const morph::MorphOptions options;
    cv::Mat c01, c10, s01, s10, mo, co;
    for (const auto& [i, j] : pairs) {
      const int mi = model->visemeIndex(ex[size_t(i)].viseme), mj = model->visemeIndex(ex[size_t(j)].viseme);
      model->flow(mi, mj, c01);
      model->flow(mj, mi, c10);
      estimator->compute(stills[size_t(i)], stills[size_t(j)], s01);
      estimator->compute(stills[size_t(j)], stills[size_t(i)], s10);
      mp.prepare(model->image(mi), model->image(mj), c01, c10, options);
      cp.prepare(stills[size_t(i)], stills[size_t(j)], s01, s10, options);
      for (double alpha : {0.25, 0.5, 0.75}) {
        const cv::Mat truth_img = still(synth::lerp(actual[size_t(i)], actual[size_t(j)], float(alpha)));
        mr.render(mp, alpha, mo);
        cr.render(cp, alpha, co);
        psnr_model += psnr(mo, truth_img), psnr_clean += psnr(co, truth_img);
        psnr_model_mouth += psnr(mo(l.mouth), truth_img(l.mouth));
        psnr_clean_mouth += psnr(co(l.mouth), truth_img(l.mouth));
        ++morphs;
      }
    }
  }
  std::printf("  \"morph_psnr_model\": %.3f, \"morph_psnr_clean_stills\": %.3f, \"morph_psnr_model_mouth\": %.3f, "
              "\"morph_psnr_clean_stills_mouth\": %.3f,\n",
              psnr_model / morphs, psnr_clean / morphs, psnr_model_mouth / morphs, psnr_clean_mouth / morphs);
  // `miketalk-bench quality`'s own measure, in the model's geometry: the
  // model's morph of the ordered pairs (bench's order, spread as its --pairs
  // spreads them) at alpha 0.25, 0.5, 0.75 against the synthetic subject's
  // in-between of the two *ideal* visemes (SyntheticTruth::inBetween), moved
  // to the reference pose and cut as the tool cuts. The bench itself cannot
  // take a model from video (checkModelMatchesTruth: its images are not the
  // subject's renders, nor in its geometry); this is the figure to set beside
  // the default model's `miketalk-bench quality --pairs N`.
  {
    std::vector<std::pair<int, int>> bench_pairs;
    const int nv = int(model->visemes().size());
    for (int i = 0; i < nv; ++i)
      for (int j = 0; j < nv; ++j)
        if (i != j) bench_pairs.push_back({i, j});
    if (max_pairs > 0 && size_t(max_pairs) < bench_pairs.size()) {
      std::vector<std::pair<int, int>> spread;
      for (int k = 0; k < max_pairs; ++k)
        spread.push_back(bench_pairs[size_t(k) * bench_pairs.size() / size_t(max_pairs)]);
      bench_pairs = spread;
    }
    morph::MorphPair mp;
    morph::MorphRenderer mr;
    const morph::MorphOptions options;
    cv::Mat f01, f10, mo;
    double sum = 0, sum_mouth = 0, sum_ends = 0;
    int n = 0;
    for (const auto& [i, j] : bench_pairs) {
      model->flow(i, j, f01);
      model->flow(j, i, f10);
      mp.prepare(model->image(i), model->image(j), f01, f10, options);
      const Articulation a = synth::visemeArticulation(model->visemes()[size_t(i)]),
                         b = synth::visemeArticulation(model->visemes()[size_t(j)]);
      for (double alpha : {0.25, 0.5, 0.75}) {
        const cv::Mat ideal = still(synth::lerp(a, b, float(alpha)));
        mr.render(mp, alpha, mo);
        sum += psnr(mo, ideal), sum_mouth += psnr(mo(l.mouth), ideal(l.mouth));
        ++n;
      }
      sum_ends += psnr(model->image(i), still(a));
    }
    std::printf("  \"bench_quality_pairs\": %zu, \"bench_quality_morph_psnr\": %.3f, "
                "\"bench_quality_morph_psnr_mouth\": %.3f, \"bench_quality_end_image_psnr\": %.3f,\n",
                bench_pairs.size(), sum / n, sum_mouth / n, sum_ends / double(bench_pairs.size()));
  }
  if (still_camera && !model->expressions().head_mask.empty()) {
    StillCameraTruth st;
    st.face = &face;
    st.layout = l;
    st.reference_pose = tr;
    st.gain = rp.gain;
    st.reference = truth.at(size_t(ref)).a;
    std::vector<std::pair<std::string, Articulation>> mouths;
    for (const Exemplar& e : ex)
      if (e.viseme == "#" || e.viseme == "aa" || e.viseme == "oo")
        mouths.push_back({e.viseme, truth.at(size_t(e.frame)).a});
    printStillCameraMeasures(model, st, mouths);
  }
  std::printf(
      "  \"flow_pairs\": %zu, \"flow_epe_model\": %.4f, \"flow_epe_clean_stills\": %.4f,\n"
      "  \"flow_epe_model_moving\": %.4f, \"flow_epe_clean_stills_moving\": %.4f,\n"
      "  \"flow_epe_model_mouth\": %.4f, \"flow_epe_clean_stills_mouth\": %.4f,\n"
      "  \"flow_epe_direct_on_model_images\": %.4f, \"flow_epe_direct_on_model_images_mouth\": %.4f\n}\n",
      pairs.size(), epe_model / double(count), epe_clean / double(count),
      epe_model_moving / double(count_moving), epe_clean_moving / double(count_moving),
      epe_model_mouth / double(count_mouth), epe_clean_mouth / double(count_mouth),
      epe_direct / double(count), epe_direct_mouth / double(count_mouth));
  return 0;
}

cv::Size parseSize(const std::string& s) {
  int w = 0, h = 0;
  if (std::sscanf(s.c_str(), "%dx%d", &w, &h) != 2) throw Error("--size wants WIDTHxHEIGHT", s);
  return {w, h};
}

}  // namespace

int main(int argc, char** argv) {
  try {
    std::vector<std::string> pos;
    cv::Size size(synth::SyntheticFace::kDefaultWidth, synth::SyntheticFace::kDefaultHeight);
    double fps = 25;
    uint64_t seed = 1;
    int pairs = 0;
    bool ideal = false, expressions = false;
    double scale = 0;
    std::string timeline, still_plate, flicker;
    for (int i = 1; i < argc; ++i) {
      const std::string a = argv[i];
      auto value = [&]() -> std::string {
        if (i + 1 >= argc) throw Error("the option needs a value", a);
        return argv[++i];
      };
      if (a == "--size")
        size = parseSize(value());
      else if (a == "--fps")
        fps = std::stod(value());
      else if (a == "--seed")
        seed = std::stoull(value());
      else if (a == "--pairs")
        pairs = std::stoi(value());
      else if (a == "--ideal")
        ideal = true;
      else if (a == "--timeline")
        timeline = value();
      else if (a == "--flicker")
        flicker = value();
      else if (a == "--expressions")
        expressions = true;
      else if (a == "--scale")
        scale = std::stod(value());
      else if (a == "--still-camera")
        still_plate = value();
      else if (a == "-h" || a == "--help") {
        std::fputs(kUsage, stdout);
        return 0;
      } else if (a.size() > 1 && a[0] == '-')
        throw Error("unknown option; see --help", a);
      else
        pos.push_back(a);
    }
    if (pos.size() == 3 && pos[0] == "render")
      return render(pos[1], pos[2], fps, size, seed, ideal, expressions, scale, still_plate);
    if (pos.size() == 4 && pos[0] == "evaluate")
      return evaluate(pos[1], pos[2], pos[3], size, pairs, timeline, flicker);
    std::fputs(kUsage, stderr);
    return 2;
  } catch (const Error& e) {
    std::fprintf(stderr, "miketalk-recording-truth: %s\n", e.describe().c_str());
    return 1;
  }
}
