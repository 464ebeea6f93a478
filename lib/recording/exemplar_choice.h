// SPDX-License-Identifier: LGPL-2.1-or-later
// Which candidate becomes a viseme's image: the medoid of the registered
// candidates' mouth regions (the one with the smallest summed distance to the
// others), so one mistimed or blurred frame does not become the viseme.
#pragma once

#include <vector>

#include <opencv2/core.hpp>

namespace miketalk {

// Index of the medoid of `mouths` (same size and type each) under the L2
// distance; 0 for one image. Ties: the lower index. Empty input: -1.
int medoidIndex(const std::vector<cv::Mat>& mouths);

}  // namespace miketalk
