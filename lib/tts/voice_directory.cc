// SPDX-License-Identifier: LGPL-2.1-or-later
#include "tts/voice_directory.h"

#include <glib.h>

#include <algorithm>

namespace miketalk {

namespace {

std::vector<std::string> entries(const std::string& dir) {
  std::vector<std::string> out;
  GDir* d = g_dir_open(dir.c_str(), 0, nullptr);
  if (!d) return out;
  while (const gchar* name = g_dir_read_name(d)) out.push_back(name);
  g_dir_close(d);
  return out;
}

}  // namespace

std::vector<std::string> installedVoices(const std::string& dir) {
  std::vector<std::string> voices;
  for (const std::string& language : entries(dir)) {
    const std::string language_dir = dir + "/" + language;
    if (!g_file_test(language_dir.c_str(), G_FILE_TEST_IS_DIR)) continue;
    for (const std::string& voice : entries(language_dir)) {
      const std::string scm = language_dir + "/" + voice + "/festvox/" + voice + ".scm";
      if (g_file_test(scm.c_str(), G_FILE_TEST_IS_REGULAR)) voices.push_back(voice);
    }
  }
  std::sort(voices.begin(), voices.end());
  voices.erase(std::unique(voices.begin(), voices.end()), voices.end());
  return voices;
}

std::string bestVoice(const std::vector<std::string>& voices) {
  for (const char* preferred : {"cmu_us_slt_arctic_hts", "kal_diphone"})
    if (std::find(voices.begin(), voices.end(), preferred) != voices.end()) return preferred;
  return voices.empty() ? "" : voices.front();
}

}  // namespace miketalk
