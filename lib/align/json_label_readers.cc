// SPDX-License-Identifier: LGPL-2.1-or-later
// The JSON label formats:
// - Amazon Polly speech marks: JSON lines, {"time": ms, "type": "viseme" |
//   "word" | "sentence" | "ssml", "value": ...}; a viseme lasts until the next
//   viseme, a word until the next word or the next "sil" viseme.
// - Azure Speech viseme events, as an array (or JSON lines) of
//   {"AudioOffset": ticks of 100 ns, "VisemeId": 0..21} (the SDK's
//   VisemeReceived event fields; lower-case first letters accepted).
// - Rhubarb Lip Sync JSON: {"mouthCues": [{"start": s, "end": s, "value":
//   shape}, ...]} (and "metadata", ignored).
#include "align/decimal_time.h"
#include "align/json_input.h"
#include "align/label_formats.h"
#include "align/label_parse.h"
#include "align/label_phones.h"
#include "common/error.h"

namespace miketalk {
namespace label_parse {

namespace {

JsonObject* objectOf(JsonNode* node, const std::string& where, const char* what) {
  if (node == nullptr || !JSON_NODE_HOLDS_OBJECT(node))
    throw Error(std::string(what) + " is not a JSON object", where);
  return json_node_get_object(node);
}

}  // namespace

LabelTrack parsePollyMarks(const std::string& text, const std::string& source) {
  std::vector<RawLabel> visemes;
  std::vector<RawLabel> words;
  for (const Line& line : splitLines(text)) {
    if (fields(line.text).empty()) continue;
    const std::string where = at(source, line.number);
    json_input::Parser p = json_input::parse(std::string(line.text), where);
    JsonObject* o = objectOf(json_parser_get_root(p.get()), where, "a speech mark");
    int64_t ms = json_input::integer(o, "time", where);
    if (ms < 0) throw Error("the speech mark's \"time\" is negative", where);
    if (ms > kMaxLabelSeconds * 1000)
      throw Error("the speech mark's \"time\" is past any recording's end", where);
    std::string type = json_input::string(o, "type", where);
    if (type == "viseme") {
      visemes.push_back({json_input::string(o, "value", where), ms * 1000000, kUntilNext, line.number});
    } else if (type == "word") {
      words.push_back({json_input::string(o, "value", where), ms * 1000000, kUntilNext, line.number});
    } else if (type != "sentence" && type != "ssml") {
      throw Error(
          "the speech mark type \"" + type + "\" is not one of Polly's (viseme, word, sentence, ssml)",
          where);
    }
  }
  LabelTrack track;
  track.source = source;
  track.format = labelFormatName(LabelFormat::kPollyMarks);
  track.phones = finishPhones(visemes, source, radioPhoneForPollyViseme, "Polly viseme");
  // A word ends at the next word, or earlier at the pause after it.
  for (size_t i = 0; i < words.size(); ++i) {
    int64_t end = i + 1 < words.size() ? words[i + 1].start_ns : kOpenEnd;
    for (const LabelPhone& v : track.phones)
      if (v.phone == "pau" && v.start_ns > words[i].start_ns && v.start_ns < end) {
        end = v.start_ns;
        break;
      }
    words[i].end_ns = end;
  }
  track.words = finishWords(words, source);
  return track;
}

LabelTrack parseAzureVisemes(const std::string& text, const std::string& source) {
  std::vector<RawLabel> raw;
  auto add = [&](JsonNode* node, const std::string& where, int line) {
    JsonObject* o = objectOf(node, where, "a viseme event");
    const char* offset = json_input::which(o, {"AudioOffset", "audioOffset"});
    const char* id = json_input::which(o, {"VisemeId", "visemeId"});
    if (offset == nullptr || id == nullptr)
      throw Error("a viseme event needs \"AudioOffset\" (100 ns ticks) and \"VisemeId\" (0-21)", where);
    int64_t ticks = json_input::integer(o, offset, where);
    int64_t v = json_input::integer(o, id, where);
    if (ticks < 0) throw Error("the viseme event's AudioOffset is negative", where);
    // Found by fuzz_label_files: ticks * 100 overflowed.
    if (ticks > kMaxLabelSeconds * 10000000)
      throw Error("the viseme event's AudioOffset is past any recording's end", where);
    raw.push_back({std::to_string(v), ticks * 100, kUntilNext, line});
  };
  size_t first = text.find_first_not_of(" \t\r\n\xEF\xBB\xBF");
  if (first != std::string::npos && text[first] == '[') {
    json_input::Parser p = json_input::parse(text, source);
    JsonNode* root = json_parser_get_root(p.get());
    JsonArray* a = json_node_get_array(root);
    for (guint i = 0; i < json_array_get_length(a); ++i)
      add(json_array_get_element(a, i), source + ": event " + std::to_string(i + 1), 0);
  } else {
    for (const Line& line : splitLines(text)) {
      if (fields(line.text).empty()) continue;
      const std::string where = at(source, line.number);
      json_input::Parser p = json_input::parse(std::string(line.text), where);
      add(json_parser_get_root(p.get()), where, line.number);
    }
  }
  LabelTrack track;
  track.source = source;
  track.format = labelFormatName(LabelFormat::kAzureVisemes);
  track.phones = finishPhones(
      raw, source,
      [](const std::string& id) {
        char* end = nullptr;
        long v = std::strtol(id.c_str(), &end, 10);
        return *end == '\0' ? radioPhoneForAzureViseme(v) : std::string();
      },
      "Azure viseme ID (0-21)");
  return track;
}

LabelTrack parseRhubarbJson(const std::string& text, const std::string& source) {
  json_input::Parser p = json_input::parse(text, source);
  JsonObject* root = objectOf(json_parser_get_root(p.get()), source, "the file");
  JsonNode* cues = json_object_get_member(root, "mouthCues");
  if (cues == nullptr || !JSON_NODE_HOLDS_ARRAY(cues))
    throw Error("the member \"mouthCues\" (an array) is missing; this is not Rhubarb JSON output", source);
  JsonArray* a = json_node_get_array(cues);
  std::vector<RawLabel> raw;
  for (guint i = 0; i < json_array_get_length(a); ++i) {
    const std::string where = source + ": mouthCues[" + std::to_string(i) + "]";
    JsonObject* o = objectOf(json_array_get_element(a, i), where, "a mouth cue");
    raw.push_back({json_input::string(o, "value", where), json_input::secondsAsNs(o, "start", where),
                   json_input::secondsAsNs(o, "end", where), 0});
  }
  LabelTrack track;
  track.source = source;
  track.format = labelFormatName(LabelFormat::kRhubarbJson);
  track.phones = finishPhones(raw, source, radioPhoneForRhubarbShape, "Rhubarb mouth shape (A-H, X)");
  return track;
}

}  // namespace label_parse
}  // namespace miketalk
