// SPDX-License-Identifier: LGPL-2.1-or-later
// libFuzzer harness of the phone -> viseme map parser (lib/phones/phone_map.h).
// Any input is rejected with a miketalk::Error or gives a map whose every
// target is one of its own visemes.
#include <cstdint>
#include <cstdlib>
#include <string>

#include "common/error.h"
#include "phones/phone_map.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  try {
    const miketalk::PhoneMap map = miketalk::PhoneMap::parse(text, "<fuzz>");
    const int visemes = int(map.visemes().size());
    if (map.silenceViseme() >= visemes) std::abort();
    for (const std::string& phone : miketalk::PhoneMap::radioPhones()) {
      const std::vector<int>* targets = map.targets(phone);
      if (targets == nullptr) continue;
      for (int v : *targets) {
        if (v < 0 || v >= visemes) std::abort();
      }
    }
    for (int v = 0; v < visemes; ++v) {
      if (map.visemeIndex(map.visemes()[size_t(v)]) < 0) std::abort();
    }
    map.unmappedPhones(miketalk::PhoneMap::radioPhones());
    map.missingVisemes({"p", "#"});
  } catch (const miketalk::Error&) {
  }
  return 0;
}
