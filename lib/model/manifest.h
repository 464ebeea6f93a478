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
// Version 1: visemes and their flows. Version 2 adds the [expressions] group
// (expression layers, docs/model-format.md); a model without expressions is
// still written as version 1, byte for byte as before.
constexpr int kManifestVersion = 2;
constexpr int kManifestVersionWithoutExpressions = 1;
// Limits of a sane model, checked before anything is allocated from the manifest.
constexpr int kMaxModelVisemes = 64;
constexpr int kMaxModelSide = 4096;

// The [expressions] group of a version-2 manifest.
struct ManifestExpressions {
  std::string rest;                 // the viseme the expressions are relative to
  std::vector<std::string> names;   // knownExpressions() order, each at most once
  std::vector<std::string> images;  // file per name
  std::vector<std::string> masks;   // file per name
  std::vector<std::string> image_sha256, mask_sha256;
  // Flows between the rest image (entry 0) and each expression (entry k =
  // names[k-1]); the flows between two expressions are stored empty.
  std::string flow_database;
  std::string flow_database_sha256;
  long long flow_database_size = 0;
  std::string head_mask, head_mask_sha256;    // optional, with background
  std::string background, background_sha256;

  bool present() const { return !names.empty() || !head_mask.empty(); }
};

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
  ManifestExpressions expressions;        // version 2 only

  double maxDisplacement(int i, int j) const { return max_displacement[size_t(i) * visemes.size() + j]; }

  // Parses and validates the manifest at `path` (counts, sizes, limits, file
  // names). Throws miketalk::Error naming `path` and the problem.
  static Manifest read(const std::string& path);
  static Manifest parse(const std::string& text, const std::string& path);

  std::string toText() const;
};

}  // namespace miketalk
