// SPDX-License-Identifier: LGPL-2.1-or-later
#include "tts/markup_text.h"

#include <glib.h>

#include "common/error.h"

namespace miketalk {

namespace {

void onText(GMarkupParseContext*, const gchar* text, gsize len, gpointer user_data, GError**) {
  static_cast<std::string*>(user_data)->append(text, len);
}

}  // namespace

std::string markupText(const std::string& markup) {
  // GLib's GMarkup parses the XML subset Pango markup is; a wrapping element
  // makes text outside any tag legal, as Pango itself does.
  GMarkupParser parser = {};
  parser.text = onText;
  std::string out;
  GMarkupParseContext* context = g_markup_parse_context_new(&parser, G_MARKUP_DEFAULT_FLAGS, &out, nullptr);
  const std::string wrapped = "<markup>" + markup + "</markup>";
  GError* error = nullptr;
  bool ok =
      g_markup_parse_context_parse(context, wrapped.data(), static_cast<gssize>(wrapped.size()), &error) &&
      g_markup_parse_context_end_parse(context, &error);
  g_markup_parse_context_free(context);
  if (!ok) {
    std::string what = error ? error->message : "unknown error";
    g_clear_error(&error);
    throw Error("The timed text is not valid Pango markup (" + what +
                    "); it was not spoken. Send well-formed markup, or caps format=utf8 for plain text.",
                "text pad buffer");
  }
  return out;
}

}  // namespace miketalk
