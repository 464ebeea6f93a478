// SPDX-License-Identifier: LGPL-2.1-or-later
// The face model's manifest (docs/model-format.md): a versioned GKeyFile that
// names the visemes, image size, files, flow encoding, the SHA-256 of every
// file and the largest displacement of every flow.
#pragma once

#include <string>
#include <vector>

#include <opencv2/core.hpp>

namespace miketalk {

constexpr const char* kManifestName = "manifest.ini";
constexpr int kManifestVersion = 1;
// Limits of a sane model, checked before anything is allocated from the manifest.
constexpr int kMaxModelVisemes = 64;
constexpr int kMaxModelSide = 4096;

struct Manifest {
  int version = kManifestVersion;
  cv::Size size;
  std::vector<std::string> visemes;
  std::vector<std::string> images;        // file per viseme, same order
  std::vector<std::string> image_sha256;  // same order
  std::string phone_map;                  // file name
  std::string phone_map_sha256;
  std::string flow_database;  // file name
  std::string flow_database_sha256;
  long long flow_database_size = 0;
  std::string flow_encoding;  // e.g. "int16-fixed-cropped"
  int flow_scale = 1;
  std::string flow_method;  // provenance: the estimator's name
  std::string flow_method_parameters;
  std::vector<std::string> concatenated;  // "from>to" pairs whose flow was concatenated
  std::vector<double> max_displacement;   // N*N, row-major [from][to], diagonal 0

  double maxDisplacement(int i, int j) const { return max_displacement[size_t(i) * visemes.size() + j]; }

  // Parses and validates the manifest at `path` (counts, sizes, limits, file
  // names). Throws miketalk::Error naming `path` and the problem.
  static Manifest read(const std::string& path);
  static Manifest parse(const std::string& text, const std::string& path);

  std::string toText() const;
};

}  // namespace miketalk
