// SPDX-License-Identifier: LGPL-2.1-or-later
// miketalk-synth: images and ground truth of the synthetic default subject
// (docs/synthetic-subject.md).
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <ctime>
#include <cstdlib>
#include <string>
#include <vector>

#include <glib.h>
#include <opencv2/core/utility.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/video/tracking.hpp>

#include "common/error.h"
#include "synth/expression_set.h"
#include "synth/synthetic_face.h"

namespace {

using miketalk::Error;
namespace synth = miketalk::synth;

const char kUsage[] =
    "Usage: miketalk-synth [--size WxH] COMMAND ...\n"
    "Images and ground truth of the synthetic default subject.\n"
    "\n"
    "Commands:\n"
    "  visemes OUTDIR            one PNG per viseme, NN-<slug>.png, and OUTDIR/visemes.txt\n"
    "                            (lines '<viseme>\\t<filename>')\n"
    "  frames FROM TO N OUTDIR   N+1 frames at lerp(FROM, TO, k/N), k = 0..N, as NN.png\n"
    "  intermediates VISEMES_TXT N OUT_LIST\n"
    "                            for every unordered pair A, B of the visemes listed in\n"
    "                            VISEMES_TXT (as `visemes` writes it), the in-betweens\n"
    "                            lerp(A, B, k/N), k = 1..N-1, as frames/II-JJ/NN.png beside\n"
    "                            OUT_LIST, and OUT_LIST ('A\\tB\\tframes/II-JJ/NN.png' lines:\n"
    "                            the list `miketalk-model build --intermediates` reads)\n"
    "  contact-sheet OUT.png     the 16 visemes in a labelled grid\n"
    "  expressions OUTDIR        the expression layers for miketalk-model build --expressions:\n"
    "                            blink, brow, gaze-left, gaze-right (NAME.png, the rest face\n"
    "                            with the expression at full strength, and NAME-mask.png),\n"
    "                            head-mask.png (the head's matte) and background.png\n"
    "  truth FROM TO OUTDIR      true correspondence FROM -> TO: flow.flo (Middlebury .flo),\n"
    "                            valid.png (255 where the point is visible in both),\n"
    "                            from.png and to.png\n"
    "  bench [--json]            ms per render and per correspondence (all 16 visemes and\n"
    "                            16 pairs), single-threaded and with all threads\n"
    "  check-truth [--json]      for all 240 ordered viseme pairs: PSNR of the source image\n"
    "                            warped by the true flow against the target (valid pixels),\n"
    "                            valid fraction and largest true displacement\n"
    "\n"
    "FROM and TO are viseme names: p f t w ch k i e aa uh @@ oo u w-au o-ou #\n"
    "Options:\n"
    "  --size WxH   image size (even, height >= 240; default 384x480)\n"
    "  --json       bench, check-truth: print JSON\n"
    "  -h, --help   this text\n";

void makeDir(const std::string& dir) {
  if (g_mkdir_with_parents(dir.c_str(), 0755) != 0)
    throw Error("cannot create the output directory; check the path and its permissions", dir);
}

void writePng(const std::string& path, const cv::Mat& img) {
  bool ok = false;
  try {
    ok = cv::imwrite(path, img);
  } catch (const cv::Exception&) {
    ok = false;
  }
  if (!ok) throw Error("cannot write the image; check the directory exists and is writable", path);
}

std::string join(const std::string& dir, const std::string& name) {
  gchar* p = g_build_filename(dir.c_str(), name.c_str(), nullptr);
  std::string s(p);
  g_free(p);
  return s;
}

std::string twoDigits(int k, int width) {
  std::string s = std::to_string(k);
  while (static_cast<int>(s.size()) < width) s = "0" + s;
  return s;
}

int cmdVisemes(const synth::SyntheticFace& face, const std::string& outdir) {
  makeDir(outdir);
  std::string list;
  const auto& names = synth::visemeNames();
  cv::Mat img;
  for (size_t i = 0; i < names.size(); ++i) {
    std::string file = twoDigits(static_cast<int>(i), 2) + "-" + synth::visemeSlug(names[i]) + ".png";
    face.render(synth::visemeArticulation(names[i]), img);
    writePng(join(outdir, file), img);
    list += names[i] + "\t" + file + "\n";
  }
  GError* err = nullptr;
  std::string path = join(outdir, "visemes.txt");
  if (!g_file_set_contents(path.c_str(), list.c_str(), static_cast<gssize>(list.size()), &err)) {
    std::string msg = err ? err->message : "unknown error";
    g_clear_error(&err);
    throw Error("cannot write the viseme list (" + msg + ")", path);
  }
  std::printf("wrote %zu visemes and visemes.txt to %s\n", names.size(), outdir.c_str());
  return 0;
}

// Steps from rest to each expression: 3 in-between frames.
constexpr int kExpressionSteps = 4;

int cmdExpressions(const synth::SyntheticFace& face, const std::string& outdir) {
  makeDir(outdir);
  const synth::Articulation rest = synth::visemeArticulation("#");
  cv::Mat img, mask;
  for (const char* name : {"blink", "brow", "gaze-left", "gaze-right"}) {
    const synth::Articulation pose = synth::expressionPose(name);
    face.render(pose, img);
    writePng(join(outdir, std::string(name) + ".png"), img);
    synth::changedRegion(face, rest, pose, mask);
    writePng(join(outdir, std::string(name) + "-mask.png"), mask);
    // In-between frames from rest toward the expression, for the concatenated flow.
    for (int k = 1; k < kExpressionSteps; ++k) {
      face.render(synth::lerp(rest, pose, float(k) / kExpressionSteps), img);
      writePng(join(outdir, std::string(name) + "-" + std::to_string(k) + ".png"), img);
    }
  }
  face.headMatte(rest, mask);
  writePng(join(outdir, "head-mask.png"), mask);
  face.renderBackground(img);
  writePng(join(outdir, "background.png"), img);
  std::printf("wrote 4 expressions with masks, head-mask.png and background.png to %s\n", outdir.c_str());
  return 0;
}

int parseCount(const std::string& s) {
  char* end = nullptr;
  long n = std::strtol(s.c_str(), &end, 10);
  if (s.empty() || *end != '\0' || n < 1 || n > 9999)
    throw Error("N must be a whole number of steps between 1 and 9999", s);
  return static_cast<int>(n);
}

int cmdFrames(const synth::SyntheticFace& face, const std::string& from, const std::string& to,
              const std::string& count, const std::string& outdir) {
  const synth::Articulation& a = synth::visemeArticulation(from);
  const synth::Articulation& b = synth::visemeArticulation(to);
  int n = parseCount(count);
  makeDir(outdir);
  int width = n >= 100 ? static_cast<int>(std::to_string(n).size()) : 2;
  cv::Mat img;
  for (int k = 0; k <= n; ++k) {
    face.render(synth::lerp(a, b, static_cast<float>(k) / static_cast<float>(n)), img);
    writePng(join(outdir, twoDigits(k, width) + ".png"), img);
  }
  std::printf("wrote %d frames %s -> %s to %s\n", n + 1, from.c_str(), to.c_str(), outdir.c_str());
  return 0;
}

// One process for all pairs: building the subject (its textures) costs six
// renders, so a process per pair spent most of the default model's render time on it.
int cmdIntermediates(const synth::SyntheticFace& face, const std::string& visemes_txt,
                     const std::string& count, const std::string& out_list) {
  gchar* text = nullptr;
  GError* err = nullptr;
  if (!g_file_get_contents(visemes_txt.c_str(), &text, nullptr, &err)) {
    std::string msg = err ? err->message : "unknown error";
    g_clear_error(&err);
    throw Error("cannot read the viseme list (" + msg + "); write it with `miketalk-synth visemes DIR`",
                visemes_txt);
  }
  std::vector<std::string> names;
  gchar** lines = g_strsplit(text, "\n", -1);
  g_free(text);
  for (gchar** it = lines; *it != nullptr; ++it) {
    const std::string line(*it);
    if (!line.empty()) names.push_back(line.substr(0, line.find('\t')));
  }
  g_strfreev(lines);
  for (const auto& name : names) synth::visemeArticulation(name);  // an unknown name fails here, naming it
  const int n = parseCount(count);
  const int width = std::max<int>(2, static_cast<int>(std::to_string(n).size()));
  gchar* dir = g_path_get_dirname(out_list.c_str());
  const std::string out_dir(dir);
  g_free(dir);

  std::string list;
  cv::Mat img;
  for (size_t i = 0; i < names.size(); ++i) {
    for (size_t j = i + 1; j < names.size(); ++j) {
      const std::string pair_dir =
          "frames/" + twoDigits(static_cast<int>(i), 2) + "-" + twoDigits(static_cast<int>(j), 2);
      makeDir(join(out_dir, pair_dir));
      const synth::Articulation& a = synth::visemeArticulation(names[i]);
      const synth::Articulation& b = synth::visemeArticulation(names[j]);
      for (int k = 1; k < n; ++k) {
        const std::string file = pair_dir + "/" + twoDigits(k, width) + ".png";
        face.render(synth::lerp(a, b, static_cast<float>(k) / static_cast<float>(n)), img);
        writePng(join(out_dir, file), img);
        list += names[i] + "\t" + names[j] + "\t" + file + "\n";
      }
    }
  }
  if (!g_file_set_contents(out_list.c_str(), list.c_str(), static_cast<gssize>(list.size()), &err)) {
    std::string msg = err ? err->message : "unknown error";
    g_clear_error(&err);
    throw Error("cannot write the intermediates list (" + msg + ")", out_list);
  }
  std::printf("wrote %zu in-between frames of %zu visemes and %s\n",
              names.size() * (names.size() - 1) / 2 * (n - 1), names.size(), out_list.c_str());
  return 0;
}

int cmdContactSheet(const synth::SyntheticFace& face, const std::string& out) {
  // Each cell: the face from the brows to below the chin, scaled to 3/4.
  const cv::Size sz = face.size();
  const double s = sz.height / 480.0;
  cv::Rect crop(static_cast<int>(sz.width / 2 - 128 * s), static_cast<int>(130 * s),
                static_cast<int>(256 * s), static_cast<int>(320 * s));
  const cv::Size cell(192, 240);
  const int label_h = 26, cols = 4;
  const auto& names = synth::visemeNames();
  const int rows = static_cast<int>((names.size() + cols - 1) / cols);
  cv::Mat sheet(rows * (cell.height + label_h), cols * cell.width, CV_8UC3, cv::Scalar(40, 40, 40));
  cv::Mat img, small;
  for (size_t i = 0; i < names.size(); ++i) {
    face.render(synth::visemeArticulation(names[i]), img);
    cv::resize(img(crop), small, cell, 0, 0, cv::INTER_AREA);
    int cx = static_cast<int>(i % cols) * cell.width,
        cy = static_cast<int>(i / cols) * (cell.height + label_h);
    small.copyTo(sheet(cv::Rect(cx, cy + label_h, cell.width, cell.height)));
    std::string label = std::to_string(i) + "  " + names[i];
    cv::putText(sheet, label, cv::Point(cx + 8, cy + 19), cv::FONT_HERSHEY_SIMPLEX, 0.6,
                cv::Scalar(235, 235, 235), 1, cv::LINE_AA);
  }
  writePng(out, sheet);
  std::printf("wrote %s\n", out.c_str());
  return 0;
}

int cmdTruth(const synth::SyntheticFace& face, const std::string& from, const std::string& to,
             const std::string& outdir) {
  const synth::Articulation& a = synth::visemeArticulation(from);
  const synth::Articulation& b = synth::visemeArticulation(to);
  makeDir(outdir);
  cv::Mat flow, valid, img;
  face.correspondence(a, b, flow, valid);
  std::string flo = join(outdir, "flow.flo");
  if (!cv::writeOpticalFlow(flo, flow)) throw Error("cannot write the flow file", flo);
  writePng(join(outdir, "valid.png"), valid);
  face.render(a, img);
  writePng(join(outdir, "from.png"), img);
  face.render(b, img);
  writePng(join(outdir, "to.png"), img);
  std::printf("wrote flow.flo, valid.png (%d of %d pixels valid), from.png, to.png to %s\n",
              cv::countNonZero(valid), static_cast<int>(valid.total()), outdir.c_str());
  return 0;
}

int cmdBench(const cv::Size& size, bool json) {
  // Side by side in one run: construction (texture painting), render and
  // correspondence, with one thread and with OpenCV's default thread count.
  const int all = cv::getNumThreads();
  const auto& names = synth::visemeNames();
  struct Row {
    int threads;
    double construct_ms, render_ms, corr_ms;
    double construct_cpu, render_cpu, corr_cpu;  // process CPU time (all threads): robust to a busy machine
  };
  std::vector<Row> rows;
  for (int threads : {1, all}) {
    cv::setNumThreads(threads);
    int64 t0 = cv::getTickCount();
    std::clock_t c0 = std::clock();
    synth::SyntheticFace face(size);
    int64 t1 = cv::getTickCount();
    std::clock_t c1 = std::clock();
    cv::Mat img, flow, valid;
    for (const auto& n : names) face.render(synth::visemeArticulation(n), img);
    int64 t2 = cv::getTickCount();
    std::clock_t c2 = std::clock();
    for (size_t i = 0; i < names.size(); ++i)
      face.correspondence(synth::visemeArticulation(names[i]),
                          synth::visemeArticulation(names[(i + 5) % names.size()]), flow, valid);
    int64 t3 = cv::getTickCount();
    std::clock_t c3 = std::clock();
    const double ms = 1000.0 / cv::getTickFrequency(), cms = 1000.0 / CLOCKS_PER_SEC;
    const double n = static_cast<double>(names.size());
    rows.push_back({threads, (t1 - t0) * ms, (t2 - t1) * ms / n, (t3 - t2) * ms / n, (c1 - c0) * cms,
                    (c2 - c1) * cms / n, (c3 - c2) * cms / n});
  }
  cv::setNumThreads(all);
  if (json) {
    std::printf("{\"width\": %d, \"height\": %d, \"runs\": [", size.width, size.height);
    for (size_t i = 0; i < rows.size(); ++i)
      std::printf(
          "%s{\"threads\": %d, \"construct_ms\": %.1f, \"render_ms\": %.2f, \"correspondence_ms\": %.2f, "
          "\"construct_cpu_ms\": %.1f, \"render_cpu_ms\": %.2f, \"correspondence_cpu_ms\": %.2f}",
          i ? ", " : "", rows[i].threads, rows[i].construct_ms, rows[i].render_ms, rows[i].corr_ms,
          rows[i].construct_cpu, rows[i].render_cpu, rows[i].corr_cpu);
    std::printf("]}\n");
  } else {
    std::printf("synthetic face %dx%d\n", size.width, size.height);
    std::printf("wall ms (CPU ms of all threads in brackets)\n");
    std::printf("%8s %22s %20s %24s\n", "threads", "construct", "render", "correspondence");
    for (const auto& r : rows)
      std::printf("%8d %12.1f (%7.1f) %11.2f (%6.2f) %15.2f (%6.2f)\n", r.threads, r.construct_ms,
                  r.construct_cpu, r.render_ms, r.render_cpu, r.corr_ms, r.corr_cpu);
  }
  return 0;
}

// PSNR over the mask's pixels (all three channels).
double maskedPsnr(const cv::Mat& a, const cv::Mat& b, const cv::Mat& mask) {
  double se = 0;
  long n = 0;
  for (int y = 0; y < a.rows; ++y) {
    const auto* pa = a.ptr<cv::Vec3b>(y);
    const auto* pb = b.ptr<cv::Vec3b>(y);
    const auto* pm = mask.ptr<std::uint8_t>(y);
    for (int x = 0; x < a.cols; ++x) {
      if (!pm[x]) continue;
      for (int c = 0; c < 3; ++c) {
        double d = double(pa[x][c]) - double(pb[x][c]);
        se += d * d;
      }
      n += 3;
    }
  }
  if (n == 0) return 0;
  return se <= 0 ? 99.0 : 10 * std::log10(255.0 * 255.0 * n / se);
}

int cmdCheckTruth(const cv::Size& size, bool json) {
  // The ground truth checked against itself: the source viseme, backward-warped
  // (bilinear) by the true flow, should reproduce the target on valid pixels.
  synth::SyntheticFace face(size);
  const auto& names = synth::visemeNames();
  std::vector<cv::Mat> images(names.size());
  for (size_t i = 0; i < names.size(); ++i) face.render(synth::visemeArticulation(names[i]), images[i]);
  struct Pair {
    size_t from, to;
    double psnr, psnr_moving, valid_fraction, max_disp;
  };
  std::vector<Pair> pairs;
  cv::Mat flow, valid, map(size, CV_32FC2), warped, moving(size, CV_8U);
  for (size_t i = 0; i < names.size(); ++i) {
    for (size_t j = 0; j < names.size(); ++j) {
      if (i == j) continue;
      // Flow from the target back to the source: where each target pixel's point is in the source.
      face.correspondence(synth::visemeArticulation(names[j]), synth::visemeArticulation(names[i]), flow,
                          valid);
      double max_disp = 0;
      for (int y = 0; y < size.height; ++y)
        for (int x = 0; x < size.width; ++x) {
          cv::Vec2f f = flow.at<cv::Vec2f>(y, x);
          map.at<cv::Vec2f>(y, x) = cv::Vec2f(x + f[0], y + f[1]);
          double m = std::hypot(double(f[0]), double(f[1]));
          bool v = valid.at<std::uint8_t>(y, x) != 0;
          moving.at<std::uint8_t>(y, x) = v && m > 0.5 ? 255 : 0;
          if (v) max_disp = std::max(max_disp, m);
        }
      cv::remap(images[i], warped, map, cv::noArray(), cv::INTER_LINEAR, cv::BORDER_REPLICATE);
      pairs.push_back({i, j, maskedPsnr(warped, images[j], valid), maskedPsnr(warped, images[j], moving),
                       cv::countNonZero(valid) / double(valid.total()), max_disp});
    }
  }
  double sum = 0, lo = 1e9, hi = 0, vlo = 1, dmax = 0, msum = 0, mlo = 1e9;
  size_t worst = 0, mworst = 0;
  for (size_t k = 0; k < pairs.size(); ++k) {
    sum += pairs[k].psnr;
    msum += pairs[k].psnr_moving;
    if (pairs[k].psnr_moving < mlo) {
      mlo = pairs[k].psnr_moving;
      mworst = k;
    }
    if (pairs[k].psnr < lo) {
      lo = pairs[k].psnr;
      worst = k;
    }
    hi = std::max(hi, pairs[k].psnr);
    vlo = std::min(vlo, pairs[k].valid_fraction);
    dmax = std::max(dmax, pairs[k].max_disp);
  }
  const double mean = sum / pairs.size();
  if (json) {
    std::printf("{\"width\": %d, \"height\": %d, \"pairs\": [", size.width, size.height);
    for (size_t k = 0; k < pairs.size(); ++k)
      std::printf(
          "%s{\"from\": \"%s\", \"to\": \"%s\", \"psnr_db\": %.2f, \"psnr_moving_db\": %.2f, "
          "\"valid_fraction\": %.4f, \"max_displacement_px\": %.2f}",
          k ? ", " : "", names[pairs[k].from].c_str(), names[pairs[k].to].c_str(), pairs[k].psnr,
          pairs[k].psnr_moving, pairs[k].valid_fraction, pairs[k].max_disp);
    std::printf(
        "], \"psnr_db\": {\"min\": %.2f, \"mean\": %.2f, \"max\": %.2f}, \"psnr_moving_db\": {\"min\": %.2f, "
        "\"mean\": %.2f}, \"min_valid_fraction\": %.4f, \"max_displacement_px\": %.2f}\n",
        lo, mean, hi, mlo, msum / pairs.size(), vlo, dmax);
  } else {
    std::printf("true-flow backward warp of the source against the target, %zu ordered pairs, %dx%d\n",
                pairs.size(), size.width, size.height);
    std::printf("PSNR on valid pixels: min %.2f dB (%s -> %s), mean %.2f dB, max %.2f dB\n", lo,
                names[pairs[worst].from].c_str(), names[pairs[worst].to].c_str(), mean, hi);
    std::printf("PSNR on valid pixels that move (> 0.5 px): min %.2f dB (%s -> %s), mean %.2f dB\n", mlo,
                names[pairs[mworst].from].c_str(), names[pairs[mworst].to].c_str(), msum / pairs.size());
    std::printf("smallest valid fraction %.4f, largest true displacement %.2f px\n", vlo, dmax);
  }
  return 0;
}

cv::Size parseSize(const std::string& s) {
  int w = 0, h = 0;
  char extra = 0;
  if (std::sscanf(s.c_str(), "%dx%d%c", &w, &h, &extra) != 2 || w <= 0 || h <= 0)
    throw Error("--size wants WIDTHxHEIGHT, for example 384x480", s);
  return {w, h};
}

int run(std::vector<std::string> args) {
  cv::Size size(synth::SyntheticFace::kDefaultWidth, synth::SyntheticFace::kDefaultHeight);
  std::vector<std::string> pos;
  bool json = false;
  for (size_t i = 0; i < args.size(); ++i) {
    if (args[i] == "-h" || args[i] == "--help") {
      std::fputs(kUsage, stdout);
      return 0;
    }
    if (args[i] == "--size") {
      if (i + 1 >= args.size()) throw Error("--size needs a value, for example --size 384x480");
      size = parseSize(args[++i]);
    } else if (args[i] == "--json") {
      json = true;
    } else if (args[i].rfind("--size=", 0) == 0) {
      size = parseSize(args[i].substr(7));
    } else if (args[i].size() > 1 && args[i][0] == '-' && args[i] != "-") {
      throw Error("unknown option; see miketalk-synth --help", args[i]);
    } else {
      pos.push_back(args[i]);
    }
  }
  if (pos.empty()) throw Error("no command given; see miketalk-synth --help");
  const std::string& cmd = pos[0];
  auto want = [&](size_t n, const char* form) {
    if (pos.size() != n + 1) throw Error(std::string("usage: miketalk-synth ") + form, cmd);
  };
  if (cmd == "visemes") {
    want(1, "visemes OUTDIR");
    synth::SyntheticFace face(size);
    return cmdVisemes(face, pos[1]);
  }
  if (cmd == "frames") {
    want(4, "frames FROM TO N OUTDIR");
    synth::visemeArticulation(pos[1]);
    synth::visemeArticulation(pos[2]);
    parseCount(pos[3]);
    synth::SyntheticFace face(size);
    return cmdFrames(face, pos[1], pos[2], pos[3], pos[4]);
  }
  if (cmd == "intermediates") {
    want(3, "intermediates VISEMES_TXT N OUT_LIST");
    parseCount(pos[2]);
    synth::SyntheticFace face(size);
    return cmdIntermediates(face, pos[1], pos[2], pos[3]);
  }
  if (cmd == "contact-sheet") {
    want(1, "contact-sheet OUT.png");
    synth::SyntheticFace face(size);
    return cmdContactSheet(face, pos[1]);
  }
  if (cmd == "expressions") {
    want(1, "expressions OUTDIR");
    synth::SyntheticFace face(size);
    return cmdExpressions(face, pos[1]);
  }
  if (cmd == "truth") {
    want(3, "truth FROM TO OUTDIR");
    synth::visemeArticulation(pos[1]);
    synth::visemeArticulation(pos[2]);
    synth::SyntheticFace face(size);
    return cmdTruth(face, pos[1], pos[2], pos[3]);
  }
  if (cmd == "bench") {
    want(0, "bench [--json]");
    return cmdBench(size, json);
  }
  if (cmd == "check-truth") {
    want(0, "check-truth [--json]");
    return cmdCheckTruth(size, json);
  }
  throw Error(
      "unknown command; the commands are visemes, frames, intermediates, contact-sheet, expressions, truth, bench and "
      "check-truth "
      "(see --help)",
      cmd);
}

}  // namespace

int main(int argc, char** argv) {
  try {
    return run(std::vector<std::string>(argv + 1, argv + argc));
  } catch (const Error& e) {
    std::fprintf(stderr, "miketalk-synth: %s\n", e.describe().c_str());
    return 1;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "miketalk-synth: %s\n", e.what());
    return 1;
  }
}
