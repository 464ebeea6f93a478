// SPDX-License-Identifier: LGPL-2.1-or-later
// A small face model built in a temporary directory from generated textured
// images, and helpers to damage it in the ways the loader must reject.
#pragma once

#include <glib.h>

#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "model/model_builder.h"
#include "model/model_files.h"

namespace testing_model {

namespace fs = std::filesystem;

inline cv::Mat texturedFace(cv::Size size, double jaw, int seed = 3) {
  cv::RNG rng(seed);
  cv::Mat noise(size, CV_8UC3);
  rng.fill(noise, cv::RNG::UNIFORM, 0, 256);
  cv::Mat base;
  cv::GaussianBlur(noise, base, cv::Size(0, 0), 1.5);
  // The lower half moves down by `jaw` px, growing towards the bottom, the
  // upper half stays: motion confined to a box, like the synthetic face's.
  cv::Mat mapx(size, CV_32F), mapy(size, CV_32F);
  for (int y = 0; y < size.height; ++y)
    for (int x = 0; x < size.width; ++x) {
      const double t = std::max(0.0, (y - size.height * 0.5) / (size.height * 0.5));
      const double wx = std::exp(-std::pow((x - size.width * 0.5) / (size.width * 0.2), 2));
      mapx.at<float>(y, x) = float(x);
      mapy.at<float>(y, x) = float(y - jaw * t * wx);
    }
  cv::Mat out;
  cv::remap(base, out, mapx, mapy, cv::INTER_LINEAR, cv::BORDER_REFLECT);
  return out;
}

inline std::string readText(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return std::string((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
}

inline void writeText(const std::string& path, const std::string& text) {
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out << text;
}

constexpr const char* kPhoneMap =
    "[map]\nversion=1\nphone-set=test\nvisemes=a;b;#\nsilence-viseme=#\n[phones]\nx=a\ny=b\npau=#\n";

class TempModel {
 public:
  // Sources (three images and a phone map) in root/src, the model in root/model.
  TempModel() {
    gchar* d = g_dir_make_tmp("miketalk-model-XXXXXX", nullptr);
    root = d;
    g_free(d);
    src = root + "/src";
    dir = root + "/model";
    fs::create_directories(src);
    const cv::Size size(96, 64);
    const std::vector<std::pair<std::string, double>> visemes = {{"a", 0.0}, {"b", 4.0}, {"#", 8.0}};
    std::string list;
    for (size_t k = 0; k < visemes.size(); ++k) {
      const std::string file = "in-" + std::to_string(k) + ".png";
      cv::imwrite(src + "/" + file, texturedFace(size, visemes[k].second));
      images.push_back({visemes[k].first, src + "/" + file});
      list += visemes[k].first + "\t" + file + "\n";
    }
    writeText(src + "/visemes.txt", list);
    phone_map = src + "/test.phonemap";
    writeText(phone_map, kPhoneMap);
  }
  ~TempModel() {
    std::error_code ec;
    fs::remove_all(root, ec);
  }

  miketalk::BuildSummary build(int threads = 2, const std::string& out = {}) {
    miketalk::BuildSettings s;
    s.threads = threads;
    return miketalk::buildModel(images, phone_map, {}, s, out.empty() ? dir : out);
  }

  std::string file(const std::string& name) const { return dir + "/" + name; }
  std::string manifest() const { return file("manifest.ini"); }

  // Sets a manifest key (the rest kept as written).
  void setManifest(const char* group, const char* key, const std::string& value) {
    GKeyFile* kf = g_key_file_new();
    g_key_file_load_from_file(kf, manifest().c_str(), G_KEY_FILE_KEEP_COMMENTS, nullptr);
    g_key_file_set_value(kf, group, key, value.c_str());
    g_key_file_save_to_file(kf, manifest().c_str(), nullptr);
    g_key_file_free(kf);
  }
  std::string getManifest(const char* group, const char* key) {
    GKeyFile* kf = g_key_file_new();
    g_key_file_load_from_file(kf, manifest().c_str(), G_KEY_FILE_NONE, nullptr);
    gchar* v = g_key_file_get_value(kf, group, key, nullptr);
    std::string s = v ? v : "";
    g_free(v);
    g_key_file_free(kf);
    return s;
  }
  // Replaces image `index` of the model and records its new checksum, so
  // that what fails is the check under test, not the checksum.
  void replaceImage(int index, const std::vector<uint8_t>& bytes) {
    const std::string name = miketalk::visemeFileName(size_t(index), images[size_t(index)].viseme);
    writeText(file(name), std::string(bytes.begin(), bytes.end()));
    std::string list = getManifest("sha256", "images");
    const size_t at = size_t(index) * 65;
    list.replace(at, 64, miketalk::sha256Hex(bytes));
    setManifest("sha256", "images", list);
  }

  std::string root, src, dir, phone_map;
  std::vector<miketalk::VisemeImage> images;
};

}  // namespace testing_model
