// SPDX-License-Identifier: LGPL-2.1-or-later
// Festival's installed voices, read from its voice directories without
// starting Festival (a plugin that is only loaded or inspected must not
// start it), and the rule that picks the default voice.
#pragma once

#include <string>
#include <vector>

namespace miketalk {

// Where Debian's festival looks for voices (its voice-path): one folder per
// language, one per voice in it.
constexpr const char* kFestivalVoiceDir = "/usr/share/festival/voices";

// The voices under `dir` as Festival finds them: <language>/<voice>/ holding
// festvox/<voice>.scm. Sorted by name.
std::vector<std::string> installedVoices(const std::string& dir = kFestivalVoiceDir);

// The best of `voices` for US English: cmu_us_slt_arctic_hts (HTS, 32 kHz,
// the most natural of Debian's packaged voices), else kal_diphone (diphone,
// 16 kHz), else the first one; "" when there is none.
std::string bestVoice(const std::vector<std::string>& voices);

}  // namespace miketalk
