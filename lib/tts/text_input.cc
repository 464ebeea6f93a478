// SPDX-License-Identifier: LGPL-2.1-or-later
#include "tts/text_input.h"

#include <glib.h>

namespace miketalk {

namespace {

bool isSpace(char c) { return c == ' ' || c == '\t' || c == '\n' || c == '\r'; }

}  // namespace

PreparedText prepareText(const std::string& raw) {
  PreparedText out;
  out.text.reserve(raw.size());
  const char* data = raw.data();
  size_t pos = 0;
  while (pos < raw.size()) {
    const gchar* valid_end = nullptr;
    g_utf8_validate_len(data + pos, raw.size() - pos, &valid_end);
    size_t valid = static_cast<size_t>(valid_end - (data + pos));
    for (size_t i = pos; i < pos + valid; ++i) {
      unsigned char c = static_cast<unsigned char>(data[i]);
      // g_utf8_validate_len stops at a NUL, so NULs land in the invalid branch below.
      if ((c < 0x20 && !isSpace(static_cast<char>(c))) || c == 0x7f) {
        out.text.push_back(' ');
        ++out.control_chars;
      } else {
        out.text.push_back(static_cast<char>(c));
      }
    }
    pos += valid;
    if (pos < raw.size()) {
      if (data[pos] == '\0') {
        ++out.control_chars;
      } else {
        if (out.invalid_utf8_bytes == 0) out.first_invalid_offset = pos;
        ++out.invalid_utf8_bytes;
      }
      out.text.push_back(' ');
      ++pos;
    }
  }
  return out;
}

bool isBlank(const std::string& text) {
  for (char c : text)
    if (!isSpace(c)) return false;
  return true;
}

size_t nextPieceEnd(const std::string& text, size_t begin, size_t target) {
  if (begin >= text.size()) return text.size();
  size_t end = begin + target;
  if (end >= text.size()) return text.size();
  if (isSpace(text[end])) {
    // Give the whole whitespace run to the next piece: the tokenizer keeps a
    // token's preceding whitespace, and end-of-utterance detection looks at it
    // (two newlines make a paragraph break).
    size_t run_start = end;
    while (run_start > begin && isSpace(text[run_start - 1])) --run_start;
    if (run_start > begin) return run_start;
    // Only whitespace so far: take it and the token after it.
    while (end < text.size() && isSpace(text[end])) ++end;
  }
  // Finish the token we are in: the piece ends right after it.
  while (end < text.size() && !isSpace(text[end])) ++end;
  return end;
}

}  // namespace miketalk
