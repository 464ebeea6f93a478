// SPDX-License-Identifier: LGPL-2.1-or-later
#include "recording/exemplar_choice.h"

#include <limits>

namespace miketalk {

int medoidIndex(const std::vector<cv::Mat>& mouths) {
  const size_t n = mouths.size();
  if (n == 0) return -1;
  std::vector<double> sum(n, 0.0);
  for (size_t a = 0; a < n; ++a) {
    for (size_t b = a + 1; b < n; ++b) {
      const double d = cv::norm(mouths[a], mouths[b], cv::NORM_L2);
      sum[a] += d, sum[b] += d;
    }
  }
  int best = 0;
  for (size_t k = 1; k < n; ++k) {
    if (sum[k] < sum[size_t(best)]) best = int(k);
  }
  return best;
}

}  // namespace miketalk
