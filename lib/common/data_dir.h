// SPDX-License-Identifier: LGPL-2.1-or-later
// Where the project's data (phone maps, the default face model) is found.
#pragma once

#include <string>

namespace miketalk {

// $MIKETALK_DATA_DIR when set (meson devenv points it at the build tree),
// otherwise the installed datadir (<prefix>/share/miketalk).
std::string dataDir();

// dataDir()/models/default
std::string defaultModelDir();

// dataDir()/phonemaps/<name>.phonemap
std::string phoneMapPath(const std::string& name);

}  // namespace miketalk
