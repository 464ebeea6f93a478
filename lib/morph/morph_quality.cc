// SPDX-License-Identifier: LGPL-2.1-or-later
#include "morph/morph_quality.h"

#include <algorithm>
#include <atomic>
#include <map>
#include <mutex>

#include <opencv2/core/utility.hpp>

#include "common/error.h"
#include "morph/image_metrics.h"
#include "morph/morpher.h"

namespace miketalk::morph {

std::vector<std::pair<int, int>> allOrderedPairs(const FaceModel& model) {
  std::vector<std::pair<int, int>> pairs;
  const int n = int(model.visemes().size());
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j)
      if (i != j) pairs.emplace_back(i, j);
  return pairs;
}

void checkModelMatchesTruth(const FaceModel& model, const SyntheticTruth& truth) {
  const FaceModel& t = *truth.model();
  if (model.size() != t.size())
    throw Error("The model's image size differs from the synthetic subject's; measure at the model's size.",
                model.directory());
  for (size_t v = 0; v < model.visemes().size(); ++v) {
    const std::string& name = model.visemes()[v];
    const int k = t.visemeIndex(name);
    if (k < 0)
      throw Error("The model has a viseme the synthetic subject does not know.",
                  model.directory() + ": " + name);
    if (cv::norm(model.image(int(v)), t.image(k), cv::NORM_INF) != 0.0)
      throw Error("The model's viseme image is not the synthetic subject's current render of it (PSNR " +
                      std::to_string(psnr(model.image(int(v)), t.image(k))) +
                      " dB): the model was built from another version of the subject; rebuild it.",
                  model.directory() + ": viseme " + name);
  }
}

std::vector<std::pair<int, int>> spreadPairs(const std::vector<std::pair<int, int>>& pairs, size_t n) {
  if (n == 0 || n >= pairs.size()) return pairs;
  std::vector<std::pair<int, int>> out;
  for (size_t k = 0; k < n; ++k) out.push_back(pairs[k * pairs.size() / n]);
  return out;
}

std::vector<QualityRow> measureMorphQuality(const std::shared_ptr<const FaceModel>& model,
                                            const SyntheticTruth& truth,
                                            const std::vector<std::pair<int, int>>& pairs,
                                            const std::vector<double>& alphas, const MorphOptions& options,
                                            const std::function<void(size_t, size_t)>& progress) {
  std::vector<QualityRow> rows(pairs.size() * alphas.size());
  const cv::Rect mouth = truth.mouthBox();
  std::atomic<size_t> done{0};
  std::mutex progressLock;
  cv::parallel_for_(cv::Range(0, int(pairs.size())), [&](const cv::Range& range) {
    Morpher morpher(model, options);
    morpher.setParallel(false);  // the pairs are the parallel work
    cv::Mat morph, dissolve, real;
    for (int p = range.start; p < range.end; ++p) {
      const auto [i, j] = pairs[size_t(p)];
      const cv::Mat &i0 = model->image(i), &i1 = model->image(j);
      const double ends = std::min(sharpness(i0, mouth), sharpness(i1, mouth));
      for (size_t k = 0; k < alphas.size(); ++k) {
        const double alpha = alphas[k];
        morpher.render(i, j, alpha, morph);
        crossDissolve(i0, i1, alpha, dissolve);
        truth.inBetween(model->visemes()[size_t(i)], model->visemes()[size_t(j)], alpha, real);
        QualityRow& r = rows[size_t(p) * alphas.size() + k];
        r.i = i;
        r.j = j;
        r.alpha = alpha;
        r.morphPsnr = psnr(morph, real);
        r.dissolvePsnr = psnr(dissolve, real);
        r.morphSsim = ssim(morph, real);
        r.dissolveSsim = ssim(dissolve, real);
        r.morphSsimMouth = ssim(morph, real, mouth);
        r.dissolveSsimMouth = ssim(dissolve, real, mouth);
        r.morphSharpness = sharpness(morph, mouth);
        r.truthSharpness = sharpness(real, mouth);
        r.endpointSharpness = ends;
      }
      const size_t n = ++done;
      if (progress) {
        std::lock_guard<std::mutex> lock(progressLock);
        progress(n, pairs.size());
      }
    }
  });
  return rows;
}

std::vector<PairGain> pairGains(const std::vector<QualityRow>& rows) {
  std::map<std::pair<int, int>, std::pair<PairGain, int>> acc;
  for (const QualityRow& r : rows) {
    auto& [g, n] = acc.try_emplace({r.i, r.j}, PairGain{r.i, r.j, 0, 0, 0}, 0).first->second;
    g.morphPsnr += r.morphPsnr;
    g.dissolvePsnr += r.dissolvePsnr;
    ++n;
  }
  std::vector<PairGain> out;
  for (auto& [key, v] : acc) {
    PairGain g = v.first;
    g.morphPsnr /= v.second;
    g.dissolvePsnr /= v.second;
    g.gainDb = g.morphPsnr - g.dissolvePsnr;
    out.push_back(g);
  }
  std::sort(out.begin(), out.end(), [](const PairGain& a, const PairGain& b) { return a.gainDb < b.gainDb; });
  return out;
}

QualitySummary summarize(const std::vector<QualityRow>& rows) {
  QualitySummary s;
  if (rows.empty()) return s;
  s.frames = rows.size();
  s.minSharpnessVsEndpoints = 1e300;
  size_t better = 0;
  for (const QualityRow& r : rows) {
    s.meanMorphPsnr += r.morphPsnr;
    s.meanDissolvePsnr += r.dissolvePsnr;
    s.meanMorphSsim += r.morphSsim;
    s.meanDissolveSsim += r.dissolveSsim;
    s.meanMorphSsimMouth += r.morphSsimMouth;
    s.meanDissolveSsimMouth += r.dissolveSsimMouth;
    const double vsEnds = r.morphSharpness / r.endpointSharpness;
    s.meanSharpnessVsEndpoints += vsEnds;
    s.minSharpnessVsEndpoints = std::min(s.minSharpnessVsEndpoints, vsEnds);
    s.meanSharpnessVsTruth += r.morphSharpness / r.truthSharpness;
    better += r.morphPsnr > r.dissolvePsnr;
  }
  const double n = double(rows.size());
  s.meanMorphPsnr /= n;
  s.meanDissolvePsnr /= n;
  s.meanMorphSsim /= n;
  s.meanDissolveSsim /= n;
  s.meanMorphSsimMouth /= n;
  s.meanDissolveSsimMouth /= n;
  s.meanSharpnessVsEndpoints /= n;
  s.meanSharpnessVsTruth /= n;
  s.framesMorphBetter = double(better) / n;
  const std::vector<PairGain> gains = pairGains(rows);
  s.pairs = gains.size();
  s.minGainDb = gains.front().gainDb;
  s.pairsMorphBetter =
      double(std::count_if(gains.begin(), gains.end(), [](const PairGain& g) { return g.gainDb > 0; })) /
      double(gains.size());
  return s;
}

}  // namespace miketalk::morph
