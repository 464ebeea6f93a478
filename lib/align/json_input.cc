// SPDX-License-Identifier: LGPL-2.1-or-later
#include "align/json_input.h"

#include <cmath>

#include "common/error.h"

namespace miketalk {
namespace json_input {

Parser parse(const std::string& text, const std::string& where) {
  Parser parser(json_parser_new());
  GError* error = nullptr;
  if (!json_parser_load_from_data(parser.get(), text.data(), static_cast<gssize>(text.size()), &error)) {
    std::string why = error != nullptr ? error->message : "unknown error";
    g_clear_error(&error);
    throw Error("this is not valid JSON (" + why + "); a truncated file?", where);
  }
  if (json_parser_get_root(parser.get()) == nullptr) throw Error("the JSON is empty", where);
  return parser;
}

namespace {
JsonNode* member(JsonObject* object, const char* name, const std::string& where) {
  JsonNode* n = json_object_get_member(object, name);
  if (n == nullptr) throw Error(std::string("the member \"") + name + "\" is missing", where);
  return n;
}
}  // namespace

int64_t integer(JsonObject* object, const char* name, const std::string& where) {
  JsonNode* n = member(object, name, where);
  if (JSON_NODE_HOLDS_VALUE(n) && json_node_get_value_type(n) == G_TYPE_INT64) return json_node_get_int(n);
  throw Error(std::string("the member \"") + name + "\" is not an integer", where);
}

int64_t secondsAsNs(JsonObject* object, const char* name, const std::string& where) {
  JsonNode* n = member(object, name, where);
  if (JSON_NODE_HOLDS_VALUE(n)) {
    GType t = json_node_get_value_type(n);
    double s = t == G_TYPE_INT64    ? static_cast<double>(json_node_get_int(n))
               : t == G_TYPE_DOUBLE ? json_node_get_double(n)
                                    : -1.0;
    if (s >= 0 && s < 1e9) return std::llround(s * 1e9);
  }
  throw Error(std::string("the member \"") + name + "\" is not a non-negative number of seconds", where);
}

std::string string(JsonObject* object, const char* name, const std::string& where) {
  JsonNode* n = member(object, name, where);
  if (JSON_NODE_HOLDS_VALUE(n) && json_node_get_value_type(n) == G_TYPE_STRING)
    return json_node_get_string(n);
  throw Error(std::string("the member \"") + name + "\" is not a string", where);
}

const char* which(JsonObject* object, std::initializer_list<const char*> names) {
  for (const char* n : names)
    if (json_object_has_member(object, n)) return n;
  return nullptr;
}

}  // namespace json_input
}  // namespace miketalk
