// SPDX-License-Identifier: LGPL-2.1-or-later
// libFuzzer harness of the face model's manifest parser (lib/model/manifest.h).
// Any input is either rejected with a miketalk::Error or parses into a
// manifest whose text form parses again to the same text (round trip).
#include <cstdint>
#include <cstdlib>
#include <string>

#include "common/error.h"
#include "model/manifest.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  miketalk::Manifest manifest;
  try {
    manifest = miketalk::Manifest::parse(text, "<fuzz>");
  } catch (const miketalk::Error&) {
    return 0;  // rejected with a message: what bad input must get
  }
  const std::string once = manifest.toText();
  std::string twice;
  try {
    twice = miketalk::Manifest::parse(once, "<round trip>").toText();
  } catch (const miketalk::Error&) {
    std::abort();  // the manifest's own text must parse again
  }
  if (once != twice) std::abort();
  return 0;
}
