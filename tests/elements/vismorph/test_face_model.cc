// SPDX-License-Identifier: LGPL-2.1-or-later
#include "test_face_model.h"

#include <algorithm>
#include <cmath>
#include <map>

#include <glib.h>
#include <glib/gstdio.h>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "flow/flow_codec.h"
#include "flow/flow_metrics.h"
#include "model/flow_database.h"
#include "model/manifest.h"
#include "model/model_builder.h"
#include "model/model_files.h"

namespace miketalk::test {

namespace {

// Mouth heights: closed lips for p, wide open for aa, the rest in between.
int opennessOf(const std::string& viseme) {
  static const std::map<std::string, int> heights = {
      {"p", 1},   {"f", 3},  {"t", 4},  {"w", 5},   {"ch", 5}, {"k", 6},    {"i", 5},     {"e", 9},
      {"aa", 13}, {"uh", 9}, {"@@", 7}, {"oo", 11}, {"u", 6},  {"w-au", 7}, {"o-ou", 10}, {"#", 2}};
  auto it = heights.find(viseme);
  return it != heights.end() ? it->second : 6;
}

}  // namespace

TestFaceModel::TestFaceModel(const PhoneMap& map, const std::vector<std::string>& drop) : map_(map) {
  for (const auto& v : map.visemes())
    if (std::find(drop.begin(), drop.end(), v) == drop.end()) visemes_.push_back(v);
  for (size_t v = 0; v < visemes_.size(); ++v) {
    int h = opennessOf(visemes_[v]);
    openness_.push_back(h);
    cv::Mat img(size_, CV_8UC3, cv::Scalar(128, 128, 128));
    cv::rectangle(img,
                  cv::Rect(kMouthX - kMouthHalfWidth, kMouthY - h / 2, 2 * kMouthHalfWidth, std::max(h, 1)),
                  cv::Scalar(20, 20, 60), cv::FILLED);
    cv::rectangle(img, cv::Rect(0, 0, 4, 4), cv::Scalar(code(static_cast<int>(v)), 0, 0), cv::FILLED);
    images_.push_back(img);
  }
}

int TestFaceModel::visemeIndex(const std::string& name) const {
  auto it = std::find(visemes_.begin(), visemes_.end(), name);
  return it == visemes_.end() ? -1 : static_cast<int>(it - visemes_.begin());
}

void TestFaceModel::flow(int i, int j, cv::Mat& out) const {
  out.create(size_, CV_32FC2);
  out.setTo(cv::Scalar(0, 0));
  // The mouth band scales vertically about its centre from height h_i to h_j.
  double scale = static_cast<double>(openness(j)) / std::max(openness(i), 1);
  int band = 8;
  for (int y = kMouthY - band; y <= kMouthY + band; ++y) {
    for (int x = kMouthX - kMouthHalfWidth - 2; x < kMouthX + kMouthHalfWidth + 2; ++x) {
      float dy = static_cast<float>((y - kMouthY) * (scale - 1.0));
      dy = std::clamp(dy, -8.0f, 8.0f);
      out.at<cv::Vec2f>(y, x) = cv::Vec2f(0.0f, dy);
    }
  }
}

double TestFaceModel::maxDisplacement(int i, int j) const {
  cv::Mat f;
  flow(i, j, f);
  double best = 0;
  for (int y = 0; y < f.rows; ++y)
    for (int x = 0; x < f.cols; ++x) {
      cv::Vec2f d = f.at<cv::Vec2f>(y, x);
      best = std::max(best, std::hypot(static_cast<double>(d[0]), static_cast<double>(d[1])));
    }
  return best;
}

const PhoneMap& radioMap() {
  static const PhoneMap map = PhoneMap::load(MIKETALK_TEST_PHONEMAP);
  return map;
}

std::shared_ptr<const FaceModel> writtenModel(const FaceModel& model, std::string* dir_out,
                                              const std::vector<std::string>& drop_from_manifest) {
  gchar* tmp = g_dir_make_tmp("vismorph-model-XXXXXX", nullptr);
  const std::string dir = tmp != nullptr ? tmp : "";
  g_free(tmp);
  if (dir_out != nullptr) *dir_out = dir;
  std::vector<int> kept;  // model viseme indices written
  for (size_t v = 0; v < model.visemes().size(); ++v) {
    const std::string& name = model.visemes()[v];
    if (std::find(drop_from_manifest.begin(), drop_from_manifest.end(), name) == drop_from_manifest.end())
      kept.push_back(static_cast<int>(v));
  }
  const int n = static_cast<int>(kept.size());
  Manifest mf;
  mf.size = model.size();
  for (int k = 0; k < n; ++k) {
    const std::string& name = model.visemes()[static_cast<size_t>(kept[static_cast<size_t>(k)])];
    mf.visemes.push_back(name);
    mf.images.push_back(visemeFileName(static_cast<size_t>(k), name));
    std::vector<uint8_t> png;
    cv::imencode(".png", model.image(kept[static_cast<size_t>(k)]), png);
    writeModelFile(dir + "/" + mf.images.back(), png.data(), png.size());
    mf.image_sha256.push_back(sha256Hex(png));
  }
  const std::vector<uint8_t> map_bytes =
      readModelFile(MIKETALK_TEST_PHONEMAP, "phone map", kMaxModelTextBytes);
  mf.phone_map = "radio.phonemap";
  writeModelFile(dir + "/" + mf.phone_map, map_bytes.data(), map_bytes.size());
  mf.phone_map_sha256 = sha256Hex(map_bytes);
  // The flows through the format's codec; the max displacements of what is stored.
  std::vector<EncodedFlow> flows(static_cast<size_t>(n) * static_cast<size_t>(std::max(n - 1, 0)));
  mf.max_displacement.assign(static_cast<size_t>(n) * static_cast<size_t>(n), 0.0);
  cv::Mat flow, decoded;
  for (int i = 0; i < n; ++i) {
    for (int j = 0; j < n; ++j) {
      if (i == j) continue;
      model.flow(kept[static_cast<size_t>(i)], kept[static_cast<size_t>(j)], flow);
      EncodedFlow& e = flows[flowEntryIndex(i, j, n)];
      e = encodeFlow(flow, FlowCodecSettings());
      decodeFlow(e.box, e.fraction_bits, e.bytes.data(), model.size(), 1, decoded);
      mf.max_displacement[static_cast<size_t>(i) * static_cast<size_t>(n) + static_cast<size_t>(j)] =
          maxDisplacement(decoded);
    }
  }
  const std::vector<uint8_t> db = serializeFlowDatabase(n, model.size(), 1, flows);
  mf.flow_database = "flows.mtfdb";
  writeModelFile(dir + "/" + mf.flow_database, db.data(), db.size());
  mf.flow_database_sha256 = sha256Hex(db);
  mf.flow_database_size = static_cast<long long>(db.size());
  mf.flow_method = "test-model";
  mf.flow_method_parameters =
      "the in-memory test model's own flows (tests/elements/vismorph/test_face_model.h)";
  const std::string text = mf.toText();
  writeModelFile(dir + "/" + kManifestName, text.data(), text.size());
  if (!drop_from_manifest.empty()) return nullptr;
  return FaceModel::load(dir);
}

void removeModelDirectory(const std::string& dir) {
  GDir* d = g_dir_open(dir.c_str(), 0, nullptr);
  while (const gchar* name = d != nullptr ? g_dir_read_name(d) : nullptr)
    g_unlink((dir + "/" + name).c_str());
  if (d != nullptr) g_dir_close(d);
  g_rmdir(dir.c_str());
}

namespace {
struct WrittenTestModel {
  WrittenTestModel() { model = writtenModel(TestFaceModel(radioMap()), &dir); }
  ~WrittenTestModel() { removeModelDirectory(dir); }
  std::string dir;
  std::shared_ptr<const FaceModel> model;
};
}  // namespace

std::shared_ptr<const FaceModel> testModel() {
  static WrittenTestModel written;
  return written.model;
}

}  // namespace miketalk::test
