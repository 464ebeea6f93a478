// SPDX-License-Identifier: LGPL-2.1-or-later
// decodePngBgr (libpng) gives the pixels imgcodecs gives, byte for byte: on
// every image of the default model, and on the PNG kinds a model might hold
// (grey, 1-bit, alpha, 16-bit), and refuses damaged files with a message.
#include <gtest/gtest.h>

#include <glib.h>

#include <cstring>
#include <string>
#include <vector>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "common/data_dir.h"
#include "common/error.h"
#include "model/manifest.h"
#include "model/model_files.h"
#include "model/png_decode.h"

using namespace miketalk;

namespace {

// Same size, type and bytes.
void expectIdentical(const cv::Mat& a, const cv::Mat& b, const std::string& what) {
  ASSERT_EQ(a.size(), b.size()) << what;
  ASSERT_EQ(a.type(), b.type()) << what;
  ASSERT_EQ(a.type(), CV_8UC3) << what;
  for (int y = 0; y < a.rows; ++y)
    ASSERT_EQ(std::memcmp(a.ptr(y), b.ptr(y), size_t(a.cols) * 3), 0) << what << ": row " << y;
}

std::vector<uint8_t> encode(const cv::Mat& image, const std::vector<int>& params = {}) {
  std::vector<uint8_t> bytes;
  EXPECT_TRUE(cv::imencode(".png", image, bytes, params));
  return bytes;
}

// A picture with every byte value in each channel, so that a swapped channel
// or a shifted sample shows.
cv::Mat gradient(cv::Size size) {
  cv::Mat img(size, CV_8UC3);
  for (int y = 0; y < size.height; ++y)
    for (int x = 0; x < size.width; ++x)
      img.at<cv::Vec3b>(y, x) =
          cv::Vec3b(uchar((x * 7 + y) & 255), uchar((y * 5 + 3 * x) & 255), uchar(x ^ y));
  return img;
}

void expectLikeImgcodecs(const std::vector<uint8_t>& bytes, const std::string& what) {
  const cv::Mat reference = cv::imdecode(bytes, cv::IMREAD_COLOR);
  ASSERT_FALSE(reference.empty()) << what;
  expectIdentical(decodePngBgr(bytes, reference.size(), what, what), reference, what);
}

}  // namespace

TEST(PngDecode, DefaultModelImagesAreByteIdenticalToImgcodecs) {
  const std::string dir = defaultModelDir();
  const Manifest manifest = Manifest::read(dir + "/" + kManifestName);
  ASSERT_EQ(manifest.images.size(), 16u);
  for (const std::string& name : manifest.images) {
    const std::vector<uint8_t> bytes = readModelFile(dir + "/" + name, name);
    const cv::Mat reference = cv::imdecode(bytes, cv::IMREAD_COLOR);
    ASSERT_EQ(reference.size(), manifest.size) << name;
    expectIdentical(decodePngBgr(bytes, manifest.size, name, name), reference, name);
  }
}

TEST(PngDecode, ColourImageIsByteIdentical) { expectLikeImgcodecs(encode(gradient({37, 22})), "BGR 8-bit"); }

TEST(PngDecode, CompressionSettingsChangeNothing) {
  const cv::Mat img = gradient({37, 22});
  expectLikeImgcodecs(encode(img, {cv::IMWRITE_PNG_STRATEGY, cv::IMWRITE_PNG_STRATEGY_FILTERED}), "filtered");
  expectLikeImgcodecs(encode(img, {cv::IMWRITE_PNG_COMPRESSION, 0}), "uncompressed");
}

TEST(PngDecode, GreyImageIsReplicatedLikeImgcodecs) {
  cv::Mat grey;
  cv::cvtColor(gradient({20, 10}), grey, cv::COLOR_BGR2GRAY);
  expectLikeImgcodecs(encode(grey), "grey 8-bit");
  cv::Mat bilevel = grey > 128;
  expectLikeImgcodecs(encode(bilevel, {cv::IMWRITE_PNG_BILEVEL, 1}), "grey 1-bit");
}

TEST(PngDecode, AlphaIsDroppedLikeImgcodecs) {
  cv::Mat bgra;
  cv::cvtColor(gradient({20, 10}), bgra, cv::COLOR_BGR2BGRA);
  for (int y = 0; y < bgra.rows; ++y)
    for (int x = 0; x < bgra.cols; ++x) bgra.at<cv::Vec4b>(y, x)[3] = uchar(x * 12);
  expectLikeImgcodecs(encode(bgra), "BGRA 8-bit");
}

TEST(PngDecode, SixteenBitKeepsTheHighByteLikeImgcodecs) {
  cv::Mat wide;
  gradient({20, 10}).convertTo(wide, CV_16UC3, 257.0);
  wide += cv::Scalar(3, 200, 77);  // low bytes that must not round the high one
  expectLikeImgcodecs(encode(wide), "BGR 16-bit");
}

TEST(PngDecode, RefusesAnImageOfAnotherSize) {
  const std::vector<uint8_t> bytes = encode(gradient({20, 10}));
  try {
    decodePngBgr(bytes, cv::Size(20, 12), "/m/00-p.png", "viseme image of 'p'");
    FAIL() << "no error";
  } catch (const Error& e) {
    EXPECT_STREQ(e.what(),
                 "viseme image of 'p' is 20x10 but the manifest says 20x12; every viseme image must have the "
                 "model's size");
    EXPECT_EQ(e.where(), "/m/00-p.png");
  }
}

TEST(PngDecode, RefusesATruncatedImage) {
  std::vector<uint8_t> bytes = encode(gradient({20, 10}));
  bytes.resize(bytes.size() / 2);
  try {
    decodePngBgr(bytes, cv::Size(20, 10), "/m/00-p.png", "viseme image of 'p'");
    FAIL() << "no error";
  } catch (const Error& e) {
    EXPECT_STREQ(
        e.what(),
        "viseme image of 'p' cannot be decoded as a PNG (libpng: the file ends inside the image data); "
        "rebuild the model");
  }
}

TEST(PngDecode, RefusesADamagedChecksum) {
  std::vector<uint8_t> bytes = encode(gradient({20, 10}));
  bytes[30] ^= 0x40;  // IHDR's CRC (bytes 29..32)
  try {
    decodePngBgr(bytes, cv::Size(20, 10), "/m/00-p.png", "viseme image of 'p'");
    FAIL() << "no error";
  } catch (const Error& e) {
    EXPECT_STREQ(
        e.what(),
        "viseme image of 'p' cannot be decoded as a PNG (libpng: IHDR: CRC error); rebuild the model");
  }
}
