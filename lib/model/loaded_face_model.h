// SPDX-License-Identifier: LGPL-2.1-or-later
// The FaceModel that FaceModel::load returns, with what the tools need beyond
// the shared interface (the manifest and the flow database).
#pragma once

#include <functional>
#include <memory>
#include <mutex>
#include <string>
#include <vector>

#include "model/face_model.h"
#include "model/flow_database.h"
#include "model/manifest.h"

namespace miketalk {

class LoadedFaceModel final : public FaceModel {
 public:
  // What FaceModel::load does, typed for the tools.
  static std::shared_ptr<const LoadedFaceModel> open(const std::string& dir);

  const std::string& directory() const override { return dir_; }
  cv::Size size() const override { return manifest_.size; }
  const std::vector<std::string>& visemes() const override { return manifest_.visemes; }
  int visemeIndex(const std::string& name) const override;
  const PhoneMap& phoneMap() const override { return phone_map_; }
  const cv::Mat& image(int v) const override { return images_.at(size_t(v)); }
  void flow(int i, int j, cv::Mat& out) const override;
  double maxDisplacement(int i, int j) const override;
  // Checked at load (files, checksums, sizes, the flow database's index);
  // decoded on the first call, so a process that never composites
  // expressions never holds them (about 15 MB for the default model).
  // Thread-safe; throws miketalk::Error if a file cannot be decoded.
  const ExpressionLayers& expressions() const override;

  const Manifest& manifest() const { return manifest_; }
  const FlowDatabase& flowDatabase() const { return *flows_; }
  // The expressions' flow database (entry 0 the rest viseme, k the k-th
  // expression), or nullptr when the model has no expression images.
  const FlowDatabase* expressionFlowDatabase() const { return expression_flows_.get(); }
  std::string manifestPath() const;
  std::string filePath(const std::string& name) const;

 private:
  LoadedFaceModel() = default;
  void checkIndex(int v) const;
  void loadExpressions();
  void decodeExpressions() const;

  std::string dir_;
  Manifest manifest_;
  PhoneMap phone_map_;
  std::vector<cv::Mat> images_;
  std::unique_ptr<FlowDatabase> flows_;
  mutable ExpressionLayers expressions_;
  mutable std::once_flag expressions_decoded_;
  std::unique_ptr<FlowDatabase> expression_flows_;
};

// Progress of long checks: done of total, and what is being checked.
using ModelProgress = std::function<void(size_t done, size_t total, const std::string& what)>;

// Everything load() checks, plus the SHA-256 of the whole flow database and
// of each of its flows. Throws miketalk::Error naming the file at fault.
void verifyModel(const std::string& dir, const ModelProgress& progress = {});

}  // namespace miketalk
