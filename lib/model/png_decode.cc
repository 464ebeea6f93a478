// SPDX-License-Identifier: LGPL-2.1-or-later
#include "model/png_decode.h"

#include <png.h>

#include <csetjmp>
#include <cstdio>
#include <cstring>

#include "common/error.h"
#include "model/model_files.h"

namespace miketalk {
namespace {

// What the longjmp-guarded reader sees: plain data only (no object with a
// destructor may live in a frame that longjmp leaves).
struct PngSource {
  const uint8_t* data;
  size_t size;
  size_t pos;
  char error[200];  // libpng's message when it gave up
};

void readFromMemory(png_structp png, png_bytep out, png_size_t length) {
  auto* src = static_cast<PngSource*>(png_get_io_ptr(png));
  if (length > src->size - src->pos) png_error(png, "the file ends inside the image data");
  std::memcpy(out, src->data + src->pos, length);
  src->pos += length;
}

void onError(png_structp png, png_const_charp message) {
  auto* src = static_cast<PngSource*>(png_get_error_ptr(png));
  std::snprintf(src->error, sizeof src->error, "%s", message != nullptr ? message : "unknown error");
  png_longjmp(png, 1);
}

// Warnings (an unknown ancillary chunk, a doubtful colour profile) do not
// change the pixels; imgcodecs ignores them too.
void onWarning(png_structp, png_const_charp) {}

// Decodes into `rows` (height pointers to width * 3 bytes each). The
// transforms are imgcodecs' for IMREAD_COLOR (OpenCV 4.6, PngDecoder::readData)
// in the same order, so the same libpng produces the same bytes. Returns false
// with src->error set. Only plain data here: libpng reports errors by longjmp.
bool decodeRows(PngSource* src, png_bytep* rows, png_uint_32 width, png_uint_32 height) {
  png_structp png = png_create_read_struct(PNG_LIBPNG_VER_STRING, src, onError, onWarning);
  if (png == nullptr) {
    std::snprintf(src->error, sizeof src->error, "libpng could not start (out of memory)");
    return false;
  }
  png_infop info = png_create_info_struct(png);
  if (info == nullptr) {
    png_destroy_read_struct(&png, nullptr, nullptr);
    std::snprintf(src->error, sizeof src->error, "libpng could not start (out of memory)");
    return false;
  }
  if (setjmp(png_jmpbuf(png)) != 0) {
    png_destroy_read_struct(&png, &info, nullptr);
    return false;
  }
  png_set_read_fn(png, src, readFromMemory);
  png_read_info(png, info);
  png_uint_32 w = 0, h = 0;
  int bit_depth = 0, color_type = 0;
  png_get_IHDR(png, info, &w, &h, &bit_depth, &color_type, nullptr, nullptr, nullptr);
  if (w != width || h != height) png_error(png, "the image header changed its size");
  if (bit_depth == 16) png_set_strip_16(png);
  png_set_strip_alpha(png);
  if (color_type == PNG_COLOR_TYPE_PALETTE) png_set_palette_to_rgb(png);
  if ((color_type & PNG_COLOR_MASK_COLOR) == 0 && bit_depth < 8) png_set_expand_gray_1_2_4_to_8(png);
  if ((color_type & PNG_COLOR_MASK_COLOR) != 0)
    png_set_bgr(png);
  else
    png_set_gray_to_rgb(png);
  png_set_interlace_handling(png);
  png_read_update_info(png, info);
  if (png_get_rowbytes(png, info) != png_size_t(width) * 3 || png_get_bit_depth(png, info) != 8)
    png_error(png, "the image does not decode to 8-bit BGR");
  png_read_image(png, rows);
  png_read_end(png, nullptr);
  png_destroy_read_struct(&png, &info, nullptr);
  return true;
}

}  // namespace

cv::Mat decodePngBgr(const std::vector<uint8_t>& bytes, cv::Size expected, const std::string& path,
                     const std::string& what) {
  const cv::Size declared = pngSize(bytes, path);
  if (declared != expected) {
    throw Error(what + " is " + std::to_string(declared.width) + "x" + std::to_string(declared.height) +
                    " but the manifest says " + std::to_string(expected.width) + "x" +
                    std::to_string(expected.height) + "; every viseme image must have the model's size",
                path);
  }
  if (expected.width <= 0 || expected.height <= 0) throw Error(what + " declares an empty image", path);
  cv::Mat image(expected, CV_8UC3);
  std::vector<png_bytep> rows(size_t(expected.height));
  for (int y = 0; y < expected.height; ++y) rows[size_t(y)] = image.ptr<png_byte>(y);
  PngSource src{bytes.data(), bytes.size(), 0, {}};
  if (!decodeRows(&src, rows.data(), png_uint_32(expected.width), png_uint_32(expected.height))) {
    throw Error(what + " cannot be decoded as a PNG (libpng: " + src.error + "); rebuild the model", path);
  }
  return image;
}

}  // namespace miketalk
