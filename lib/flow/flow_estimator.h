// SPDX-License-Identifier: LGPL-2.1-or-later
// Dense optical flow between two images through OpenCV (paper 5.2): the
// correspondence map C_01, for each pixel p of I0 the displacement to its
// correspondent in I1. Methods are named configurations (method + parameters)
// so that the builder, the evaluation tool and the manifest all speak of the
// same thing; docs/optical-flow.md holds the measurements that chose the default.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

namespace miketalk {

class FlowEstimator {
 public:
  virtual ~FlowEstimator() = default;

  // Creates the named configuration (see flowMethodNames()). Throws
  // miketalk::Error naming the method when it is unknown.
  static std::unique_ptr<FlowEstimator> create(const std::string& name);

  // The configuration the default model is built with (chosen by measurement).
  static const char* defaultMethod();

  // C_01 of two images of one size (CV_8UC3 BGR or CV_8UC1) into `flow`
  // (CV_32FC2, from's size). Runs in the calling thread's OpenCV parallel
  // context: with cv::setNumThreads(1) the result does not depend on the
  // machine's core count.
  virtual void compute(const cv::Mat& from, const cv::Mat& to, cv::Mat& flow) = 0;

  // Name and a readable account of the parameters, for tables and manifests.
  virtual const std::string& name() const = 0;
  virtual std::string parameters() const = 0;
};

// Every configuration create() accepts, fastest family first.
const std::vector<std::string>& flowMethodNames();

}  // namespace miketalk
