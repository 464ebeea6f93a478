// SPDX-License-Identifier: LGPL-2.1-or-later
#include "morph/changed_bands.h"

#include <algorithm>
#include <cstring>

namespace miketalk {

void findChangedBands(const cv::Mat& current, const cv::Mat& previous, int band_rows,
                      std::vector<RowBand>& out) {
  out.clear();
  const bool comparable =
      !previous.empty() && previous.size() == current.size() && previous.type() == current.type();
  const size_t row_bytes = static_cast<size_t>(current.cols) * current.elemSize();
  for (int y0 = 0; y0 < current.rows; y0 += band_rows) {
    RowBand band;
    band.y0 = y0;
    band.rows = std::min(band_rows, current.rows - y0);
    band.changed = !comparable;
    for (int y = y0; !band.changed && y < y0 + band.rows; ++y)
      band.changed = std::memcmp(current.ptr(y), previous.ptr(y), row_bytes) != 0;
    out.push_back(band);
  }
}

}  // namespace miketalk
