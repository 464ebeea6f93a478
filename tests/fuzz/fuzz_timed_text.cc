// SPDX-License-Identifier: LGPL-2.1-or-later
// libFuzzer harness of what festivalsrc's timed-text pad hands to lib/tts:
// Pango markup to plain text (markup_text.h), then the cleaning and cutting
// that prepares text for Festival's tokenizer (text_input.h). The first input
// byte picks the pad's format (odd: pango-markup, even: utf8).
#include <cstdint>
#include <cstdlib>
#include <string>

#include <glib.h>

#include "common/error.h"
#include "tts/markup_text.h"
#include "tts/text_input.h"

namespace {

void checkPrepared(const std::string& raw) {
  const miketalk::PreparedText prepared = miketalk::prepareText(raw);
  const std::string& text = prepared.text;
  // What reaches Festival is valid UTF-8 with no NUL or other C0 control
  // except tab, newline and carriage return.
  if (!g_utf8_validate(text.data(), gssize(text.size()), nullptr)) std::abort();
  for (unsigned char c : text) {
    if (c < 0x20 && c != '\t' && c != '\n' && c != '\r') std::abort();
  }
  if (prepared.invalid_utf8_bytes > 0 && prepared.first_invalid_offset >= raw.size()) std::abort();
  const bool blank = miketalk::isBlank(text);
  // Pieces cover the text exactly, each ends after it starts, and each but
  // the first starts with whitespace (or at the end of the text).
  const size_t target = 1 + raw.size() % 64;
  size_t begin = 0, pieces = 0;
  while (begin < text.size()) {
    const size_t end = miketalk::nextPieceEnd(text, begin, target);
    if (end <= begin || end > text.size()) std::abort();
    if (end < text.size() && !blank) {
      const char next = text[end];
      if (next != ' ' && next != '\t' && next != '\n' && next != '\r') std::abort();
    }
    begin = end;
    if (++pieces > text.size()) std::abort();
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  if (size == 0) return 0;
  const bool markup = (data[0] & 1) != 0;
  const std::string input(reinterpret_cast<const char*>(data + 1), size - 1);
  std::string text = input;
  if (markup) {
    try {
      text = miketalk::markupText(input);
    } catch (const miketalk::Error& e) {
      if (std::string(e.what()).empty()) std::abort();
      return 0;
    }
  }
  checkPrepared(text);
  return 0;
}
