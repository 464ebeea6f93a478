// SPDX-License-Identifier: LGPL-2.1-or-later
// JSON through json-glib for the JSON label formats: one parsed document and
// checked accessors whose errors name the file, the line and the member.
#pragma once

#include <json-glib/json-glib.h>

#include <cstdint>
#include <memory>
#include <string>

namespace miketalk {
namespace json_input {

struct ParserDeleter {
  void operator()(JsonParser* p) const { g_object_unref(p); }
};
using Parser = std::unique_ptr<JsonParser, ParserDeleter>;

// Parses `text`; throws miketalk::Error naming `where` (source or
// source:line) and json-glib's reason. The root stays owned by the parser.
Parser parse(const std::string& text, const std::string& where);

// Member `name` of `object` as an integer, a number (ns from seconds) or a
// string; throws naming `where` and the member when it is missing or of
// another type.
int64_t integer(JsonObject* object, const char* name, const std::string& where);
int64_t secondsAsNs(JsonObject* object, const char* name, const std::string& where);
std::string string(JsonObject* object, const char* name, const std::string& where);

// The first of `names` that `object` has, or nullptr.
const char* which(JsonObject* object, std::initializer_list<const char*> names);

}  // namespace json_input
}  // namespace miketalk
