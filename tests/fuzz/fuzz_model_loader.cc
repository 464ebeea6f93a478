// SPDX-License-Identifier: LGPL-2.1-or-later
// libFuzzer harness of the face model loader (FaceModel::load, the entry point
// vismorph's `model` property uses). The input is the model's manifest.ini;
// the other files are the default model's (copied once into a temporary
// directory from $MIKETALK_DATA_DIR/models/default), so inputs that keep the
// real checksums reach the image, phone map and flow database checks.
#include <glib.h>
#include <glib/gstdio.h>

#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <string>

#include "common/error.h"
#include "model/face_model.h"

namespace {

std::string model_dir;

void copyFile(const std::string& from, const std::string& to) {
  gchar* contents = nullptr;
  gsize length = 0;
  if (!g_file_get_contents(from.c_str(), &contents, &length, nullptr) ||
      !g_file_set_contents(to.c_str(), contents, gssize(length), nullptr)) {
    std::fprintf(stderr, "fuzz_model_loader: cannot copy %s to %s\n", from.c_str(), to.c_str());
    std::abort();
  }
  g_free(contents);
}

}  // namespace

extern "C" int LLVMFuzzerInitialize(int*, char***) {
  const char* data_dir = g_getenv("MIKETALK_DATA_DIR");
  if (data_dir == nullptr) {
    std::fprintf(stderr,
                 "fuzz_model_loader: set MIKETALK_DATA_DIR to a data directory with models/default\n");
    std::abort();
  }
  const std::string source = std::string(data_dir) + "/models/default";
  gchar* dir = g_dir_make_tmp("fuzz-model-XXXXXX", nullptr);
  if (dir == nullptr) std::abort();
  model_dir = dir;
  g_free(dir);
  GDir* listing = g_dir_open(source.c_str(), 0, nullptr);
  if (listing == nullptr) {
    std::fprintf(stderr, "fuzz_model_loader: no model in %s\n", source.c_str());
    std::abort();
  }
  while (const gchar* name = g_dir_read_name(listing)) {
    const std::string path = source + "/" + name;
    if (std::string(name) != "manifest.ini" && g_file_test(path.c_str(), G_FILE_TEST_IS_REGULAR))
      copyFile(source + "/" + name, model_dir + "/" + name);
  }
  g_dir_close(listing);
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string manifest = model_dir + "/manifest.ini";
  if (!g_file_set_contents(manifest.c_str(), reinterpret_cast<const gchar*>(data), gssize(size), nullptr)) {
    std::abort();
  }
  try {
    auto model = miketalk::FaceModel::load(model_dir);
    const int visemes = int(model->visemes().size());
    for (int v = 0; v < visemes; ++v) {
      if (model->image(v).size() != model->size()) std::abort();
    }
    if (visemes >= 2) {
      cv::Mat flow;
      model->flow(0, 1, flow);
      if (flow.size() != model->size()) std::abort();
    }
  } catch (const miketalk::Error&) {
  }
  return 0;
}
