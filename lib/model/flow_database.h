// SPDX-License-Identifier: LGPL-2.1-or-later
// The flow database (docs/model-format.md, "Flow database"): one binary file
// holding the encoded C_ij of every ordered pair i != j, with an index that
// carries each flow's box, position and SHA-256, and a SHA-256 over header
// and index. Read through a GMappedFile: opening touches header and index
// only, and a flow's pages become resident when that flow is first decoded.
#pragma once

#include <atomic>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "flow/flow_codec.h"

typedef struct _GMappedFile GMappedFile;

namespace miketalk {

constexpr char kFlowDatabaseMagic[8] = {'M', 'K', 'T', 'F', 'L', 'O', 'W', 'S'};
constexpr uint32_t kFlowDatabaseVersion = 1;
constexpr size_t kFlowDatabaseHeaderSize = 128;
constexpr size_t kFlowDatabaseEntrySize = 64;

// Position of the flow from i to j (i != j) among the n*(n-1) stored flows.
inline size_t flowEntryIndex(int i, int j, int n) { return size_t(i) * (n - 1) + (j < i ? j : j - 1); }

// The database's bytes for `flows`, given in flowEntryIndex order.
std::vector<uint8_t> serializeFlowDatabase(int visemes, cv::Size size, int scale,
                                           const std::vector<EncodedFlow>& flows);

class FlowDatabase {
 public:
  struct Entry {
    FlowBox box;
    int fraction_bits = 0;
    uint64_t offset = 0, length = 0;
    uint8_t sha256[32] = {};
  };

  // Maps and checks the file: header fields against `visemes`, `size` and
  // `scale` (from the manifest) and against the file's length, the index
  // checksum, every entry's box and byte range. Nothing is allocated from a
  // count before the file is known to hold it. Throws miketalk::Error naming
  // `path` and the problem.
  static std::unique_ptr<FlowDatabase> open(const std::string& path, int visemes, cv::Size size, int scale);
  ~FlowDatabase();

  // Decodes C_ij (i != j) into `out` at full size. The flow's SHA-256 is
  // checked on its first decode; a mismatch throws miketalk::Error naming the
  // file and the pair. Thread-safe.
  void decode(int i, int j, cv::Mat& out) const;

  // Checks the SHA-256 of C_ij now (verify and tests); throws like decode().
  void checkFlow(int i, int j) const;

  const Entry& entry(int i, int j) const { return entries_[flowEntryIndex(i, j, visemes_)]; }
  uint64_t fileSize() const { return file_size_; }
  const std::string& path() const { return path_; }

  // Names a pair in messages: the database knows indices, the model names.
  void setVisemeNames(std::vector<std::string> names) { names_ = std::move(names); }

 private:
  FlowDatabase() = default;
  std::string pairName(int i, int j) const;

  std::string path_;
  GMappedFile* mapped_ = nullptr;
  const uint8_t* data_ = nullptr;
  uint64_t file_size_ = 0;
  int visemes_ = 0;
  cv::Size size_;
  int scale_ = 1;
  std::vector<Entry> entries_;
  std::vector<std::string> names_;
  // 1 once a flow's checksum has matched, so each flow is hashed once.
  mutable std::unique_ptr<std::atomic<uint8_t>[]> checked_;
};

}  // namespace miketalk
