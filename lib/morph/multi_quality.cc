// SPDX-License-Identifier: LGPL-2.1-or-later
#include "morph/multi_quality.h"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <mutex>
#include <random>

#include <opencv2/core/utility.hpp>

#include "common/error.h"
#include "morph/image_metrics.h"
#include "morph/morph_quality.h"
#include "morph/morpher.h"

namespace miketalk::morph {

namespace {
// Uniform in (0, 1]: 53 random bits.
double unit(std::mt19937_64& rng) { return (double(rng() >> 11) + 1.0) * (1.0 / 9007199254740992.0); }
}  // namespace

std::vector<std::vector<VisemeWeight>> randomBlends(const FaceModel& model, int visemes, size_t count,
                                                    uint64_t seed) {
  const int n = int(model.visemes().size());
  if (visemes < 1 || visemes > kMaxBlend || visemes > n)
    throw Error(
        "A random blend takes 1 to " + std::to_string(std::min(n, kMaxBlend)) + " visemes of the model.",
        std::to_string(visemes) + " asked");
  std::mt19937_64 rng(seed);
  std::vector<std::vector<VisemeWeight>> out;
  for (size_t b = 0; b < count; ++b) {
    std::vector<VisemeWeight> blend;
    double sum = 0;
    while (int(blend.size()) < visemes) {
      const int v = int(rng() % uint64_t(n));
      if (std::any_of(blend.begin(), blend.end(), [&](const VisemeWeight& e) { return e.viseme == v; }))
        continue;
      const double e = -std::log(unit(rng));
      blend.push_back({v, e});
      sum += e;
    }
    for (VisemeWeight& e : blend) e.weight /= sum;
    out.push_back(blend);
  }
  return out;
}

void trueBlend(const FaceModel& model, const SyntheticTruth& truth, const std::vector<VisemeWeight>& blend,
               cv::Mat& out) {
  synth::Articulation pose;
  float* p = &pose.jaw_open;
  constexpr int kParams = sizeof(synth::Articulation) / sizeof(float);
  for (const VisemeWeight& e : blend) {
    const synth::Articulation& a = synth::visemeArticulation(model.visemes().at(size_t(e.viseme)));
    const float* q = &a.jaw_open;
    for (int k = 0; k < kParams; ++k) p[k] += float(e.weight) * q[k];
  }
  truth.face().render(pose, out);
}

void blendDissolve(const FaceModel& model, const std::vector<VisemeWeight>& blend, cv::Mat& out) {
  cv::Mat acc(model.size(), CV_32FC3, cv::Scalar::all(0));
  for (const VisemeWeight& e : blend) {
    cv::Mat f;
    model.image(e.viseme).convertTo(f, CV_32FC3, e.weight);
    acc += f;
  }
  acc.convertTo(out, CV_8UC3);  // saturate_cast rounds to nearest
}

std::vector<MultiQualityRow> measureMultiQuality(const std::shared_ptr<const FaceModel>& model,
                                                 const SyntheticTruth& truth,
                                                 const std::vector<std::vector<VisemeWeight>>& blends,
                                                 const MorphOptions& options,
                                                 const std::function<void(size_t, size_t)>& progress,
                                                 double weightFloor, double occlusionPx) {
  checkModelMatchesTruth(*model, truth);
  std::vector<MultiQualityRow> rows(blends.size());
  const cv::Rect mouth = truth.mouthBox();
  std::atomic<size_t> done{0};
  std::mutex progressLock;
  cv::parallel_for_(cv::Range(0, int(blends.size())), [&](const cv::Range& range) {
    // The default (own flows), and through a reference by each rule.
    MultiMorphOptions rule, through, largest, smallest, unfloored, noLayer;
    rule.morph = through.morph = largest.morph = smallest.morph = unfloored.morph = noLayer.morph = options;
    rule.occlusionPx = unfloored.occlusionPx = occlusionPx;
    noLayer.weightFloor = weightFloor;
    noLayer.occlusionPx = 0;
    rule.weightFloor = through.weightFloor = largest.weightFloor = smallest.weightFloor = weightFloor;
    unfloored.weightFloor = 0;
    through.flows = largest.flows = smallest.flows = WarpFlows::kThroughReference;
    largest.reference = ReferenceRule::kLargestWeight;
    smallest.reference = ReferenceRule::kSmallestWeight;
    MultiMorpher multi(model, rule), multiThrough(model, through), multiLarge(model, largest),
        multiSmall(model, smallest), multiUnfloored(model, unfloored), multiNoLayer(model, noLayer);
    multiNoLayer.setParallel(false);
    multi.setParallel(false);
    multiUnfloored.setParallel(false);
    multiThrough.setParallel(false);
    multiLarge.setParallel(false);
    multiSmall.setParallel(false);
    Morpher pair(model, options);
    pair.setParallel(false);
    cv::Mat real, img;
    for (int b = range.start; b < range.end; ++b) {
      const std::vector<VisemeWeight>& blend = blends[size_t(b)];
      MultiQualityRow& row = rows[size_t(b)];
      row.blend = blend;
      trueBlend(*model, truth, blend, real);
      multi.render(blend, img);
      row.multiPsnr = psnr(img, real, mouth);
      row.multiSsim = ssim(img, real, mouth);
      multiUnfloored.render(blend, img);
      row.unflooredPsnr = psnr(img, real, mouth);
      multiNoLayer.render(blend, img);
      row.noLayerPsnr = psnr(img, real, mouth);
      multiThrough.render(blend, img);
      row.throughRefPsnr = psnr(img, real, mouth);
      multiSmall.render(blend, img);
      row.smallestRefPsnr = psnr(img, real, mouth);
      multiLarge.render(blend, img);
      row.largestRefPsnr = psnr(img, real, mouth);
      blendDissolve(*model, blend, img);
      row.dissolvePsnr = psnr(img, real, mouth);
      row.dissolveSsim = ssim(img, real, mouth);
      row.best2Psnr = -1;
      for (size_t k = 0; k < blend.size(); ++k)
        for (size_t l = k + 1; l < blend.size(); ++l) {
          const double alpha = blend[l].weight / (blend[k].weight + blend[l].weight);
          pair.render(blend[k].viseme, blend[l].viseme, alpha, img);
          const double p = psnr(img, real, mouth);
          if (p > row.best2Psnr) {
            row.best2Psnr = p;
            row.best2Ssim = ssim(img, real, mouth);
          }
        }
      const size_t d = ++done;
      if (progress) {
        std::lock_guard<std::mutex> lock(progressLock);
        progress(d, blends.size());
      }
    }
  });
  return rows;
}

MultiQualitySummary summarizeMulti(const std::vector<MultiQualityRow>& rows) {
  MultiQualitySummary s;
  s.blends = rows.size();
  if (rows.empty()) return s;
  s.minGainDb = 1e9;
  size_t gain4 = 0, beatsD = 0, beats2 = 0, largestGain4 = 0, throughGain4 = 0, unflooredGain4 = 0,
         noLayerGain4 = 0;
  for (const MultiQualityRow& r : rows) {
    s.meanMultiPsnr += r.multiPsnr;
    s.meanDissolvePsnr += r.dissolvePsnr;
    s.meanBest2Psnr += r.best2Psnr;
    s.meanSmallestRefPsnr += r.smallestRefPsnr;
    s.meanLargestRefPsnr += r.largestRefPsnr;
    s.meanThroughRefPsnr += r.throughRefPsnr;
    throughGain4 += r.throughRefPsnr - r.dissolvePsnr >= 4.0;
    s.meanUnflooredPsnr += r.unflooredPsnr;
    unflooredGain4 += r.unflooredPsnr - r.dissolvePsnr >= 4.0;
    s.meanNoLayerPsnr += r.noLayerPsnr;
    noLayerGain4 += r.noLayerPsnr - r.dissolvePsnr >= 4.0;
    largestGain4 += r.largestRefPsnr - r.dissolvePsnr >= 4.0;
    s.meanMultiSsim += r.multiSsim;
    s.meanDissolveSsim += r.dissolveSsim;
    s.meanBest2Ssim += r.best2Ssim;
    const double g = r.multiPsnr - r.dissolvePsnr;
    s.minGainDb = std::min(s.minGainDb, g);
    gain4 += g >= 4.0;
    beatsD += g > 0;
    beats2 += r.multiPsnr > r.best2Psnr;
  }
  const double n = double(rows.size());
  s.meanMultiPsnr /= n;
  s.meanDissolvePsnr /= n;
  s.meanBest2Psnr /= n;
  s.meanSmallestRefPsnr /= n;
  s.meanLargestRefPsnr /= n;
  s.meanThroughRefPsnr /= n;
  s.fractionThroughRefGain4Db = double(throughGain4) / n;
  s.meanUnflooredPsnr /= n;
  s.fractionUnflooredGain4Db = double(unflooredGain4) / n;
  s.meanNoLayerPsnr /= n;
  s.fractionNoLayerGain4Db = double(noLayerGain4) / n;
  s.fractionLargestRefGain4Db = double(largestGain4) / n;
  s.meanMultiSsim /= n;
  s.meanDissolveSsim /= n;
  s.meanBest2Ssim /= n;
  s.meanGainDb = s.meanMultiPsnr - s.meanDissolvePsnr;
  s.fractionGain4Db = double(gain4) / n;
  s.fractionBeatsDissolve = double(beatsD) / n;
  s.fractionBeatsBest2 = double(beats2) / n;
  return s;
}

}  // namespace miketalk::morph
