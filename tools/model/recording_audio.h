// SPDX-License-Identifier: LGPL-2.1-or-later
// The sound of a recording, decoded by GStreamer (uridecodebin: any container
// and codec GStreamer has a plugin for) to 16-bit mono at 16 kHz, the rate the
// aligner's acoustic model was trained at. Tool-side: lib/ has no GStreamer.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

namespace miketalk {

constexpr int kRecordingAudioRate = 16000;

// Throws miketalk::Error naming the file: it cannot be opened or decoded, or
// it has no sound stream ("the recording has no sound ...").
std::vector<int16_t> decodeRecordingAudio(const std::string& path);

}  // namespace miketalk
