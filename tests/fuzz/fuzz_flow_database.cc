// SPDX-License-Identifier: LGPL-2.1-or-later
// libFuzzer harness of the flow database reader (lib/model/flow_database.h).
// The input is a flows.mtfdb file. Before opening it the harness rewrites
// the header's SHA-256 and each flow's SHA-256 to match the mutated bytes
// (where the layout lets it find them), so that mutations get past the
// checksums to the layout and box checks behind them; the checksum check
// itself is exercised by the inputs whose layout the harness cannot follow.
// The image size and viseme count the manifest would give are taken from the
// header too (bounded, so a decode stays small). Every flow the database
// accepts is then decoded.
#include <glib.h>
#include <glib/gstdio.h>
#include <unistd.h>

#include <algorithm>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <string>
#include <vector>

#include "common/error.h"
#include "model/flow_database.h"

namespace {

std::string database_path;

uint32_t get32(const uint8_t* p) {
  return uint32_t(p[0]) | uint32_t(p[1]) << 8 | uint32_t(p[2]) << 16 | uint32_t(p[3]) << 24;
}
uint64_t get64(const uint8_t* p) { return uint64_t(get32(p)) | uint64_t(get32(p + 4)) << 32; }

void sha256(const uint8_t* a, size_t a_size, const uint8_t* b, size_t b_size, uint8_t* out) {
  GChecksum* sum = g_checksum_new(G_CHECKSUM_SHA256);
  g_checksum_update(sum, a, gssize(a_size));
  if (b_size > 0) g_checksum_update(sum, b, gssize(b_size));
  gsize len = 32;
  g_checksum_get_digest(sum, out, &len);
  g_checksum_free(sum);
}

// Layout of docs/model-format.md: header fields at fixed offsets, the index
// (64-byte entries: box, fraction bits, offset at 16, length at 24, SHA-256
// at 32) right after the 128-byte header, the header checksum at 64.
void fixChecksums(std::vector<uint8_t>& file) {
  if (file.size() < miketalk::kFlowDatabaseHeaderSize) return;
  uint8_t* h = file.data();
  const uint64_t count = get32(h + 32);
  if (count > (file.size() - miketalk::kFlowDatabaseHeaderSize) / miketalk::kFlowDatabaseEntrySize) return;
  uint8_t* index = h + miketalk::kFlowDatabaseHeaderSize;
  for (uint64_t k = 0; k < count; ++k) {
    uint8_t* e = index + k * miketalk::kFlowDatabaseEntrySize;
    const uint64_t offset = get64(e + 16), length = get64(e + 24);
    if (offset <= file.size() && length <= file.size() - offset)
      sha256(h + offset, length, nullptr, 0, e + 32);
  }
  // The header checksum covers the entries' checksums: computed last.
  sha256(h, 64, index, count * miketalk::kFlowDatabaseEntrySize, h + 64);
}

}  // namespace

extern "C" int LLVMFuzzerInitialize(int*, char***) {
  gchar* dir = g_dir_make_tmp("fuzz-flow-database-XXXXXX", nullptr);
  if (dir == nullptr) std::abort();
  database_path = std::string(dir) + "/flows.mtfdb";
  g_free(dir);
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  std::vector<uint8_t> file(data, data + size);
  fixChecksums(file);
  if (!g_file_set_contents(database_path.c_str(), reinterpret_cast<const gchar*>(file.data()),
                           gssize(file.size()), nullptr)) {
    std::abort();
  }
  // What the manifest would say: taken from the header, bounded like the
  // manifest bounds them, so that the database's own checks are what rejects.
  int visemes = 2, width = 8, height = 8, scale = 1;
  if (file.size() >= miketalk::kFlowDatabaseHeaderSize) {
    visemes = int(std::min<uint32_t>(get32(file.data() + 16), 16));
    width = int(std::min<uint32_t>(get32(file.data() + 20), 64));
    height = int(std::min<uint32_t>(get32(file.data() + 24), 64));
    scale = int(std::max<uint32_t>(1, std::min<uint32_t>(get32(file.data() + 28), 8)));
  }
  try {
    auto db = miketalk::FlowDatabase::open(database_path, visemes, cv::Size(width, height), scale);
    cv::Mat flow;
    for (int i = 0; i < visemes; ++i) {
      for (int j = 0; j < visemes; ++j) {
        if (i == j) continue;
        db->decode(i, j, flow);
        if (flow.cols != width || flow.rows != height || flow.type() != CV_32FC2) std::abort();
      }
    }
  } catch (const miketalk::Error&) {
  }
  return 0;
}
