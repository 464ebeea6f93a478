// SPDX-License-Identifier: LGPL-2.1-or-later
// File helpers of the face model: paths that must stay inside the model
// directory, whole-file reads with their SHA-256, PNG header sizes.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

namespace miketalk {

// The path of `name`, a file named by the manifest at `manifest_path`, inside
// `dir`. A name must be one plain path component (no '/', not "." or ".."),
// and once symlinks are resolved the file must still lie in `dir`. Throws
// miketalk::Error naming the manifest and the offending name.
std::string modelFilePath(const std::string& dir, const std::string& name, const std::string& manifest_path);

// Bounds on what the loader reads: a PNG of the largest model side, a flow
// database of 64 visemes at full resolution, text files of a model.
constexpr uint64_t kMaxModelFileBytes = uint64_t(256) << 20;
constexpr uint64_t kMaxFlowDatabaseBytes = uint64_t(16) << 30;
constexpr uint64_t kMaxModelTextBytes = uint64_t(1) << 20;

// The bytes of a regular file of at most `max_bytes`; throws miketalk::Error
// naming it when it is missing, not a regular file (a FIFO, a device), too
// large or unreadable. `what` says what the file is ("viseme image 'aa'",
// "phone map", ...).
std::vector<uint8_t> readModelFile(const std::string& path, const std::string& what,
                                   uint64_t max_bytes = kMaxModelFileBytes);

// Lower-case hex SHA-256 (GChecksum).
std::string sha256Hex(const uint8_t* data, size_t size);
inline std::string sha256Hex(const std::vector<uint8_t>& bytes) {
  return sha256Hex(bytes.data(), bytes.size());
}
std::string sha256OfFile(const std::string& path, const std::string& what);

// The size a PNG's IHDR chunk declares, read before any decoding so that a
// file cannot make the decoder allocate more than the model allows.
// Throws miketalk::Error naming `path` when the bytes are not a PNG.
cv::Size pngSize(const std::vector<uint8_t>& bytes, const std::string& path);

// Writes `bytes` to `path` (replacing it); throws miketalk::Error on failure.
void writeModelFile(const std::string& path, const void* bytes, size_t size);

}  // namespace miketalk
