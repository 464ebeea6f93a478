// SPDX-License-Identifier: LGPL-2.1-or-later
// Decoding a face model's viseme images (PNG) into BGR, through libpng.
//
// Why not OpenCV's imgcodecs: Debian's libopencv_imgcodecs links GDAL and HDF5
// (about 140 shared libraries of their own), so every process that loads the
// plugin paid for a GIS stack to read a few PNGs (issue 14, section 1;
// docs/architecture.md, "What loading the plugin costs"). The tools that
// write or read other image formats keep imgcodecs.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

namespace miketalk {

// The PNG in `bytes` as an 8-bit, 3-channel BGR image, the pixels exactly
// those cv::imdecode(bytes, cv::IMREAD_COLOR) gives: 16-bit samples keep
// their high byte, alpha is dropped (not composited), grey is replicated into
// the three channels, palettes and low bit depths are expanded, and no gamma
// or colour-space conversion is made. `expected` is the size the manifest
// promised (checked against the header before anything is allocated). Throws
// miketalk::Error naming `path` when the bytes are not a PNG of that size or
// are damaged; `what` names the image in the message ("viseme image of 'aa'").
cv::Mat decodePngBgr(const std::vector<uint8_t>& bytes, cv::Size expected, const std::string& path,
                     const std::string& what);

}  // namespace miketalk
