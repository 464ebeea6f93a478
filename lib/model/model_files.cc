// SPDX-License-Identifier: LGPL-2.1-or-later
#include "model/model_files.h"

#include <glib.h>
#include <glib/gstdio.h>

#include <cerrno>
#include <climits>
#include <cstdlib>
#include <cstring>
#include <memory>

#include "common/error.h"
#include "common/regular_file.h"

namespace miketalk {
namespace {

std::string realPath(const std::string& path) {
  std::unique_ptr<char, decltype(&std::free)> resolved(realpath(path.c_str(), nullptr), &std::free);
  return resolved ? std::string(resolved.get()) : std::string();
}

uint32_t bigEndian32(const uint8_t* p) {
  return uint32_t(p[0]) << 24 | uint32_t(p[1]) << 16 | uint32_t(p[2]) << 8 | uint32_t(p[3]);
}

}  // namespace

std::string modelFilePath(const std::string& dir, const std::string& name, const std::string& manifest_path) {
  if (name.empty())
    throw Error("a file name in the manifest is empty; name a file in the model directory", manifest_path);
  if (g_path_is_absolute(name.c_str())) {
    throw Error("file name '" + name +
                    "' is an absolute path; model files must be named relative to the model directory",
                manifest_path);
  }
  if (name.find('/') != std::string::npos || name.find('\\') != std::string::npos || name == "." ||
      name == "..") {
    throw Error("file name '" + name +
                    "' is not a plain file name; model files must lie directly in the model directory",
                manifest_path);
  }
  const std::string path = dir + G_DIR_SEPARATOR_S + name;
  // A symlink may point anywhere; what counts is where it resolves to.
  const std::string real_dir = realPath(dir);
  const std::string real_file = realPath(path);
  if (!real_dir.empty() && !real_file.empty() &&
      (real_file.compare(0, real_dir.size(), real_dir) != 0 || real_file.size() <= real_dir.size() ||
       real_file[real_dir.size()] != '/')) {
    throw Error("file '" + name + "' resolves to " + real_file +
                    ", outside the model directory; copy the file into the model instead of linking it",
                manifest_path);
  }
  return path;
}

std::vector<uint8_t> readModelFile(const std::string& path, const std::string& what, uint64_t max_bytes) {
  // Regular files only, read through one descriptor up to a bound: a FIFO
  // or a link to a device would hang or never end (common/regular_file.h).
  return readRegularFile(path, what, max_bytes);
}

std::string sha256Hex(const uint8_t* data, size_t size) {
  GChecksum* sum = g_checksum_new(G_CHECKSUM_SHA256);
  // g_checksum_update takes gssize; feed large buffers in pieces.
  constexpr size_t kPiece = size_t(1) << 30;
  for (size_t off = 0; off < size; off += kPiece)
    g_checksum_update(sum, data + off, gssize(std::min(kPiece, size - off)));
  std::string hex = g_checksum_get_string(sum);
  g_checksum_free(sum);
  return hex;
}

std::string sha256OfFile(const std::string& path, const std::string& what) {
  GMappedFile* mapped = mapRegularFile(path, what, kMaxFlowDatabaseBytes);
  const std::string hex = sha256Hex(reinterpret_cast<const uint8_t*>(g_mapped_file_get_contents(mapped)),
                                    g_mapped_file_get_length(mapped));
  g_mapped_file_unref(mapped);
  return hex;
}

cv::Size pngSize(const std::vector<uint8_t>& bytes, const std::string& path) {
  static const uint8_t kSignature[8] = {0x89, 'P', 'N', 'G', '\r', '\n', 0x1a, '\n'};
  // Signature (8), IHDR length (4) and type (4), then width and height.
  if (bytes.size() < 24 || std::memcmp(bytes.data(), kSignature, 8) != 0 ||
      std::memcmp(bytes.data() + 12, "IHDR", 4) != 0) {
    throw Error("is not a PNG image; viseme images must be PNG files", path);
  }
  const uint32_t w = bigEndian32(bytes.data() + 16), h = bigEndian32(bytes.data() + 20);
  if (w > INT_MAX || h > INT_MAX) throw Error("PNG header declares an impossible size", path);
  return cv::Size(int(w), int(h));
}

void writeModelFile(const std::string& path, const void* bytes, size_t size) {
  GError* error = nullptr;
  if (!g_file_set_contents(path.c_str(), static_cast<const gchar*>(bytes), gssize(size), &error)) {
    std::string reason = error ? error->message : "unknown error";
    g_clear_error(&error);
    throw Error("cannot write the model file (" + reason + "); check that the output directory is writable",
                path);
  }
}

}  // namespace miketalk
