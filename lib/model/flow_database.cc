// SPDX-License-Identifier: LGPL-2.1-or-later
#include "model/flow_database.h"

#include <glib.h>
#include <sys/mman.h>

#include <cstring>

#include "common/regular_file.h"
#include "model/model_files.h"
#include "common/error.h"

namespace miketalk {
namespace {

// The file is little-endian whatever the host; these read and write it.
void put16(uint8_t* p, uint32_t v) { p[0] = uint8_t(v), p[1] = uint8_t(v >> 8); }
void put32(uint8_t* p, uint32_t v) {
  for (int k = 0; k < 4; ++k) p[k] = uint8_t(v >> (8 * k));
}
void put64(uint8_t* p, uint64_t v) {
  for (int k = 0; k < 8; ++k) p[k] = uint8_t(v >> (8 * k));
}
uint32_t get16(const uint8_t* p) { return uint32_t(p[0]) | uint32_t(p[1]) << 8; }
uint32_t get32(const uint8_t* p) {
  uint32_t v = 0;
  for (int k = 3; k >= 0; --k) v = v << 8 | p[k];
  return v;
}
uint64_t get64(const uint8_t* p) {
  uint64_t v = 0;
  for (int k = 7; k >= 0; --k) v = v << 8 | p[k];
  return v;
}

constexpr size_t kChecksumOffset = 64;

// SHA-256 over the header up to the checksum field and the whole index.
void headerChecksum(const uint8_t* file, size_t index_bytes, uint8_t out[32]) {
  GChecksum* sum = g_checksum_new(G_CHECKSUM_SHA256);
  g_checksum_update(sum, file, kChecksumOffset);
  g_checksum_update(sum, file + kFlowDatabaseHeaderSize, gssize(index_bytes));
  gsize len = 32;
  g_checksum_get_digest(sum, out, &len);
  g_checksum_free(sum);
}

void digest(const uint8_t* data, size_t size, uint8_t out[32]) {
  GChecksum* sum = g_checksum_new(G_CHECKSUM_SHA256);
  g_checksum_update(sum, data, gssize(size));
  gsize len = 32;
  g_checksum_get_digest(sum, out, &len);
  g_checksum_free(sum);
}

uint64_t align8(uint64_t v) { return (v + 7) & ~uint64_t(7); }

}  // namespace

std::vector<uint8_t> serializeFlowDatabase(int visemes, cv::Size size, int scale,
                                           const std::vector<EncodedFlow>& flows) {
  const size_t count = size_t(visemes) * (visemes - 1);
  CV_Assert(flows.size() == count);
  const uint64_t index_offset = kFlowDatabaseHeaderSize;
  const uint64_t data_offset = index_offset + count * kFlowDatabaseEntrySize;
  uint64_t end = data_offset;
  std::vector<uint64_t> offsets(count);
  for (size_t k = 0; k < count; ++k) {
    offsets[k] = end;
    end = align8(end + flows[k].bytes.size());
  }
  std::vector<uint8_t> file(end, 0);
  uint8_t* h = file.data();
  std::memcpy(h, kFlowDatabaseMagic, 8);
  put32(h + 8, kFlowDatabaseVersion);
  put32(h + 12, kFlowDatabaseHeaderSize);
  put32(h + 16, uint32_t(visemes));
  put32(h + 20, uint32_t(size.width));
  put32(h + 24, uint32_t(size.height));
  put32(h + 28, uint32_t(scale));
  put32(h + 32, uint32_t(count));
  put32(h + 36, kFlowDatabaseEntrySize);
  put64(h + 40, index_offset);
  put64(h + 48, data_offset);
  put64(h + 56, end);
  size_t k = 0;
  for (int i = 0; i < visemes; ++i) {
    for (int j = 0; j < visemes; ++j) {
      if (i == j) continue;
      const EncodedFlow& f = flows[k];
      uint8_t* e = file.data() + index_offset + k * kFlowDatabaseEntrySize;
      put16(e + 0, uint32_t(i));
      put16(e + 2, uint32_t(j));
      put16(e + 4, uint32_t(f.fraction_bits));
      put16(e + 8, uint32_t(f.box.x));
      put16(e + 10, uint32_t(f.box.y));
      put16(e + 12, uint32_t(f.box.width));
      put16(e + 14, uint32_t(f.box.height));
      put64(e + 16, offsets[k]);
      put64(e + 24, f.bytes.size());
      digest(f.bytes.data(), f.bytes.size(), e + 32);
      if (!f.bytes.empty()) std::memcpy(file.data() + offsets[k], f.bytes.data(), f.bytes.size());
      ++k;
    }
  }
  headerChecksum(file.data(), count * kFlowDatabaseEntrySize, h + kChecksumOffset);
  return file;
}

std::unique_ptr<FlowDatabase> FlowDatabase::open(const std::string& path, int visemes, cv::Size size,
                                                 int scale) {
  // A regular file only (a FIFO would block the open forever), of a bounded size.
  GMappedFile* mapped = mapRegularFile(path, "flow database", kMaxFlowDatabaseBytes);
  std::unique_ptr<FlowDatabase> db(new FlowDatabase());
  db->path_ = path;
  db->mapped_ = mapped;
  db->data_ = reinterpret_cast<const uint8_t*>(g_mapped_file_get_contents(mapped));
  db->file_size_ = g_mapped_file_get_length(mapped);
#ifdef MADV_RANDOM
  // Flows are read one at a time, in the order transitions come: without
  // this, the kernel's read-ahead maps hundreds of KiB around every flow
  // and resident memory no longer follows the flows used.
  if (db->file_size_ > 0) madvise(const_cast<uint8_t*>(db->data_), db->file_size_, MADV_RANDOM);
#endif
  db->visemes_ = visemes;
  db->size_ = size;
  db->scale_ = scale;
  auto fail = [&](const std::string& what) -> void {
    throw Error("flow database " + what + "; rebuild the model with miketalk-model build", path);
  };
  const uint8_t* h = db->data_;
  const uint64_t length = db->file_size_;
  if (length < kFlowDatabaseHeaderSize) {
    fail("is truncated: the file has " + std::to_string(length) + " bytes, less than its " +
         std::to_string(kFlowDatabaseHeaderSize) + "-byte header");
  }
  if (std::memcmp(h, kFlowDatabaseMagic, 8) != 0)
    fail("does not start with the MKTFLOWS magic: it is not a flow database");
  if (get32(h + 8) != kFlowDatabaseVersion) {
    fail("version " + std::to_string(get32(h + 8)) + " is not supported (this build reads version " +
         std::to_string(kFlowDatabaseVersion) + ")");
  }
  const uint64_t declared = get64(h + 56);
  if (declared != length) {
    fail((declared > length ? "is truncated: its header says " : "has trailing bytes: its header says ") +
         std::to_string(declared) + " bytes, the file has " + std::to_string(length));
  }
  const uint64_t count = get32(h + 32);
  if (get32(h + 12) != kFlowDatabaseHeaderSize || get32(h + 36) != kFlowDatabaseEntrySize ||
      get64(h + 40) != kFlowDatabaseHeaderSize || count > length / kFlowDatabaseEntrySize ||
      get64(h + 48) != kFlowDatabaseHeaderSize + count * kFlowDatabaseEntrySize || get64(h + 48) > length) {
    fail("header has an impossible layout (header, index or data offsets disagree with the file)");
  }
  // Only now that the index is known to fit in the file is it hashed.
  uint8_t sum[32];
  headerChecksum(h, count * kFlowDatabaseEntrySize, sum);
  if (std::memcmp(sum, h + kChecksumOffset, 32) != 0) fail("header or index is corrupt (SHA-256 mismatch)");
  if (get32(h + 16) != uint32_t(visemes) || count != uint64_t(visemes) * (visemes - 1)) {
    fail("holds flows of " + std::to_string(get32(h + 16)) + " visemes but the manifest names " +
         std::to_string(visemes));
  }
  if (get32(h + 20) != uint32_t(size.width) || get32(h + 24) != uint32_t(size.height) ||
      get32(h + 28) != uint32_t(scale)) {
    fail("is for " + std::to_string(get32(h + 20)) + "x" + std::to_string(get32(h + 24)) +
         " images at scale " + std::to_string(get32(h + 28)) + " but the manifest says " +
         std::to_string(size.width) + "x" + std::to_string(size.height) + " at scale " +
         std::to_string(scale));
  }
  const int small_w = size.width / scale, small_h = size.height / scale;
  const uint64_t data_offset = get64(h + 48);
  db->entries_.resize(count);
  size_t k = 0;
  for (int i = 0; i < visemes; ++i) {
    for (int j = 0; j < visemes; ++j) {
      if (i == j) continue;
      const uint8_t* e = h + kFlowDatabaseHeaderSize + k * kFlowDatabaseEntrySize;
      Entry& entry = db->entries_[k];
      entry.box = {int(get16(e + 8)), int(get16(e + 10)), int(get16(e + 12)), int(get16(e + 14))};
      entry.fraction_bits = int(get16(e + 4));
      entry.offset = get64(e + 16);
      entry.length = get64(e + 24);
      std::memcpy(entry.sha256, e + 32, 32);
      const FlowBox& b = entry.box;
      const bool box_ok = b.x + b.width <= small_w && b.y + b.height <= small_h;
      if (get16(e) != uint32_t(i) || get16(e + 2) != uint32_t(j) || entry.fraction_bits > 15 || !box_ok ||
          entry.length != uint64_t(b.width) * b.height * 4 || entry.offset < data_offset ||
          entry.offset % 2 != 0 || entry.offset > length || entry.length > length - entry.offset) {
        fail("index entry " + std::to_string(k) + " (flow " + std::to_string(i) + ">" + std::to_string(j) +
             ") is inconsistent: its pair, box or byte range does not fit the file");
      }
      ++k;
    }
  }
  db->checked_.reset(new std::atomic<uint8_t>[count]);
  for (size_t c = 0; c < count; ++c) db->checked_[c].store(0, std::memory_order_relaxed);
  return db;
}

FlowDatabase::~FlowDatabase() {
  if (mapped_ != nullptr) g_mapped_file_unref(mapped_);
}

std::string FlowDatabase::pairName(int i, int j) const {
  if (size_t(i) < names_.size() && size_t(j) < names_.size())
    return "'" + names_[i] + "' to '" + names_[j] + "'";
  return std::to_string(i) + " to " + std::to_string(j);
}

void FlowDatabase::checkFlow(int i, int j) const {
  if (i < 0 || j < 0 || i >= visemes_ || j >= visemes_ || i == j) {
    throw Error("no stored flow from viseme " + std::to_string(i) + " to " + std::to_string(j), path_);
  }
  const size_t k = flowEntryIndex(i, j, visemes_);
  if (checked_[k].load(std::memory_order_acquire) != 0) return;
  const Entry& e = entries_[k];
  uint8_t sum[32];
  digest(data_ + e.offset, e.length, sum);
  if (std::memcmp(sum, e.sha256, 32) != 0) {
    throw Error("flow database is corrupt: the flow from " + pairName(i, j) +
                    " fails its SHA-256 check; rebuild the model with miketalk-model build",
                path_);
  }
  checked_[k].store(1, std::memory_order_release);
}

void FlowDatabase::decode(int i, int j, cv::Mat& out) const {
  checkFlow(i, j);
  const Entry& e = entry(i, j);
  decodeFlow(e.box, e.fraction_bits, data_ + e.offset, size_, scale_, out);
}

}  // namespace miketalk
