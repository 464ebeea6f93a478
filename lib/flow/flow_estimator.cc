// SPDX-License-Identifier: LGPL-2.1-or-later
#include "flow/flow_estimator.h"

#include <functional>
#include <map>
#include <sstream>

#include <opencv2/imgproc.hpp>
#include <opencv2/optflow.hpp>
#include <opencv2/video/tracking.hpp>

#include "common/error.h"

namespace miketalk {
namespace {

// A configuration: how to build the OpenCV object, whether it wants colour
// input (RLOF) or grey, and the parameters spelled out for the docs.
struct MethodSpec {
  std::function<cv::Ptr<cv::DenseOpticalFlow>()> make;
  std::string parameters;
  bool wants_colour = false;
};

cv::Ptr<cv::DenseOpticalFlow> dis(int preset, int finest_scale, int patch, int stride, int gd_iters,
                                  int vr_iters, float vr_alpha = 20.f, float vr_delta = 5.f,
                                  float vr_gamma = 10.f) {
  auto d = cv::DISOpticalFlow::create(preset);
  if (finest_scale >= 0) d->setFinestScale(finest_scale);
  if (patch > 0) d->setPatchSize(patch);
  if (stride > 0) d->setPatchStride(stride);
  if (gd_iters > 0) d->setGradientDescentIterations(gd_iters);
  if (vr_iters >= 0) d->setVariationalRefinementIterations(vr_iters);
  d->setVariationalRefinementAlpha(vr_alpha);
  d->setVariationalRefinementDelta(vr_delta);
  d->setVariationalRefinementGamma(vr_gamma);
  d->setUseMeanNormalization(true);
  d->setUseSpatialPropagation(true);
  return d;
}

const std::map<std::string, MethodSpec>& registry() {
  static const std::map<std::string, MethodSpec> methods = {
      {"dis-ultrafast",
       {[] { return dis(cv::DISOpticalFlow::PRESET_ULTRAFAST, -1, -1, -1, -1, -1); },
        "DIS preset ULTRAFAST (finest scale 2, patch 8, stride 4, no variational refinement)"}},
      {"dis-fast",
       {[] { return dis(cv::DISOpticalFlow::PRESET_FAST, -1, -1, -1, -1, -1); },
        "DIS preset FAST (finest scale 2, patch 8, stride 4, 5 variational refinement iterations)"}},
      {"dis-medium",
       {[] { return dis(cv::DISOpticalFlow::PRESET_MEDIUM, -1, -1, -1, -1, -1); },
        "DIS preset MEDIUM (finest scale 1, patch 12, stride 3, 25 descent iterations, 5 VR iterations)"}},
      {"dis-fine",
       {[] { return dis(cv::DISOpticalFlow::PRESET_MEDIUM, 0, 8, 3, 25, 5); },
        "DIS finest scale 0, patch 8, stride 3, 25 descent iterations, 5 VR iterations"}},
      {"dis-fine-vr10",
       {[] { return dis(cv::DISOpticalFlow::PRESET_MEDIUM, 0, 8, 3, 25, 10); },
        "DIS finest scale 0, patch 8, stride 3, 25 descent iterations, 10 VR iterations"}},
      {"dis-fine-smooth",
       {[] { return dis(cv::DISOpticalFlow::PRESET_MEDIUM, 0, 8, 3, 25, 10, 40.f); },
        "DIS finest scale 0, patch 8, stride 3, 25 descent iterations, 10 VR iterations, VR alpha 40"}},
      {"dis-fine-p12",
       {[] { return dis(cv::DISOpticalFlow::PRESET_MEDIUM, 0, 12, 4, 25, 10); },
        "DIS finest scale 0, patch 12, stride 4, 25 descent iterations, 10 VR iterations"}},
      {"farneback",
       {[] { return cv::FarnebackOpticalFlow::create(5, 0.5, false, 13, 10, 5, 1.1); },
        "Farneback 5 levels, pyramid scale 0.5, window 13, 10 iterations, polyN 5, sigma 1.1"}},
      {"farneback-wide",
       {[] { return cv::FarnebackOpticalFlow::create(6, 0.5, false, 21, 10, 7, 1.5); },
        "Farneback 6 levels, pyramid scale 0.5, window 21, 10 iterations, polyN 7, sigma 1.5"}},
      {"pcaflow",
       {[] { return cv::optflow::createOptFlow_PCAFlow(); },
        "optflow PCAFlow, OpenCV defaults (basis 18x14, no learnt prior)"}},
      {"deepflow",
       {[] { return cv::optflow::createOptFlow_DeepFlow(); },
        "optflow DeepFlow, OpenCV defaults (sigma 0.6, alpha 1, delta 0.5, gamma 5, downscale 0.95)"}},
      {"dualtvl1",
       {[] { return cv::optflow::createOptFlow_DualTVL1(); },
        "optflow DualTVL1, OpenCV defaults (tau 0.25, lambda 0.15, 5 scales, 5 warps)"}},
      {"rlof",
       {[] { return cv::optflow::DenseRLOFOpticalFlow::create(); },
        "optflow dense RLOF, OpenCV defaults (grid 6x6, EPIC interpolation, forward-backward 1 px)", true}},
  };
  return methods;
}

class OpenCvFlowEstimator final : public FlowEstimator {
 public:
  OpenCvFlowEstimator(std::string name, const MethodSpec& spec)
      : name_(std::move(name)), spec_(spec), flow_(spec.make()) {}

  void compute(const cv::Mat& from, const cv::Mat& to, cv::Mat& flow) override {
    if (from.size() != to.size() || from.type() != to.type() || from.empty()) {
      throw Error("optical flow needs two non-empty images of one size and type", name_);
    }
    prepare(from, from_in_);
    prepare(to, to_in_);
    flow.create(from.size(), CV_32FC2);
    // Start from zero: DIS and Farneback read `flow` as an initial guess
    // only when asked to, but a stale buffer must never leak into a result.
    flow.setTo(cv::Scalar::all(0));
    flow_->calc(from_in_, to_in_, flow);
  }

  const std::string& name() const override { return name_; }
  std::string parameters() const override { return spec_.parameters; }

 private:
  void prepare(const cv::Mat& in, cv::Mat& out) const {
    if (spec_.wants_colour) {
      if (in.channels() == 3)
        out = in;
      else
        cv::cvtColor(in, out, cv::COLOR_GRAY2BGR);
    } else {
      if (in.channels() == 1)
        out = in;
      else
        cv::cvtColor(in, out, cv::COLOR_BGR2GRAY);
    }
  }

  std::string name_;
  MethodSpec spec_;
  cv::Ptr<cv::DenseOpticalFlow> flow_;
  cv::Mat from_in_, to_in_;
};

}  // namespace

std::unique_ptr<FlowEstimator> FlowEstimator::create(const std::string& name) {
  const auto& methods = registry();
  auto it = methods.find(name);
  if (it == methods.end()) {
    std::ostringstream known;
    for (const auto& m : flowMethodNames()) known << (known.tellp() > 0 ? ", " : "") << m;
    throw Error("unknown optical-flow method; use one of " + known.str(), name);
  }
  return std::make_unique<OpenCvFlowEstimator>(name, it->second);
}

const char* FlowEstimator::defaultMethod() { return "dis-fine-vr10"; }

const std::vector<std::string>& flowMethodNames() {
  static const std::vector<std::string> names = {
      "dis-ultrafast", "dis-fast",  "dis-medium",     "dis-fine", "dis-fine-vr10", "dis-fine-smooth",
      "dis-fine-p12",  "farneback", "farneback-wide", "pcaflow",  "rlof",          "deepflow",
      "dualtvl1"};
  return names;
}

}  // namespace miketalk
