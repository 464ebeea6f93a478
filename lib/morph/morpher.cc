// SPDX-License-Identifier: LGPL-2.1-or-later
#include "morph/morpher.h"

#include <array>
#include <cstdint>
#include <string>

#include "common/error.h"

namespace miketalk {

namespace {
// Consecutive frames share a transition, and a sentence revisits a few
// pairs; eight prepared pairs (about 16 bytes per region pixel each) cover
// that without holding N^2 flows.
constexpr size_t kCachedPairs = 8;
}  // namespace

struct Morpher::Impl {
  struct Entry {
    int i = -1, j = -1;
    uint64_t lastUse = 0;
    morph::MorphPair pair;
  };
  std::shared_ptr<const FaceModel> model;
  morph::MorphOptions options;
  bool parallel = true;
  uint64_t clock = 0;
  std::array<Entry, kCachedPairs> cache;
  cv::Mat flow01, flow10;  // decode buffers, reused for every pair
  morph::MorphRenderer renderer;

  const morph::MorphPair& pairFor(int i, int j) {
    Entry* victim = &cache[0];
    for (Entry& e : cache) {
      if (e.i == i && e.j == j) {
        e.lastUse = ++clock;
        return e.pair;
      }
      if (e.lastUse < victim->lastUse) victim = &e;
    }
    model->flow(i, j, flow01);
    model->flow(j, i, flow10);
    victim->i = victim->j = -1;  // stays unusable if prepare() throws
    victim->pair.prepare(model->image(i), model->image(j), flow01, flow10, options, parallel);
    victim->i = i;
    victim->j = j;
    victim->lastUse = ++clock;
    return victim->pair;
  }
};

Morpher::Morpher(std::shared_ptr<const FaceModel> model) : Morpher(std::move(model), morph::MorphOptions()) {}

Morpher::Morpher(std::shared_ptr<const FaceModel> model, const morph::MorphOptions& options)
    : impl_(std::make_unique<Impl>()) {
  if (!model) throw Error("Morpher needs a face model; load one with FaceModel::load().");
  impl_->model = std::move(model);
  impl_->options = options;
}

Morpher::~Morpher() = default;

const FaceModel& Morpher::model() const { return *impl_->model; }

void Morpher::setParallel(bool allowed) { impl_->parallel = allowed; }

void Morpher::render(int i, int j, double alpha, cv::Mat& out) {
  const int n = int(impl_->model->visemes().size());
  if (i < 0 || i >= n || j < 0 || j >= n)
    throw Error("Viseme index out of range; the model has " + std::to_string(n) + " visemes.",
                "transition " + std::to_string(i) + " -> " + std::to_string(j));
  if (!(alpha >= 0.0 && alpha <= 1.0))
    throw Error("The morph parameter alpha must lie in [0, 1].", "alpha = " + std::to_string(alpha));
  if (i == j) {
    const cv::Mat& img = impl_->model->image(i);
    out.create(img.size(), CV_8UC3);
    img.copyTo(out);
    return;
  }
  impl_->renderer.render(impl_->pairFor(i, j), alpha, out, impl_->parallel);
}

}  // namespace miketalk
