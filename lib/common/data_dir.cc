// SPDX-License-Identifier: LGPL-2.1-or-later
#include "common/data_dir.h"

#include <glib.h>

#ifndef MIKETALK_DATADIR
#error "MIKETALK_DATADIR must be defined by the build"
#endif

namespace miketalk {

std::string dataDir() {
  const char* env = g_getenv("MIKETALK_DATA_DIR");
  if (env != nullptr && env[0] != '\0') return env;
  return MIKETALK_DATADIR;
}

std::string defaultModelDir() { return dataDir() + "/models/default"; }

std::string phoneMapPath(const std::string& name) { return dataDir() + "/phonemaps/" + name + ".phonemap"; }

}  // namespace miketalk
