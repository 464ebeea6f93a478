// SPDX-License-Identifier: LGPL-2.1-or-later
#include "model/loaded_face_model.h"

#include <cmath>
#include <cstdio>
#include <exception>
#include <vector>

#include <opencv2/core/utility.hpp>
#include <opencv2/imgproc.hpp>

#include "common/error.h"
#include "flow/flow_metrics.h"
#include "model/model_files.h"
#include "model/png_decode.h"

namespace miketalk {
namespace {

void checkSha(const std::vector<uint8_t>& bytes, const std::string& expected, const std::string& path,
              const std::string& what) {
  const std::string actual = sha256Hex(bytes);
  if (actual != expected) {
    throw Error(what + " fails its SHA-256 check (the manifest says " + expected.substr(0, 12) +
                    "..., the file has " + actual.substr(0, 12) +
                    "...); the file was changed after the model was built: rebuild the model",
                path);
  }
}

std::string joinQuoted(const std::vector<std::string>& names) {
  std::string s;
  for (const auto& n : names) s += (s.empty() ? "'" : ", '") + n + "'";
  return s;
}

}  // namespace

std::shared_ptr<const FaceModel> FaceModel::load(const std::string& dir) {
  return LoadedFaceModel::open(dir);
}

std::shared_ptr<const LoadedFaceModel> LoadedFaceModel::open(const std::string& dir) {
  std::shared_ptr<LoadedFaceModel> m(new LoadedFaceModel());
  m->dir_ = dir;
  const std::string manifest_path = m->manifestPath();
  m->manifest_ = Manifest::read(manifest_path);
  const Manifest& mf = m->manifest_;

  const std::string map_path = modelFilePath(dir, mf.phone_map, manifest_path);
  const std::vector<uint8_t> map_bytes = readModelFile(map_path, "phone map", kMaxModelTextBytes);
  checkSha(map_bytes, mf.phone_map_sha256, map_path, "phone map");
  m->phone_map_ = PhoneMap::parse(std::string(map_bytes.begin(), map_bytes.end()), map_path);
  const auto missing = m->phone_map_.missingVisemes(mf.visemes);
  if (!missing.empty()) {
    throw Error("the model lacks viseme(s) " + joinQuoted(missing) + " that its phone map " + mf.phone_map +
                    " uses; add an image for each and rebuild the model",
                manifest_path);
  }

  // The visemes' PNGs are independent and their decoding was the largest part
  // of a load (the default model: 16 of 384x480): decoded over the cores. The
  // error reported is the first viseme's in model order, as one at a time.
  m->images_.resize(mf.visemes.size());
  std::vector<std::exception_ptr> failed(mf.visemes.size());
  cv::parallel_for_(cv::Range(0, int(mf.visemes.size())), [&](const cv::Range& range) {
    for (int i = range.start; i < range.end; ++i) {
      const size_t v = size_t(i);
      try {
        const std::string what = "viseme image of '" + mf.visemes[v] + "'";
        const std::string path = modelFilePath(dir, mf.images[v], manifest_path);
        const std::vector<uint8_t> bytes = readModelFile(path, what);
        checkSha(bytes, mf.image_sha256[v], path, what);
        m->images_[v] = decodePngBgr(bytes, mf.size, path, what);
      } catch (...) {
        failed[v] = std::current_exception();
      }
    }
  });
  for (const std::exception_ptr& e : failed)
    if (e) std::rethrow_exception(e);

  const std::string db_path = modelFilePath(dir, mf.flow_database, manifest_path);
  m->flows_ = FlowDatabase::open(db_path, int(mf.visemes.size()), mf.size, mf.flow_scale);
  if (m->flows_->fileSize() != uint64_t(mf.flow_database_size)) {
    throw Error("flow database has " + std::to_string(m->flows_->fileSize()) +
                    " bytes but the manifest says " + std::to_string(mf.flow_database_size) +
                    "; rebuild the model with miketalk-model build",
                db_path);
  }
  m->flows_->setVisemeNames(mf.visemes);
  m->loadExpressions();
  return m;
}

namespace {

enum class LayerPixels { kCheckOnly, kBgr, kGrey };

// Reads and checks an image of the model's size (its SHA-256 and its PNG
// header) and decodes it unless `pixels` is kCheckOnly, through libpng as the
// visemes are (png_decode.h). Masks are written as grey PNGs, which decode to
// three equal channels; BGR2GRAY of equal channels is that value exactly.
cv::Mat readLayerImage(const std::string& path, const std::string& expected_sha, const std::string& what,
                       cv::Size size, LayerPixels pixels) {
  const std::vector<uint8_t> bytes = readModelFile(path, what);
  checkSha(bytes, expected_sha, path, what);
  const cv::Size declared = pngSize(bytes, path);
  if (declared != size) {
    throw Error(what + " is " + std::to_string(declared.width) + "x" + std::to_string(declared.height) +
                    " but the visemes are " + std::to_string(size.width) + "x" + std::to_string(size.height) +
                    "; every expression image and mask must have the visemes' size",
                path);
  }
  if (pixels == LayerPixels::kCheckOnly) return {};
  cv::Mat image = decodePngBgr(bytes, size, path, what);
  if (pixels == LayerPixels::kBgr) return image;
  cv::Mat grey;
  cv::cvtColor(image, grey, cv::COLOR_BGR2GRAY);
  return grey;
}

}  // namespace

void LoadedFaceModel::loadExpressions() {
  const ManifestExpressions& e = manifest_.expressions;
  if (!e.present()) return;
  const std::string manifest_path = manifestPath();
  const cv::Size size = manifest_.size;
  expressions_.rest_viseme = visemeIndex(e.rest);
  const size_t n = e.names.size();
  if (n > 0) {
    const std::string db_path = modelFilePath(dir_, e.flow_database, manifest_path);
    expression_flows_ = FlowDatabase::open(db_path, int(n) + 1, size, manifest_.flow_scale);
    if (expression_flows_->fileSize() != uint64_t(e.flow_database_size)) {
      throw Error("expression flow database has " + std::to_string(expression_flows_->fileSize()) +
                      " bytes but the manifest says " + std::to_string(e.flow_database_size) +
                      "; rebuild the model with miketalk-model build",
                  db_path);
    }
    std::vector<std::string> entry_names{e.rest};
    entry_names.insert(entry_names.end(), e.names.begin(), e.names.end());
    expression_flows_->setVisemeNames(entry_names);
  }
  // Every file is checked now (name, checksum, PNG size); the pixels and
  // flows are decoded on the first expressions() call.
  for (size_t k = 0; k < n; ++k) {
    readLayerImage(modelFilePath(dir_, e.images[k], manifest_path), e.image_sha256[k],
                   "expression image of '" + e.names[k] + "'", size, LayerPixels::kCheckOnly);
    readLayerImage(modelFilePath(dir_, e.masks[k], manifest_path), e.mask_sha256[k],
                   "expression mask of '" + e.names[k] + "'", size, LayerPixels::kCheckOnly);
  }
  if (!e.head_mask.empty()) {
    readLayerImage(modelFilePath(dir_, e.head_mask, manifest_path), e.head_mask_sha256, "head mask", size, LayerPixels::kCheckOnly);
    readLayerImage(modelFilePath(dir_, e.background, manifest_path), e.background_sha256, "background", size, LayerPixels::kCheckOnly);
  }
}

const ExpressionLayers& LoadedFaceModel::expressions() const {
  std::call_once(expressions_decoded_, [this] { decodeExpressions(); });
  return expressions_;
}

void LoadedFaceModel::decodeExpressions() const {
  const ManifestExpressions& e = manifest_.expressions;
  if (!e.present()) return;
  const std::string manifest_path = manifestPath();
  const cv::Size size = manifest_.size;
  ExpressionLayers x;
  x.rest_viseme = expressions_.rest_viseme;
  for (size_t k = 0; k < e.names.size(); ++k) {
    ExpressionLayer layer;
    layer.name = e.names[k];
    layer.image = readLayerImage(modelFilePath(dir_, e.images[k], manifest_path), e.image_sha256[k],
                                 "expression image of '" + layer.name + "'", size, LayerPixels::kBgr);
    layer.mask = readLayerImage(modelFilePath(dir_, e.masks[k], manifest_path), e.mask_sha256[k],
                                "expression mask of '" + layer.name + "'", size, LayerPixels::kGrey);
    expression_flows_->decode(0, int(k) + 1, layer.flow_from_rest);
    expression_flows_->decode(int(k) + 1, 0, layer.flow_to_rest);
    x.layers.push_back(std::move(layer));
  }
  if (!e.head_mask.empty()) {
    x.head_mask = readLayerImage(modelFilePath(dir_, e.head_mask, manifest_path), e.head_mask_sha256,
                                 "head mask", size, LayerPixels::kGrey);
    x.background = readLayerImage(modelFilePath(dir_, e.background, manifest_path), e.background_sha256,
                                  "background", size, LayerPixels::kBgr);
  }
  expressions_ = std::move(x);  // only once everything decoded: a failure leaves it for the next call
}

std::string LoadedFaceModel::manifestPath() const { return dir_ + "/" + kManifestName; }

std::string LoadedFaceModel::filePath(const std::string& name) const { return dir_ + "/" + name; }

int LoadedFaceModel::visemeIndex(const std::string& name) const {
  for (size_t v = 0; v < manifest_.visemes.size(); ++v) {
    if (manifest_.visemes[v] == name) return int(v);
  }
  return -1;
}

void LoadedFaceModel::checkIndex(int v) const {
  if (v < 0 || size_t(v) >= manifest_.visemes.size()) {
    throw Error("viseme index " + std::to_string(v) + " is out of range (the model has " +
                    std::to_string(manifest_.visemes.size()) + " visemes)",
                dir_);
  }
}

void LoadedFaceModel::flow(int i, int j, cv::Mat& out) const {
  checkIndex(i);
  checkIndex(j);
  if (i == j) {
    // C_ii is the zero flow; the database does not store it.
    out.create(manifest_.size, CV_32FC2);
    out.setTo(cv::Scalar::all(0));
    return;
  }
  flows_->decode(i, j, out);
}

double LoadedFaceModel::maxDisplacement(int i, int j) const {
  checkIndex(i);
  checkIndex(j);
  return manifest_.maxDisplacement(i, j);
}

void verifyModel(const std::string& dir, const ModelProgress& progress) {
  auto model = LoadedFaceModel::open(dir);
  const Manifest& mf = model->manifest();
  const FlowDatabase& db = model->flowDatabase();
  const int n = int(mf.visemes.size());
  const size_t total = size_t(n) * (n - 1) + 1;
  size_t done = 0;
  cv::Mat flow;
  for (int i = 0; i < n; ++i) {
    for (int j = 0; j < n; ++j) {
      if (i == j) continue;
      if (progress) progress(done, total, "flow " + mf.visemes[i] + " > " + mf.visemes[j]);
      db.checkFlow(i, j);
      // The manifest's max-displacement steers oversampling: a value that is
      // not the flow's (all zeros: no oversampling at all) would pass
      // silently. Stored with three decimals, so it must agree to 0.0005 px.
      db.decode(i, j, flow);
      const double actual = miketalk::maxDisplacement(flow);
      const double stated = mf.maxDisplacement(i, j);
      if (!(std::fabs(actual - stated) <= 0.0005 + 1e-9)) {
        char text[160];
        std::snprintf(text, sizeof text,
                      "manifest [flows] max-displacement of %s > %s is %.3f px but the flow moves %.3f px",
                      mf.visemes[i].c_str(), mf.visemes[j].c_str(), stated, actual);
        throw Error(std::string(text) +
                        "; the manifest was edited or belongs to other flows: rebuild the model with "
                        "miketalk-model build",
                    model->manifestPath());
      }
      ++done;
    }
  }
  if (progress) progress(done, total, "flow database SHA-256");
  const std::string actual = sha256OfFile(db.path(), "flow database");
  if (actual != mf.flow_database_sha256) {
    throw Error("flow database fails its SHA-256 check (the manifest says " +
                    mf.flow_database_sha256.substr(0, 12) + "..., the file has " + actual.substr(0, 12) +
                    "...); rebuild the model with miketalk-model build",
                db.path());
  }
  const ManifestExpressions& e = mf.expressions;
  model->expressions();  // decodes every expression image, mask and used flow
  if (const FlowDatabase* xdb = model->expressionFlowDatabase()) {
    const int m = int(e.names.size()) + 1;
    for (int i = 0; i < m; ++i) {
      for (int j = 0; j < m; ++j) {
        if (i == j) continue;
        xdb->checkFlow(i, j);
        // Only the flows to and from the rest image are used; the others are stored empty.
        if (i != 0 && j != 0 && !xdb->entry(i, j).box.empty()) {
          throw Error("expression flow database stores a flow from '" + e.names[i - 1] + "' to '" +
                          e.names[j - 1] + "'; only flows to and from the rest image belong there: rebuild "
                          "the model with miketalk-model build",
                      xdb->path());
        }
      }
    }
    const std::string xactual = sha256OfFile(xdb->path(), "expression flow database");
    if (xactual != e.flow_database_sha256) {
      throw Error("expression flow database fails its SHA-256 check (the manifest says " +
                      e.flow_database_sha256.substr(0, 12) + "..., the file has " + xactual.substr(0, 12) +
                      "...); rebuild the model with miketalk-model build",
                  xdb->path());
    }
  }
  if (progress) progress(total, total, "done");
}

}  // namespace miketalk
