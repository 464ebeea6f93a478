// SPDX-License-Identifier: LGPL-2.1-or-later
// The default model built from the synthetic subject at build time
// (data/models/default): it loads, verifies, is compact on disk, keeps flows
// out of memory until they are used, and its codec error is bounded.
#include <gtest/gtest.h>

#include <fcntl.h>
#include <unistd.h>

#include <cctype>
#include <filesystem>
#include <fstream>
#include <string>

#include <opencv2/core/utility.hpp>

#include "common/data_dir.h"
#include "flow/flow_codec.h"
#include "flow/flow_estimator.h"
#include "flow/flow_metrics.h"
#include "model/loaded_face_model.h"

using namespace miketalk;

namespace {

long statusKiB(const std::string& field) {
  std::ifstream in("/proc/self/status");
  for (std::string line; std::getline(in, line);) {
    if (line.rfind(field + ":", 0) == 0) return std::stol(line.substr(field.size() + 1));
  }
  return -1;
}

std::shared_ptr<const LoadedFaceModel> defaultModel() { return LoadedFaceModel::open(defaultModelDir()); }

}  // namespace

TEST(DefaultModel, HasTheRadioMapsVisemesInItsOrder) {
  auto model = defaultModel();
  EXPECT_EQ(model->visemes(), model->phoneMap().visemes());
  EXPECT_EQ(model->visemes().size(), 16u);
  EXPECT_EQ(model->phoneMap().phoneSet(), "radio");
  EXPECT_GE(model->size().height, 480);
  EXPECT_EQ(model->size().width % 2, 0);
  EXPECT_EQ(model->size().height % 2, 0);
}

TEST(DefaultModel, Verifies) { EXPECT_NO_THROW(verifyModel(defaultModelDir())); }

TEST(DefaultModel, FlowDatabaseIsAtMost64MB) {
  auto model = defaultModel();
  EXPECT_LE(model->flowDatabase().fileSize(), 64u * 1000 * 1000);
}

TEST(DefaultModel, LargeTransitionsAreConcatenated) {
  // docs/optical-flow.md: concatenation beats direct flow above ~10 px.
  auto model = defaultModel();
  const auto& c = model->manifest().concatenated;
  EXPECT_NE(std::find(c.begin(), c.end(), "#>aa"), c.end());
  EXPECT_NE(std::find(c.begin(), c.end(), "aa>#"), c.end());
  EXPECT_EQ(std::find(c.begin(), c.end(), "#>p"), c.end());  // 2.5 px: direct
}

TEST(DefaultModel, MaxDisplacementIsThatOfTheStoredFlow) {
  auto model = defaultModel();
  const int n = int(model->visemes().size());
  cv::Mat flow;
  for (int k = 0; k < 6; ++k) {
    const int i = (k * 5) % n, j = (k * 7 + 3) % n;
    model->flow(i, j, flow);
    EXPECT_NEAR(model->maxDisplacement(i, j), i == j ? 0.0 : maxDisplacement(flow), 0.0005) << i << ">" << j;
  }
  const int sil = model->visemeIndex("#"), aa = model->visemeIndex("aa");
  EXPECT_GT(model->maxDisplacement(sil, aa), 20.0);  // the jaw drops: oversampling must know
  EXPECT_EQ(model->maxDisplacement(aa, aa), 0.0);
}

// Resident KiB of this process's mapping of `path_suffix` (/proc/self/smaps);
// 0 when it is not mapped.
static long mappingRssKiB(const std::string& path_suffix) {
  std::ifstream in("/proc/self/smaps");
  long total = 0;
  bool inside = false;
  for (std::string line; std::getline(in, line);) {
    const bool header = !line.empty() && std::isxdigit(static_cast<unsigned char>(line[0])) &&
                        line.find('-') != std::string::npos && line.find(':') > line.find(' ');
    if (header) {
      inside = line.size() >= path_suffix.size() &&
               line.compare(line.size() - path_suffix.size(), path_suffix.size(), path_suffix) == 0;
    } else if (inside && line.rfind("Rss:", 0) == 0) {
      total += std::stol(line.substr(4));
    }
  }
  return total;
}

// Memory grows with the flows used: the mapped database is resident only for
// header, index and the flows decoded so far, and the process as a whole
// grows by far less than 64 MB. The database's cached pages are dropped
// first (a cold start): pages the builder just wrote sit in the page cache
// as large folios, which the kernel maps whole on the first touch.
TEST(DefaultModel, ResidentMemoryGrowsWithTheFlowsUsed) {
  // A private copy of the model: the build's database is mapped by every
  // other test running beside this one (meson test runs them in parallel),
  // its cached pages cannot be dropped while they are, and the kernel then
  // maps them here in whole large folios (2 MB seen after load, under load
  // from other processes). Only this process ever maps the copy.
  const std::filesystem::path copy = std::filesystem::temp_directory_path() /
                                     ("miketalk-rss-" + std::to_string(getpid()));
  std::filesystem::remove_all(copy);
  std::filesystem::copy(defaultModelDir(), copy, std::filesystem::copy_options::recursive);
  struct RemoveCopy {
    std::filesystem::path path;
    ~RemoveCopy() { std::filesystem::remove_all(path); }
  } remove_copy{copy};
  {
    const std::string path = (copy / "flows.mtfdb").string();
    const int fd = open(path.c_str(), O_RDONLY);
    ASSERT_GE(fd, 0) << path;
    // Dirty pages cannot be dropped: the copy was just written, so write it
    // back first.
    fdatasync(fd);
    posix_fadvise(fd, 0, 0, POSIX_FADV_DONTNEED);
    close(fd);
  }
  const long rss0 = statusKiB("VmRSS");
  auto model = LoadedFaceModel::open(copy.string());
  const std::string db = "/" + model->manifest().flow_database;
  const int n = int(model->visemes().size());
  const long db_kib = long(model->flowDatabase().fileSize() / 1024);
  const long index_kib = long(128 + n * (n - 1) * 64) / 1024 + 1;
  const long after_load = mappingRssKiB(db);
  EXPECT_LE(after_load, index_kib + 64);
  std::vector<cv::Mat> flows(8);
  uint64_t touched = 0;
  for (int k = 0; k < 8; ++k) {
    const int i = (k * 3) % n, j = (i + 1 + k) % n;
    model->flow(i, j, flows[size_t(k)]);
    touched += model->flowDatabase().entry(i, j).length;
  }
  const long after_flows = mappingRssKiB(db);
  const long rss1 = statusKiB("VmRSS");
  RecordProperty("db_rss_kib_after_load", std::to_string(after_load));
  RecordProperty("db_rss_kib_after_8_flows", std::to_string(after_flows));
  RecordProperty("process_rss_growth_kib", std::to_string(rss1 - rss0));
  EXPECT_GT(after_flows, after_load);
  // Each flow may share a partly used page at either end.
  EXPECT_LE(after_flows, after_load + long(touched / 1024) + 8 * 8 + 64) << "db " << db_kib;
  EXPECT_LT(after_flows, db_kib / 4);
  EXPECT_LT(rss1 - rss0, 64 * 1024);
}

// The codec's round trip on the default subject's real flows, at the
// default model's scale: within half a quantum when stored at full
// resolution, within the bound measured in docs/optical-flow.md otherwise.
TEST(DefaultModel, CodecRoundTripErrorIsBounded) {
  auto model = defaultModel();
  auto est = FlowEstimator::create(FlowEstimator::defaultMethod());
  const int scale = model->manifest().flow_scale;
  FlowCodecSettings settings;
  settings.scale = scale;
  cv::setNumThreads(1);
  const int sil = model->visemeIndex("#");
  cv::Mat flow, decoded;
  for (const char* other : {"aa", "f", "oo"}) {
    est->compute(model->image(sil), model->image(model->visemeIndex(other)), flow);
    const EncodedFlow e = encodeFlow(flow, settings);
    decodeFlow(e.box, e.fraction_bits, e.bytes.data(), flow.size(), scale, decoded);
    const EndpointError rt = endpointError(decoded, flow);
    if (scale == 1) {
      // Outside the box the flow is below the still threshold; inside, half a quantum.
      EXPECT_LE(rt.max,
                std::max(settings.still_threshold, std::ldexp(0.5, -e.fraction_bits) * std::sqrt(2.0)) + 1e-6)
          << other;
      EXPECT_LT(rt.mean, 0.005) << other;
    } else {
      EXPECT_LT(rt.mean, 0.05) << other;
    }
  }
  cv::setNumThreads(-1);
}
