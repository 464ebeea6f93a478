// SPDX-License-Identifier: LGPL-2.1-or-later
#include "tts/festival_uri.h"

#include <glib.h>

#include <memory>

#include "common/error.h"
#include "tts/festival_engine.h"

namespace miketalk {

namespace {

constexpr const char* kScheme = "festival:";

std::string unescape(const std::string& s, const std::string& uri) {
  gchar* out = g_uri_unescape_string(s.c_str(), nullptr);
  if (out == nullptr)
    throw Error("The URI has invalid percent-encoding; encode the text with %XX escapes.", uri);
  std::string text(out);
  g_free(out);
  return text;
}

std::string escape(const std::string& s) {
  gchar* out = g_uri_escape_string(s.c_str(), nullptr, TRUE);
  std::string text(out);
  g_free(out);
  return text;
}

}  // namespace

FestivalUri parseFestivalUri(const std::string& uri) {
  if (g_ascii_strncasecmp(uri.c_str(), kScheme, 9) != 0)
    throw Error("Not a festival: URI; write festival:TEXT or festival:?text=TEXT&voice=NAME&rate=R.", uri);
  std::string rest = uri.substr(9);
  if (rest.rfind("//", 0) == 0) rest = rest.substr(2);
  FestivalUri out;
  if (rest.empty() || rest[0] != '?') {
    out.text = unescape(rest, uri);
    return out;
  }
  GError* error = nullptr;
  std::unique_ptr<GHashTable, void (*)(GHashTable*)> params(
      g_uri_parse_params(rest.c_str() + 1, -1, "&", G_URI_PARAMS_NONE, &error), g_hash_table_unref);
  if (!params) {
    std::string why = error ? error->message : "unparsable parameters";
    g_clear_error(&error);
    throw Error("The URI's parameters cannot be read (" + why + "); write ?text=TEXT&voice=NAME&rate=R.",
                uri);
  }
  GHashTableIter it;
  gpointer key, value;
  g_hash_table_iter_init(&it, params.get());
  while (g_hash_table_iter_next(&it, &key, &value)) {
    const std::string k = static_cast<const char*>(key), v = static_cast<const char*>(value);
    if (k == "text") {
      out.text = v;
    } else if (k == "voice") {
      out.voice = v;
    } else if (k == "rate") {
      gchar* end = nullptr;
      double rate = g_ascii_strtod(v.c_str(), &end);
      if (v.empty() || end == nullptr || *end != '\0')
        throw Error("The URI's rate \"" + v + "\" is not a number; give a speaking-rate factor like 1.5.",
                    uri);
      FestivalEngine::checkRate(rate);
      out.rate = rate;
    } else {
      throw Error("The URI has an unknown parameter \"" + k + "\"; festival: URIs take text, voice and rate.",
                  uri);
    }
  }
  return out;
}

std::string festivalUri(const std::string& text, const std::string& voice, double rate) {
  gchar buffer[G_ASCII_DTOSTR_BUF_SIZE];
  g_ascii_dtostr(buffer, sizeof(buffer), rate);
  return std::string(kScheme) + "?text=" + escape(text) + "&voice=" + escape(voice) + "&rate=" + buffer;
}

}  // namespace miketalk
