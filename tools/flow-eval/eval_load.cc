// SPDX-License-Identifier: LGPL-2.1-or-later
// miketalk-flow-eval load: the first load of a model in a fresh process, the
// decode time of flows (first decode checks the flow's SHA-256), and what
// both cost in resident memory (/proc/self/status).
#include <glib.h>

#include <cstdio>
#include <fstream>
#include <string>

#include "common/data_dir.h"
#include "common/error.h"
#include "evaluations.h"
#include "model/loaded_face_model.h"
#include "timer.h"

namespace miketalk::floweval {
namespace {

// A field of /proc/self/status in KiB (VmRSS, RssFile, RssAnon).
long statusKiB(const char* field) {
  std::ifstream in("/proc/self/status");
  for (std::string line; std::getline(in, line);) {
    if (line.rfind(field, 0) == 0 && line[std::string(field).size()] == ':') {
      return std::stol(line.substr(std::string(field).size() + 1));
    }
  }
  return -1;
}

// Resident KiB of the mapping whose path ends with `suffix` (/proc/self/smaps).
long mappingKiB(const std::string& suffix) {
  if (suffix.empty()) return 0;
  std::ifstream in("/proc/self/smaps");
  long total = 0;
  bool inside = false;
  for (std::string line; std::getline(in, line);) {
    const size_t colon = line.find(':'), space = line.find(' ');
    if (!line.empty() && g_ascii_isxdigit(line[0]) && line.find('-') < space && colon > space) {
      inside = line.size() >= suffix.size() &&
               line.compare(line.size() - suffix.size(), suffix.size(), suffix) == 0;
    } else if (inside && line.rfind("Rss:", 0) == 0) {
      total += std::stol(line.substr(4));
    }
  }
  return total;
}

void printMemory(const char* when, const std::string& db = {}) {
  std::printf("%-26s VmRSS %6ld KiB  RssFile %6ld KiB  RssAnon %6ld KiB  flow database mapping %5ld KiB\n",
              when, statusKiB("VmRSS"), statusKiB("RssFile"), statusKiB("RssAnon"), mappingKiB(db));
}

}  // namespace

int runLoad(int argc, char** argv) {
  gint flows = 8;
  GOptionEntry entries[] = {{"flows", 'n', 0, G_OPTION_ARG_INT, &flows, "flows to decode (default 8)", "N"},
                            {nullptr, 0, 0, G_OPTION_ARG_NONE, nullptr, nullptr, nullptr}};
  GOptionContext* ctx = g_option_context_new("[DIR]");
  g_option_context_set_summary(ctx,
                               "Load time, decode time per flow and resident memory of a model (default: the "
                               "default model). Run it in a fresh process: the first load is the cold one.");
  g_option_context_add_main_entries(ctx, entries, nullptr);
  GError* error = nullptr;
  const bool ok = g_option_context_parse(ctx, &argc, &argv, &error);
  g_option_context_free(ctx);
  if (!ok || argc > 2 || flows < 1) {
    std::fprintf(stderr, "miketalk-flow-eval load: %s\n",
                 ok ? "give at most one DIR and --flows >= 1" : error->message);
    g_clear_error(&error);
    return 2;
  }
  const std::string dir = argc == 2 ? argv[1] : defaultModelDir();
  try {
    printMemory("before load");
    Timer load_timer;
    auto model = LoadedFaceModel::open(dir);
    const double load_ms = load_timer.ms();
    const std::string db = "/" + model->manifest().flow_database;
    printMemory("after load", db);
    const int n = int(model->visemes().size());
    std::vector<cv::Mat> out(static_cast<size_t>(flows));
    double first_ms = 0, again_ms = 0;
    uint64_t stored = 0;
    for (int k = 0; k < flows; ++k) {
      // Spread over the database: pairs (k, k + 1 + k / n) modulo n.
      const int i = k % n, j = (i + 1 + k / n) % n;
      Timer t;
      model->flow(i, j, out[size_t(k)]);
      first_ms += t.ms();
      Timer t2;
      model->flow(i, j, out[size_t(k)]);
      again_ms += t2.ms();
      stored += model->flowDatabase().entry(i, j).length;
    }
    printMemory(("after decoding " + std::to_string(flows) + " flows").c_str(), db);
    const double decoded_mib = double(flows) * model->size().area() * 8 / (1024.0 * 1024.0);
    std::printf("\nmodel %s: %d visemes, %dx%d, flow database %.1f MiB\n", dir.c_str(), n,
                model->size().width, model->size().height,
                double(model->flowDatabase().fileSize()) / (1024 * 1024));
    std::printf("load (manifest, images, phone map, checksums, database header and index): %.1f ms\n",
                load_ms);
    std::printf("decode per flow: %.2f ms first (with its SHA-256 check), %.2f ms again\n", first_ms / flows,
                again_ms / flows);
    std::printf("%d flows touched %.1f KiB of the database; the decoded CV_32FC2 fields hold %.1f MiB\n",
                flows, double(stored) / 1024, decoded_mib);
  } catch (const Error& e) {
    std::fprintf(stderr, "miketalk-flow-eval: %s\n", e.describe().c_str());
    return 1;
  }
  return 0;
}

}  // namespace miketalk::floweval
