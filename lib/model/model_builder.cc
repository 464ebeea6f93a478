// SPDX-License-Identifier: LGPL-2.1-or-later
#include "model/model_builder.h"

#include <glib.h>
#include <glib/gstdio.h>

#include <algorithm>
#include <atomic>
#include <cstdio>
#include <map>
#include <mutex>
#include <set>
#include <thread>

#include <opencv2/core/utility.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "common/error.h"
#include "flow/flow_metrics.h"
#include "model/expression_layers.h"
#include "model/model_files.h"

namespace miketalk {
namespace {

std::string folderOf(const std::string& path) {
  gchar* d = g_path_get_dirname(path.c_str());
  std::string s = d;
  g_free(d);
  return s;
}

std::string baseName(const std::string& path) {
  gchar* b = g_path_get_basename(path.c_str());
  std::string s = b;
  g_free(b);
  return s;
}

std::string relativeTo(const std::string& folder, const std::string& file) {
  if (g_path_is_absolute(file.c_str())) return file;
  return folder + G_DIR_SEPARATOR_S + file;
}

// Lines of a tab-separated list, numbered from 1, empty lines dropped.
std::vector<std::pair<int, std::vector<std::string>>> readTabList(const std::string& path, const char* what) {
  const std::vector<uint8_t> bytes = readModelFile(path, what);
  std::vector<std::pair<int, std::vector<std::string>>> lines;
  std::string text(bytes.begin(), bytes.end());
  int number = 0;
  size_t start = 0;
  while (start <= text.size()) {
    size_t end = text.find('\n', start);
    if (end == std::string::npos) end = text.size();
    std::string line = text.substr(start, end - start);
    ++number;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    if (!line.empty()) {
      std::vector<std::string> fields;
      size_t f = 0;
      for (;;) {
        size_t tab = line.find('\t', f);
        fields.push_back(line.substr(f, tab == std::string::npos ? std::string::npos : tab - f));
        if (tab == std::string::npos) break;
        f = tab + 1;
      }
      lines.push_back({number, fields});
    }
    start = end + 1;
  }
  return lines;
}

// Reads and decodes an input image; `what` names it in messages.
cv::Mat readInputImage(const std::string& path, const std::string& what) {
  const std::vector<uint8_t> bytes = readModelFile(path, what);
  cv::Mat image = cv::imdecode(bytes, cv::IMREAD_COLOR);
  if (image.empty())
    throw Error("cannot decode the " + what + "; give a PNG (or another image OpenCV reads)", path);
  return image;
}

std::string sizeText(cv::Size s) { return std::to_string(s.width) + "x" + std::to_string(s.height); }

// One expression of the input folder, checked.
struct ExpressionInput {
  std::string name;
  std::string image_path, mask_path;
  cv::Mat image, mask;
  // <name>-1.png, <name>-2.png, ...: frames from rest toward the expression
  // (endpoints excluded); with them the flows are concatenated (paper 5.2).
  std::vector<cv::Mat> between;
};

struct ExpressionFolder {
  std::vector<ExpressionInput> layers;  // knownExpressions() order
  cv::Mat head_mask, background;
  std::string head_mask_path;
};

bool isFile(const std::string& path) { return g_file_test(path.c_str(), G_FILE_TEST_EXISTS); }

cv::Mat readInputMask(const std::string& path, const std::string& what) {
  const std::vector<uint8_t> bytes = readModelFile(path, what);
  cv::Mat mask = cv::imdecode(bytes, cv::IMREAD_GRAYSCALE);
  if (mask.empty()) throw Error("cannot decode the " + what + "; give a PNG (white where it changes, black elsewhere)", path);
  return mask;
}

void checkLayerSize(const cv::Mat& m, cv::Size size, const std::string& what, const std::string& path) {
  if (m.size() != size) {
    throw Error(what + " is " + sizeText(m.size()) + " but the viseme images are " + sizeText(size) +
                    "; every expression image and mask must have the visemes' size",
                path);
  }
}

// The folder's layers, all checked before any flow is computed.
ExpressionFolder readExpressionFolder(const std::string& dir, cv::Size size) {
  if (!g_file_test(dir.c_str(), G_FILE_TEST_IS_DIR))
    throw Error("the expression folder does not exist or is not a directory", dir);
  ExpressionFolder f;
  for (const auto& name : knownExpressions()) {
    ExpressionInput in;
    in.name = name;
    in.image_path = dir + "/" + name + ".png";
    in.mask_path = dir + "/" + name + "-mask.png";
    const bool has_image = isFile(in.image_path), has_mask = isFile(in.mask_path);
    if (!has_image && !has_mask) continue;
    if (!has_mask)
      throw Error("expression '" + name + "' has its image " + name + ".png but no mask " + name +
                      "-mask.png; paint the region it changes white on black and save it there",
                  in.image_path);
    if (!has_image)
      throw Error("expression '" + name + "' has its mask " + name + "-mask.png but no image " + name +
                      ".png; add the image or remove the mask",
                  in.mask_path);
    in.image = readInputImage(in.image_path, "expression image of '" + name + "'");
    checkLayerSize(in.image, size, "expression image of '" + name + "'", in.image_path);
    in.mask = readInputMask(in.mask_path, "expression mask of '" + name + "'");
    checkLayerSize(in.mask, size, "expression mask of '" + name + "'", in.mask_path);
    for (int k = 1;; ++k) {
      const std::string p = dir + "/" + name + "-" + std::to_string(k) + ".png";
      if (!isFile(p)) break;
      in.between.push_back(readInputImage(p, "in-between frame " + std::to_string(k) + " of '" + name + "'"));
      checkLayerSize(in.between.back(), size, "in-between frame " + std::to_string(k) + " of '" + name + "'", p);
    }
    if (cv::countNonZero(in.mask) == 0)
      throw Error("expression mask of '" + name + "' is black all over; paint the region the expression changes white",
                  in.mask_path);
    f.layers.push_back(std::move(in));
  }
  const std::string head = dir + "/head-mask.png", back = dir + "/background.png";
  if (isFile(head)) {
    if (!isFile(back))
      throw Error("head-mask.png needs background.png beside it: the frame without the head (shoot the empty "
                  "background with the same camera)",
                  head);
    f.head_mask = readInputMask(head, "head mask");
    checkLayerSize(f.head_mask, size, "head mask", head);
    f.background = readInputImage(back, "background");
    checkLayerSize(f.background, size, "background", back);
    f.head_mask_path = head;
  } else if (isFile(back)) {
    throw Error("background.png is only used with head-mask.png; add the head mask or remove the background", back);
  }
  if (f.layers.empty() && f.head_mask.empty())
    throw Error("the expression folder holds none of blink.png, brow.png, gaze-left.png, gaze-right.png (each "
                "with its -mask.png) or head-mask.png",
                dir);
  return f;
}

struct PairJob {
  int from, to;
  const IntermediateFrames* frames = nullptr;  // intermediates, in either direction
  bool reversed = false;                       // frames run to -> from
};

}  // namespace

std::vector<VisemeImage> readVisemeList(const std::string& path) {
  std::vector<VisemeImage> images;
  const std::string folder = folderOf(path);
  for (const auto& [number, fields] : readTabList(path, "viseme image list")) {
    if (fields.size() != 2 || fields[0].empty() || fields[1].empty()) {
      throw Error("line " + std::to_string(number) + " is not '<viseme><TAB><image file>'", path);
    }
    images.push_back({fields[0], relativeTo(folder, fields[1])});
  }
  if (images.empty())
    throw Error("viseme image list names no images; write one '<viseme><TAB><file>' per line", path);
  return images;
}

std::vector<IntermediateFrames> readIntermediatesList(const std::string& path) {
  std::vector<IntermediateFrames> pairs;
  std::map<std::pair<std::string, std::string>, size_t> where;
  const std::string folder = folderOf(path);
  for (const auto& [number, fields] : readTabList(path, "intermediate frame list")) {
    if (fields.size() != 3 || fields[0].empty() || fields[1].empty() || fields[2].empty()) {
      throw Error(
          "line " + std::to_string(number) + " is not '<from viseme><TAB><to viseme><TAB><frame file>'",
          path);
    }
    auto key = std::make_pair(fields[0], fields[1]);
    auto it = where.find(key);
    if (it == where.end()) {
      it = where.emplace(key, pairs.size()).first;
      pairs.push_back({fields[0], fields[1], {}});
    }
    pairs[it->second].paths.push_back(relativeTo(folder, fields[2]));
  }
  return pairs;
}

std::string visemeFileName(size_t index, const std::string& viseme) {
  std::string slug;
  for (unsigned char c : viseme) {
    if (g_ascii_isalnum(c) || c == '-') {
      slug += char(g_ascii_tolower(c));
    } else {
      char hex[4];
      std::snprintf(hex, sizeof hex, "x%02x", c);
      slug += hex;
    }
  }
  char prefix[16];
  std::snprintf(prefix, sizeof prefix, "%02zu-", index);
  return prefix + slug + ".png";
}

namespace {

void warn(const BuildSettings& settings, const std::string& text) {
  if (settings.warning)
    settings.warning(text);
  else
    std::fprintf(stderr, "warning: %s\n", text.c_str());
}

std::string writePng(const std::string& outdir, const std::string& name, const cv::Mat& image,
                     const std::string& source) {
  std::vector<uint8_t> png;
  if (!cv::imencode(".png", image, png)) throw Error("cannot encode the image as PNG", source);
  writeModelFile(outdir + "/" + name, png.data(), png.size());
  return sha256Hex(png);
}

// Where the visemes move the face: any flow from the rest viseme moving a
// pixel by more than 0.5 px, grown by 3 px (the compositor's feather).
cv::Mat mouthRegion(int rest, int n, cv::Size size, int scale, const std::vector<EncodedFlow>& encoded) {
  cv::Mat region(size, CV_8U, cv::Scalar(0)), flow;
  for (int j = 0; j < n; ++j) {
    if (j == rest) continue;
    const EncodedFlow& e = encoded[flowEntryIndex(rest, j, n)];
    decodeFlow(e.box, e.fraction_bits, e.bytes.data(), size, scale, flow);
    for (int y = 0; y < size.height; ++y) {
      const auto* f = flow.ptr<cv::Vec2f>(y);
      uint8_t* r = region.ptr<uint8_t>(y);
      for (int x = 0; x < size.width; ++x)
        if (f[x][0] * f[x][0] + f[x][1] * f[x][1] > 0.25f) r[x] = 255;
    }
  }
  cv::dilate(region, region, cv::getStructuringElement(cv::MORPH_ELLIPSE, {7, 7}));
  return region;
}

void writeExpressions(ExpressionFolder& f, int rest, const std::vector<cv::Mat>& images,
                      const std::vector<EncodedFlow>& encoded, int n, const BuildSettings& settings,
                      const std::string& outdir, Manifest& mf) {
  const cv::Size size = images[0].size();
  const int scale = settings.codec.scale;
  ManifestExpressions& me = mf.expressions;
  me.rest = mf.visemes[size_t(rest)];
  if (!f.layers.empty()) {
    // An expression combines with any mouth frame only where the mouth does
    // not move: the overlap is taken out of the mask, with a warning.
    const cv::Mat mouth = mouthRegion(rest, n, size, scale, encoded);
    for (auto& l : f.layers) {
      cv::Mat overlap;
      cv::bitwise_and(l.mask, mouth, overlap);
      const int pixels = cv::countNonZero(overlap);
      if (pixels > 0) {
        warn(settings, "expression mask of '" + l.name + "' overlaps the mouth region (where the visemes move the face "
                       "by more than 0.5 px, grown by 3 px) on " +
                           std::to_string(pixels) +
                           " pixels; they are removed from the mask, so the mouth frame keeps them (" + l.mask_path +
                           ")");
        l.mask.setTo(0, mouth);
      }
    }
    // Flows rest <-> expression, each single-threaded inside OpenCV like the visemes' (same bytes on any machine).
    const int m = int(f.layers.size()) + 1;
    std::vector<EncodedFlow> flows(size_t(m) * (m - 1));
    const int saved_threads = cv::getNumThreads();
    cv::setNumThreads(1);
    auto estimator = FlowEstimator::create(settings.flow_method);
    auto step_estimator = FlowEstimator::create(settings.step_method);
    cv::Mat flow;
    for (int k = 1; k < m; ++k) {
      const ExpressionInput& l = f.layers[size_t(k) - 1];
      if (settings.progress) settings.progress(size_t(k - 1), size_t(m - 1), "expression " + l.name);
      if (l.between.empty()) {
        estimator->compute(images[size_t(rest)], l.image, flow);
        flows[flowEntryIndex(0, k, m)] = encodeFlow(flow, settings.codec);
        estimator->compute(l.image, images[size_t(rest)], flow);
        flows[flowEntryIndex(k, 0, m)] = encodeFlow(flow, settings.codec);
        continue;
      }
      // Concatenated through the in-between frames, like the visemes' pairs
      // (CONCATENATION-DOWN, first step direct): lids travel far (the whole
      // opening) for their texture, and the direct flow falls short.
      std::vector<cv::Mat> seq{images[size_t(rest)]};
      seq.insert(seq.end(), l.between.begin(), l.between.end());
      seq.push_back(l.image);
      mixedFlow(seq, 1, *estimator, *step_estimator, settings.concat_order, flow);
      flows[flowEntryIndex(0, k, m)] = encodeFlow(flow, settings.codec);
      std::reverse(seq.begin(), seq.end());
      mixedFlow(seq, 1, *estimator, *step_estimator, settings.concat_order, flow);
      flows[flowEntryIndex(k, 0, m)] = encodeFlow(flow, settings.codec);
    }
    cv::setNumThreads(saved_threads);
    const std::vector<uint8_t> db = serializeFlowDatabase(m, size, scale, flows);
    me.flow_database = "expressions.mtfdb";
    writeModelFile(outdir + "/" + me.flow_database, db.data(), db.size());
    me.flow_database_sha256 = sha256Hex(db);
    me.flow_database_size = (long long)db.size();
    for (const auto& l : f.layers) {
      me.names.push_back(l.name);
      me.images.push_back("expr-" + l.name + ".png");
      me.image_sha256.push_back(writePng(outdir, me.images.back(), l.image, l.image_path));
      me.masks.push_back("expr-" + l.name + "-mask.png");
      me.mask_sha256.push_back(writePng(outdir, me.masks.back(), l.mask, l.mask_path));
    }
  }
  if (!f.head_mask.empty()) {
    me.head_mask = "head-mask.png";
    me.head_mask_sha256 = writePng(outdir, me.head_mask, f.head_mask, f.head_mask_path);
    me.background = "background.png";
    me.background_sha256 = writePng(outdir, me.background, f.background, f.head_mask_path);
  }
}

}  // namespace

BuildSummary buildModel(const std::vector<VisemeImage>& inputs, const std::string& phone_map_path,
                        const std::vector<IntermediateFrames>& intermediates, const BuildSettings& settings,
                        const std::string& outdir) {
  // ---- Inputs, all checked before any flow is computed.
  const std::vector<uint8_t> map_bytes = readModelFile(phone_map_path, "phone map");
  const PhoneMap map = PhoneMap::parse(std::string(map_bytes.begin(), map_bytes.end()), phone_map_path);
  std::map<std::string, size_t> by_name;
  for (size_t k = 0; k < inputs.size(); ++k) {
    if (!by_name.emplace(inputs[k].viseme, k).second) {
      throw Error("viseme '" + inputs[k].viseme + "' has two images; give one image per viseme",
                  inputs[k].path);
    }
  }
  std::vector<std::string> given;
  for (const auto& in : inputs) given.push_back(in.viseme);
  const auto missing = map.missingVisemes(given);
  if (!missing.empty()) {
    std::string names;
    for (const auto& n : missing) names += (names.empty() ? "'" : ", '") + n + "'";
    throw Error("no image for viseme(s) " + names + " that the phone map uses; add an image for each",
                phone_map_path);
  }
  std::vector<const VisemeImage*> ordered;
  for (const auto& v : map.visemes()) ordered.push_back(&inputs[by_name.at(v)]);
  for (const auto& in : inputs) {
    if (map.visemeIndex(in.viseme) < 0) ordered.push_back(&in);
  }
  const int n = int(ordered.size());
  if (n > kMaxModelVisemes)
    throw Error("a model holds at most " + std::to_string(kMaxModelVisemes) + " visemes", phone_map_path);

  std::vector<cv::Mat> images(n);
  for (int v = 0; v < n; ++v) {
    images[v] = readInputImage(ordered[v]->path, "viseme image of '" + ordered[v]->viseme + "'");
    if (images[v].size() != images[0].size()) {
      throw Error("viseme image of '" + ordered[v]->viseme + "' is " + sizeText(images[v].size()) +
                      " but that of '" + ordered[0]->viseme + "' is " + sizeText(images[0].size()) +
                      "; every viseme image must have one size",
                  ordered[v]->path);
    }
  }
  const cv::Size size = images[0].size();
  const int scale = settings.codec.scale;
  if (size.width % 2 != 0 || size.height % 2 != 0 || size.width > kMaxModelSide ||
      size.height > kMaxModelSide || size.width % scale != 0 || size.height % scale != 0) {
    throw Error("viseme images are " + sizeText(size) + "; a model's images need even sides of at most " +
                    std::to_string(kMaxModelSide) + " px, divisible by the flow scale " +
                    std::to_string(scale),
                ordered[0]->path);
  }
  std::map<std::pair<int, int>, const IntermediateFrames*> frames_of;
  for (const auto& f : intermediates) {
    int a = -1, b = -1;
    for (int v = 0; v < n; ++v) {
      if (ordered[v]->viseme == f.from) a = v;
      if (ordered[v]->viseme == f.to) b = v;
    }
    if (a < 0 || b < 0 || a == b) {
      throw Error(
          "intermediate frames from '" + f.from + "' to '" + f.to + "' do not join two visemes of the model",
          f.paths.empty() ? std::string() : f.paths[0]);
    }
    if (frames_of.count({a, b}) || frames_of.count({b, a})) {
      throw Error(
          "intermediate frames between '" + f.from + "' and '" + f.to + "' are given twice; give them once",
          f.paths.empty() ? std::string() : f.paths[0]);
    }
    for (const auto& p : f.paths) {
      const std::vector<uint8_t> head = readModelFile(p, "intermediate frame");
      const cv::Mat probe = cv::imdecode(head, cv::IMREAD_COLOR);
      if (probe.empty()) throw Error("cannot decode the intermediate frame", p);
      if (probe.size() != size) {
        throw Error("intermediate frame is " + sizeText(probe.size()) + " but the viseme images are " +
                        sizeText(size),
                    p);
      }
    }
    frames_of[{a, b}] = &f;
  }
  ExpressionFolder expression_folder;
  int rest = -1;
  if (!settings.expressions_dir.empty()) {
    for (int v = 0; v < n; ++v)
      if (ordered[v]->viseme == settings.rest_viseme) rest = v;
    if (rest < 0)
      throw Error("the rest viseme '" + settings.rest_viseme +
                      "' that the expression images share their mouth with is not among the visemes; give it "
                      "an image or name another with --rest-viseme",
                  settings.expressions_dir);
    expression_folder = readExpressionFolder(settings.expressions_dir, size);
  }
  // Fail on an unknown method now, not in a worker.
  const std::string method_parameters = FlowEstimator::create(settings.flow_method)->parameters();
  const std::string step_parameters = FlowEstimator::create(settings.step_method)->parameters();
  FlowEstimator::create(settings.probe_method);

  // ---- Flows, one job per ordered pair.
  std::vector<PairJob> jobs;
  for (int i = 0; i < n; ++i) {
    for (int j = 0; j < n; ++j) {
      if (i == j) continue;
      PairJob job{i, j};
      if (settings.concatenate) {
        if (auto it = frames_of.find({i, j}); it != frames_of.end()) job.frames = it->second;
        if (auto it = frames_of.find({j, i}); it != frames_of.end())
          job.frames = it->second, job.reversed = true;
      }
      jobs.push_back(job);
    }
  }
  std::vector<EncodedFlow> encoded(jobs.size());
  std::vector<double> max_disp(size_t(n) * n, 0.0);
  std::vector<uint8_t> used_concat(jobs.size(), 0);

  // Each flow is computed single-threaded inside OpenCV (DIS splits its
  // patch search into one stripe per thread, which changes the result with
  // the thread count); the parallelism is across pairs instead, so the bytes
  // do not depend on the machine.
  const int saved_threads = cv::getNumThreads();
  cv::setNumThreads(1);
  std::atomic<size_t> next{0};
  std::atomic<bool> failed{false};
  std::mutex lock;  // guards first_error, done and the progress callback
  std::string first_error, first_where;
  size_t done = 0;
  auto work = [&] {
    try {
      auto estimator = FlowEstimator::create(settings.flow_method);
      auto step_estimator = FlowEstimator::create(settings.step_method);
      auto probe = FlowEstimator::create(settings.probe_method);
      cv::Mat flow, decoded;
      for (size_t k; !failed && (k = next.fetch_add(1)) < jobs.size();) {
        const PairJob& job = jobs[k];
        bool concatenate = job.frames != nullptr;
        if (concatenate && settings.concat_min_displacement > 0) {
          // A cheap probe decides; a pair that stays below the threshold gets
          // the direct flow of the main method.
          probe->compute(images[job.from], images[job.to], flow);
          concatenate = maxDisplacement(flow) > settings.concat_min_displacement;
          if (!concatenate) estimator->compute(images[job.from], images[job.to], flow);
        } else if (!concatenate) {
          estimator->compute(images[job.from], images[job.to], flow);
        }
        if (concatenate) {
          std::vector<cv::Mat> seq{images[job.from]};
          for (const auto& p : job.frames->paths) seq.push_back(readInputImage(p, "intermediate frame"));
          if (job.reversed) std::reverse(seq.begin() + 1, seq.end());
          seq.push_back(images[job.to]);
          const int steps = int(seq.size()) - 1;
          const int split = std::clamp(settings.mixed_split, 1, steps);
          mixedFlow(seq, split, *estimator, *step_estimator, settings.concat_order, flow);
          used_concat[k] = 1;
        }
        encoded[k] = encodeFlow(flow, settings.codec);
        decodeFlow(encoded[k].box, encoded[k].fraction_bits, encoded[k].bytes.data(), size, scale, decoded);
        max_disp[size_t(job.from) * n + job.to] = maxDisplacement(decoded);
        std::lock_guard<std::mutex> g(lock);
        ++done;
        if (settings.progress) {
          settings.progress(done, jobs.size(),
                            "flow " + ordered[job.from]->viseme + " > " + ordered[job.to]->viseme);
        }
      }
    } catch (const Error& e) {
      std::lock_guard<std::mutex> g(lock);
      if (!failed.exchange(true)) first_error = e.what(), first_where = e.where();
    } catch (const std::exception& e) {
      std::lock_guard<std::mutex> g(lock);
      if (!failed.exchange(true)) first_error = std::string("flow computation failed: ") + e.what();
    }
  };
  int threads =
      settings.threads > 0 ? settings.threads : int(std::max(1u, std::thread::hardware_concurrency()));
  threads = std::min<int>(threads, int(jobs.size()));
  std::vector<std::thread> pool;
  for (int t = 1; t < threads; ++t) pool.emplace_back(work);
  work();
  for (auto& t : pool) t.join();
  cv::setNumThreads(saved_threads);
  if (failed) throw Error(first_error, first_where);

  // ---- Files. The manifest comes last: a directory without one is no model.
  if (g_mkdir_with_parents(outdir.c_str(), 0755) != 0) {
    throw Error("cannot create the output directory; check the path and its permissions", outdir);
  }
  Manifest mf;
  mf.size = size;
  for (int v = 0; v < n; ++v) {
    mf.visemes.push_back(ordered[v]->viseme);
    mf.images.push_back(visemeFileName(size_t(v), ordered[v]->viseme));
    std::vector<uint8_t> png;
    if (!cv::imencode(".png", images[v], png))
      throw Error("cannot encode the viseme image as PNG", ordered[v]->path);
    writeModelFile(outdir + "/" + mf.images.back(), png.data(), png.size());
    mf.image_sha256.push_back(sha256Hex(png));
  }
  mf.phone_map = baseName(phone_map_path);
  writeModelFile(outdir + "/" + mf.phone_map, map_bytes.data(), map_bytes.size());
  mf.phone_map_sha256 = sha256Hex(map_bytes);

  const std::vector<uint8_t> db = serializeFlowDatabase(n, size, scale, encoded);
  mf.flow_database = "flows.mtfdb";
  writeModelFile(outdir + "/" + mf.flow_database, db.data(), db.size());
  mf.flow_database_sha256 = sha256Hex(db);
  mf.flow_database_size = (long long)db.size();
  mf.flow_scale = scale;
  mf.flow_method = settings.flow_method;
  mf.flow_method_parameters = method_parameters;
  if (!frames_of.empty() && settings.concatenate) {
    mf.flow_method_parameters += "; concatenation steps: " + settings.step_method + " (" + step_parameters +
                                 "), for pairs whose " + settings.probe_method +
                                 " direct flow moves more than " +
                                 std::to_string(settings.concat_min_displacement) + " px";
  }
  mf.max_displacement = max_disp;
  BuildSummary summary;
  for (size_t k = 0; k < jobs.size(); ++k) {
    if (!used_concat[k]) continue;
    mf.concatenated.push_back(ordered[jobs[k].from]->viseme + ">" + ordered[jobs[k].to]->viseme);
    ++summary.concatenated;
  }
  if (!settings.expressions_dir.empty()) {
    writeExpressions(expression_folder, rest, images, encoded, n, settings, outdir, mf);
    summary.expressions = expression_folder.layers.size();
    summary.head_mask = !expression_folder.head_mask.empty();
  }
  const std::string text = mf.toText();
  writeModelFile(outdir + "/" + kManifestName, text.data(), text.size());
  summary.flows = jobs.size();
  summary.flow_database_bytes = db.size();
  return summary;
}

}  // namespace miketalk
