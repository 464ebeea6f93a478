// SPDX-License-Identifier: LGPL-2.1-or-later
// miketalk-model from-video: a face model from a recording of one person
// reading a script (docs/recording.md).
#pragma once

namespace miketalk {

int fromVideoCommand(int argc, char** argv);

}  // namespace miketalk
