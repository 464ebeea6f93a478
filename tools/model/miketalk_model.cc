// SPDX-License-Identifier: LGPL-2.1-or-later
// miketalk-model: build, describe and check face models (docs/model-format.md).
//   miketalk-model build --images visemes.txt [options] OUTDIR
//   miketalk-model info [--json] [DIR]
//   miketalk-model verify [DIR]
// Without DIR, info and verify act on the default model.
#include <glib.h>
#include <glib/gstdio.h>
#include <unistd.h>

#include <opencv2/imgproc.hpp>

#include <chrono>
#include <cstdio>
#include <string>

#include "common/data_dir.h"
#include "common/error.h"
#include "flow/flow_estimator.h"
#include "flow/flow_metrics.h"
#include "model/loaded_face_model.h"
#include "model/model_builder.h"
#include "from_video.h"

using namespace miketalk;

namespace {

const char* kUsage =
    "miketalk-model COMMAND [OPTIONS]\n\n"
    "Commands:\n"
    "  build   --images LIST [--phonemap MAP] [--intermediates LIST] ... OUTDIR\n"
    "          compute every flow C_ij and write a model into OUTDIR\n"
    "  info    [--json] [DIR]   describe a model (visemes, size, flow encoding, files)\n"
    "  verify  [DIR]            check every file and checksum; exit 1 naming the file at fault\n"
    "  from-video RECORDING --transcript TEXT OUTDIR\n"
    "          a model from a video of one person reading a script (docs/recording.md)\n\n"
    "Without DIR, info and verify use the default model ($MIKETALK_DATA_DIR/models/default).\n"
    "'miketalk-model COMMAND --help' lists a command's options.\n";

// Progress on a terminal only: logs and CI stay clean.
ModelProgress terminalProgress(const char* verb) {
  if (!isatty(STDERR_FILENO)) return {};
  return [verb](size_t done, size_t total, const std::string& what) {
    std::fprintf(stderr, "\r\033[K%s [%zu/%zu] %s", verb, done, total, what.c_str());
    if (done == total) std::fputc('\n', stderr);
    std::fflush(stderr);
  };
}

struct Options {
  GOptionContext* ctx;
  explicit Options(const char* params, const char* summary) : ctx(g_option_context_new(params)) {
    g_option_context_set_summary(ctx, summary);
  }
  ~Options() { g_option_context_free(ctx); }
  // Parses, or prints the problem and returns false.
  bool parse(GOptionEntry* entries, int& argc, char**& argv) {
    g_option_context_add_main_entries(ctx, entries, nullptr);
    GError* error = nullptr;
    if (!g_option_context_parse(ctx, &argc, &argv, &error)) {
      std::fprintf(stderr, "miketalk-model: %s (see --help)\n", error->message);
      g_clear_error(&error);
      return false;
    }
    return true;
  }
};

int fail(const Error& e) {
  std::fprintf(stderr, "miketalk-model: %s\n", e.describe().c_str());
  return 1;
}

int build(int argc, char** argv) {
  gchar* images = nullptr;
  gchar* phonemap = nullptr;
  gchar* intermediates = nullptr;
  gchar* method = nullptr;
  gchar* step_method = nullptr;
  gchar* order = nullptr;
  gchar* probe_method = nullptr;
  gchar* expressions = nullptr;
  gchar* rest_viseme = nullptr;
  gint scale = 1, threads = 0, split = 0;
  gdouble concat_min = 0;
  gboolean no_concat = FALSE;
  GOptionEntry entries[] = {
      {"images", 'i', 0, G_OPTION_ARG_FILENAME, &images,
       "viseme image list: one '<viseme><TAB><file>' per line (miketalk-synth visemes writes visemes.txt)",
       "LIST"},
      {"phonemap", 'p', 0, G_OPTION_ARG_FILENAME, &phonemap, "phone map the model is for (default: radio)",
       "MAP"},
      {"intermediates", 0, 0, G_OPTION_ARG_FILENAME, &intermediates,
       "frames between visemes: one '<from><TAB><to><TAB><file>' per line, in order; such pairs get "
       "concatenated "
       "flow (paper 5.2)",
       "LIST"},
      {"method", 'm', 0, G_OPTION_ARG_STRING, &method, "optical-flow method (default: the measured best)",
       "NAME"},
      {"step-method", 0, 0, G_OPTION_ARG_STRING, &step_method,
       "method for the small flows between consecutive frames (default: the measured best)", "NAME"},
      {"probe-method", 0, 0, G_OPTION_ARG_STRING, &probe_method,
       "cheap method whose direct flow is compared with --concat-min-displacement (default dis-medium)",
       "NAME"},
      {"scale", 0, 0, G_OPTION_ARG_INT, &scale, "store flows at 1/N resolution: 1, 2, 4 or 8 (default 1)",
       "N"},
      {"threads", 'j', 0, G_OPTION_ARG_INT, &threads,
       "worker threads (default: one per core; same bytes either way)", "N"},
      {"concat-min-displacement", 0, 0, G_OPTION_ARG_DOUBLE, &concat_min,
       "concatenate only pairs whose direct flow moves more than PX pixels (default 0)", "PX"},
      {"mixed-split", 0, 0, G_OPTION_ARG_INT, &split,
       "mixed scheme: direct flow to intermediate K, concatenated after it (default 0: concatenate all)",
       "K"},
      {"concat-order", 0, 0, G_OPTION_ARG_STRING, &order, "down (default) or up: the appendix's two variants",
       "WAY"},
      {"no-concatenate", 0, 0, G_OPTION_ARG_NONE, &no_concat,
       "ignore intermediates: direct flow for every pair", nullptr},
      {"expressions", 'e', 0, G_OPTION_ARG_FILENAME, &expressions,
       "expression layers: a folder with blink.png, brow.png, gaze-left.png, gaze-right.png (any of them, each "
       "with <name>-mask.png and optionally in-between frames <name>-1.png, <name>-2.png, ...) and optionally "
       "head-mask.png with background.png (docs/model-format.md)",
       "DIR"},
      {"rest-viseme", 0, 0, G_OPTION_ARG_STRING, &rest_viseme,
       "the viseme whose mouth the expression images share (default #, the closed relaxed mouth)", "NAME"},
      {nullptr, 0, 0, G_OPTION_ARG_NONE, nullptr, nullptr, nullptr}};
  Options opts("OUTDIR",
               "Build a face model: viseme images, every flow C_ij, checksums, manifest.\n\n"
               "Methods: see 'miketalk-flow-eval methods' and docs/optical-flow.md.");
  if (!opts.parse(entries, argc, argv)) return 2;
  if (argc != 2) {
    std::fprintf(stderr, "miketalk-model build: give one OUTDIR (see --help)\n");
    return 2;
  }
  if (images == nullptr) {
    std::fprintf(stderr, "miketalk-model build: give the viseme images with --images LIST (see --help)\n");
    return 2;
  }
  try {
    BuildSettings s;
    if (method) s.flow_method = method;
    if (step_method) s.step_method = step_method;
    if (probe_method) s.probe_method = probe_method;
    if (scale != 1 && scale != 2 && scale != 4 && scale != 8)
      throw Error("--scale must be 1, 2, 4 or 8", std::to_string(scale));
    s.codec.scale = scale;
    s.threads = threads;
    s.concatenate = !no_concat;
    s.concat_min_displacement = concat_min;
    s.mixed_split = split;
    if (order != nullptr) {
      if (std::string(order) == "up")
        s.concat_order = ConcatOrder::kUp;
      else if (std::string(order) != "down")
        throw Error("--concat-order must be down or up", order);
    }
    s.progress = terminalProgress("build");
    if (expressions) s.expressions_dir = expressions;
    if (rest_viseme) s.rest_viseme = rest_viseme;
    s.warning = [](const std::string& text) { std::fprintf(stderr, "miketalk-model build: warning: %s\n", text.c_str()); };
    const std::string map = phonemap ? std::string(phonemap) : phoneMapPath("radio");
    std::vector<IntermediateFrames> frames;
    if (intermediates != nullptr) frames = readIntermediatesList(intermediates);
    const auto start = std::chrono::steady_clock::now();
    const BuildSummary summary = buildModel(readVisemeList(images), map, frames, s, argv[1]);
    const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    std::printf("%s: %zu flows (%zu concatenated), flow database %llu bytes, %zu expression layers%s, %.1f s\n",
                argv[1], summary.flows, summary.concatenated, (unsigned long long)summary.flow_database_bytes,
                summary.expressions, summary.head_mask ? " and a head mask" : "", seconds);
  } catch (const Error& e) {
    return fail(e);
  }
  g_free(images), g_free(phonemap), g_free(intermediates), g_free(method), g_free(step_method),
      g_free(probe_method), g_free(order), g_free(expressions), g_free(rest_viseme);
  return 0;
}

std::string jsonString(const std::string& s) {
  std::string out = "\"";
  for (unsigned char c : s) {
    if (c == '"' || c == '\\')
      out += '\\', out += char(c);
    else if (c < 0x20) {
      char buf[8];
      std::snprintf(buf, sizeof buf, "\\u%04x", c);
      out += buf;
    } else
      out += char(c);
  }
  return out + "\"";
}

long long fileSize(const std::string& path) {
  GStatBuf st;
  return g_stat(path.c_str(), &st) == 0 ? (long long)st.st_size : -1;
}

int info(int argc, char** argv) {
  gboolean json = FALSE;
  GOptionEntry entries[] = {{"json", 0, 0, G_OPTION_ARG_NONE, &json, "print JSON", nullptr},
                            {nullptr, 0, 0, G_OPTION_ARG_NONE, nullptr, nullptr, nullptr}};
  Options opts("[DIR]", "Describe a face model (default: the default model).");
  if (!opts.parse(entries, argc, argv)) return 2;
  if (argc > 2) {
    std::fprintf(stderr, "miketalk-model info: give at most one DIR (see --help)\n");
    return 2;
  }
  const std::string dir = argc == 2 ? argv[1] : defaultModelDir();
  try {
    auto model = LoadedFaceModel::open(dir);
    const Manifest& m = model->manifest();
    std::vector<std::pair<std::string, long long>> files;
    files.push_back({kManifestName, fileSize(model->manifestPath())});
    for (const auto& f : m.images) files.push_back({f, fileSize(model->filePath(f))});
    files.push_back({m.phone_map, fileSize(model->filePath(m.phone_map))});
    files.push_back({m.flow_database, fileSize(model->filePath(m.flow_database))});
    const ManifestExpressions& e = m.expressions;
    for (size_t k = 0; k < e.names.size(); ++k) {
      files.push_back({e.images[k], fileSize(model->filePath(e.images[k]))});
      files.push_back({e.masks[k], fileSize(model->filePath(e.masks[k]))});
    }
    if (!e.flow_database.empty()) files.push_back({e.flow_database, fileSize(model->filePath(e.flow_database))});
    if (!e.head_mask.empty()) {
      files.push_back({e.head_mask, fileSize(model->filePath(e.head_mask))});
      files.push_back({e.background, fileSize(model->filePath(e.background))});
    }
    // Per expression: mask area and the largest motion of its flows.
    const ExpressionLayers& layers = model->expressions();
    struct LayerInfo {
      std::string name;
      int mask_px;
      cv::Rect box;
      double from_rest, to_rest;
    };
    std::vector<LayerInfo> layer_info;
    for (const auto& l : layers.layers)
      layer_info.push_back({l.name, cv::countNonZero(l.mask), cv::boundingRect(l.mask),
                            maxDisplacement(l.flow_from_rest), maxDisplacement(l.flow_to_rest)});
    const int head_px = layers.head_mask.empty() ? 0 : cv::countNonZero(layers.head_mask);
    long long total = 0;
    for (const auto& f : files) total += f.second;
    const size_t n = m.visemes.size();
    double largest = 0;
    for (double d : m.max_displacement) largest = std::max(largest, d);
    if (json) {
      std::printf("{\n  \"directory\": %s,\n  \"version\": %d,\n  \"width\": %d,\n  \"height\": %d,\n",
                  jsonString(dir).c_str(), m.version, m.size.width, m.size.height);
      std::printf("  \"phone_set\": %s,\n  \"visemes\": [", jsonString(model->phoneMap().phoneSet()).c_str());
      for (size_t v = 0; v < n; ++v) std::printf("%s%s", v ? ", " : "", jsonString(m.visemes[v]).c_str());
      std::printf(
          "],\n  \"flows\": {\"count\": %zu, \"encoding\": %s, \"scale\": %d, \"method\": %s, "
          "\"concatenated\": %zu, \"largest_displacement\": %.3f},\n",
          n * (n - 1), jsonString(m.flow_encoding).c_str(), m.flow_scale, jsonString(m.flow_method).c_str(),
          m.concatenated.size(), largest);
      std::printf("  \"expressions\": {\"rest\": %s, \"layers\": [", jsonString(e.rest).c_str());
      for (size_t k = 0; k < layer_info.size(); ++k) {
        const auto& l = layer_info[k];
        std::printf(
            "%s\n    {\"name\": %s, \"mask_pixels\": %d, \"mask_box\": [%d, %d, %d, %d], "
            "\"largest_displacement_from_rest\": %.3f, \"largest_displacement_to_rest\": %.3f}",
            k ? "," : "", jsonString(l.name).c_str(), l.mask_px, l.box.x, l.box.y, l.box.width, l.box.height,
            l.from_rest, l.to_rest);
      }
      std::printf("%s], \"head_mask_pixels\": %d},\n", layer_info.empty() ? "" : "\n  ", head_px);
      std::printf("  \"files\": [");
      for (size_t k = 0; k < files.size(); ++k) {
        std::printf("%s\n    {\"name\": %s, \"bytes\": %lld}", k ? "," : "",
                    jsonString(files[k].first).c_str(), files[k].second);
      }
      std::printf("\n  ],\n  \"total_bytes\": %lld\n}\n", total);
      return 0;
    }
    std::printf("model        %s\n", dir.c_str());
    std::printf("format       version %d\n", m.version);
    std::printf("image size   %dx%d\n", m.size.width, m.size.height);
    std::printf("phone map    %s (phone set %s)\n", m.phone_map.c_str(),
                model->phoneMap().phoneSet().c_str());
    std::printf("visemes      %zu:", n);
    for (const auto& v : m.visemes) std::printf(" %s", v.c_str());
    std::printf("\nflows        %zu stored (C_ij, i != j; C_ii is the zero flow)\n", n * (n - 1));
    std::printf("encoding     %s, 1/%d resolution\n", m.flow_encoding.c_str(), m.flow_scale);
    std::printf("method       %s: %s\n", m.flow_method.c_str(), m.flow_method_parameters.c_str());
    std::printf("concatenated %zu pairs\n", m.concatenated.size());
    std::printf("largest flow %.3f px\n", largest);
    if (layer_info.empty() && head_px == 0) {
      std::printf("expressions  none\n");
    } else {
      std::printf("expressions  %zu, relative to viseme %s\n", layer_info.size(), e.rest.c_str());
      for (const auto& l : layer_info)
        std::printf("  %-12s mask %d px in %dx%d at (%d, %d), largest flow %.3f px from rest, %.3f px back\n",
                    l.name.c_str(), l.mask_px, l.box.width, l.box.height, l.box.x, l.box.y, l.from_rest,
                    l.to_rest);
      if (head_px > 0)
        std::printf("  %-12s %d px, with a background\n", "head mask", head_px);
      else
        std::printf("  %-12s none (head motion warps the whole frame)\n", "head mask");
    }
    std::printf("files\n");
    for (const auto& f : files) std::printf("  %-24s %10lld bytes\n", f.first.c_str(), f.second);
    std::printf("  %-24s %10lld bytes\n", "total", total);
  } catch (const Error& e) {
    return fail(e);
  }
  return 0;
}

int verify(int argc, char** argv) {
  GOptionEntry entries[] = {{nullptr, 0, 0, G_OPTION_ARG_NONE, nullptr, nullptr, nullptr}};
  Options opts("[DIR]",
               "Check every file and checksum of a face model (default: the default model).\n"
               "Exits 1 and names the file at fault when anything is wrong.");
  if (!opts.parse(entries, argc, argv)) return 2;
  if (argc > 2) {
    std::fprintf(stderr, "miketalk-model verify: give at most one DIR (see --help)\n");
    return 2;
  }
  const std::string dir = argc == 2 ? argv[1] : defaultModelDir();
  try {
    verifyModel(dir, terminalProgress("verify"));
    auto model = LoadedFaceModel::open(dir);
    const size_t n = model->visemes().size();
    const ExpressionLayers& x = model->expressions();
    std::string extra;
    if (!x.layers.empty())
      extra = ", " + std::to_string(x.layers.size()) + " expression layers with " +
              std::to_string(x.layers.size() * 2) + " flows";
    if (!x.head_mask.empty()) extra += ", head mask and background";
    std::printf(
        "%s: OK (manifest, %zu images, phone map, flow database with %zu flows%s: every SHA-256 matches)\n",
        dir.c_str(), n, n * (n - 1), extra.c_str());
  } catch (const Error& e) {
    return fail(e);
  }
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 2) {
    std::fputs(kUsage, stderr);
    return 2;
  }
  const std::string command = argv[1];
  if (command == "--help" || command == "-h" || command == "help") {
    std::fputs(kUsage, stdout);
    return 0;
  }
  // The sub-command's own parser sees "miketalk-model COMMAND" as argv[0].
  std::string program = std::string("miketalk-model ") + command;
  argv[1] = program.data();
  if (command == "build") return build(argc - 1, argv + 1);
  if (command == "info") return info(argc - 1, argv + 1);
  if (command == "verify") return verify(argc - 1, argv + 1);
  if (command == "from-video") return fromVideoCommand(argc - 1, argv + 1);
  std::fprintf(stderr, "miketalk-model: unknown command '%s'\n\n%s", command.c_str(), kUsage);
  return 2;
}
