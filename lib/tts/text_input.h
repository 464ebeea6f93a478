// SPDX-License-Identifier: LGPL-2.1-or-later
// Text as FestivalEngine feeds it to Festival's tokenizer: cleaned of what
// Festival's C strings cannot carry, and cut into pieces at token boundaries
// so that long text is chunked into utterances bit by bit (memory stays
// bounded by a piece, and a cancelled request stops within one piece).
#pragma once

#include <cstddef>
#include <string>

namespace miketalk {

struct PreparedText {
  std::string text;
  size_t invalid_utf8_bytes = 0;    // bytes of invalid UTF-8, each replaced by a space
  size_t first_invalid_offset = 0;  // byte offset of the first one (when there is one)
  size_t control_chars = 0;         // NUL and other C0 controls except \t \n \r, replaced by spaces
};

// Replaces invalid UTF-8 bytes and control characters (NUL included: Festival
// takes C strings, a NUL would silently cut the text) by spaces, so that the
// valid rest is spoken. Everything else, quotes, parentheses and backslashes
// included, is kept as it is: it is data to the tokenizer, never code.
PreparedText prepareText(const std::string& raw);

// True when `text` has no byte Festival would read as a token (only
// spaces, tabs, newlines and carriage returns, or nothing).
bool isBlank(const std::string& text);

// End (exclusive) of the piece of `text` that starts at `begin`: at least
// `target` bytes (unless the text ends first), extended to the end of the
// token it stops in, so that the next piece starts with whitespace (or at the
// end). Festival's tokenizer then sees the same tokens, with the same
// whitespace before each, as it would in one piece.
size_t nextPieceEnd(const std::string& text, size_t begin, size_t target);

}  // namespace miketalk
