// SPDX-License-Identifier: LGPL-2.1-or-later
// 16-bit mono PCM RIFF WAVE files, the format Festival's text2wave and
// utt.save.wave write; only what miketalk-plan needs to stretch one.
// (GLib and OpenCV have no audio file support; GStreamer is not used in tools
// that stay below the plugin.)
#pragma once

#include <cstdint>
#include <string>
#include <vector>

namespace miketalk {

// Throws miketalk::Error naming the file when it is not 16-bit mono PCM.
std::vector<int16_t> readWav16(const std::string& path, int* sample_rate);
void writeWav16(const std::string& path, const std::vector<int16_t>& samples, int sample_rate);

}  // namespace miketalk
