// SPDX-License-Identifier: LGPL-2.1-or-later
// Which horizontal bands of a frame changed since the previous frame. vismorph
// converts only those bands to the output format (consecutive frames of a
// talking face differ only around the mouth) and copies the others from its
// previous output; the result is byte for byte the full-frame conversion as
// long as each band is converted on its own rows only.
#pragma once

#include <opencv2/core.hpp>

#include <vector>

namespace miketalk {

struct RowBand {
  int y0 = 0;    // first row
  int rows = 0;  // band_rows, or fewer for the last band
  bool changed = true;
};

// Splits `current`'s rows into bands of `band_rows` (the last one shorter when
// the height is not a multiple) and marks the bands whose bytes differ from
// `previous`. With no comparable previous frame (empty, or another size or
// type) every band is changed. `out` is reused, so a frame loop allocates
// nothing. band_rows > 0.
void findChangedBands(const cv::Mat& current, const cv::Mat& previous, int band_rows,
                      std::vector<RowBand>& out);

}  // namespace miketalk
