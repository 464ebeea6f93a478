// SPDX-License-Identifier: LGPL-2.1-or-later
#include "align/timeline_writers.h"

#include <json-glib/json-glib.h>

#include <algorithm>
#include <cstdio>
#include <vector>

#include "align/decimal_time.h"

namespace miketalk {

namespace {

struct Cue {
  std::string value;
  int64_t start, end;
};

int64_t endOf(int64_t end, const WrittenTimeline& t) { return end == kOpenEnd ? t.duration_ns : end; }

// Phones with the gaps (and the tail to the duration) as pau.
std::vector<Cue> phoneCues(const WrittenTimeline& t) {
  std::vector<Cue> out;
  int64_t at = 0;
  for (const LabelPhone& p : t.track.phones) {
    if (p.start_ns > at) out.push_back({"pau", at, p.start_ns});
    int64_t e = endOf(p.end_ns, t);
    if (e > p.start_ns) out.push_back({p.phone, p.start_ns, e});
    at = std::max(at, e);
  }
  if (t.duration_ns > at) out.push_back({"pau", at, t.duration_ns});
  return out;
}

// Consecutive phones with the same Rhubarb shape as one cue.
std::vector<Cue> mouthCues(const WrittenTimeline& t) {
  std::vector<Cue> out;
  for (const Cue& c : phoneCues(t)) {
    std::string shape(1, rhubarbShapeForPhone(c.value));
    if (!out.empty() && out.back().value == shape)
      out.back().end = c.end;
    else
      out.push_back({shape, c.start, c.end});
  }
  return out;
}

// hh:mm:ss<sep>mmm, rounded to the nearest ms.
std::string clock(int64_t ns, char sep) {
  int64_t ms = (ns + 500000) / 1000000;
  char buf[32];
  std::snprintf(buf, sizeof buf, "%02lld:%02lld:%02lld%c%03lld", static_cast<long long>(ms / 3600000),
                static_cast<long long>(ms / 60000 % 60), static_cast<long long>(ms / 1000 % 60), sep,
                static_cast<long long>(ms % 1000));
  return buf;
}

std::string wordCues(const WrittenTimeline& t, char sep, bool numbered) {
  std::string out;
  int n = 0;
  for (const TimedWord& w : t.track.words) {
    if (numbered) out += std::to_string(++n) + "\n";
    out += clock(w.start_ns, sep) + " --> " + clock(endOf(w.end_ns, t), sep) + "\n" + w.text + "\n\n";
  }
  return out;
}

std::string generate(JsonBuilder* b) {
  JsonNode* root = json_builder_get_root(b);
  JsonGenerator* g = json_generator_new();
  json_generator_set_root(g, root);
  json_generator_set_pretty(g, TRUE);
  json_generator_set_indent(g, 2);
  gchar* s = json_generator_to_data(g, nullptr);
  std::string out(s);
  g_free(s);
  g_object_unref(g);
  json_node_unref(root);
  g_object_unref(b);
  return out + "\n";
}

}  // namespace

char rhubarbShapeForPhone(const std::string& p) {
  static const std::vector<std::pair<const char*, char>> table = {
      {"p", 'A'},  {"b", 'A'},  {"m", 'A'},   {"em", 'A'},  {"f", 'G'},    {"v", 'G'},  {"l", 'H'},
      {"el", 'H'}, {"aa", 'D'}, {"ay", 'D'},  {"aw", 'D'},  {"eh", 'C'},   {"ae", 'C'}, {"ah", 'C'},
      {"ey", 'C'}, {"ao", 'E'}, {"er", 'E'},  {"axr", 'E'}, {"uw", 'F'},   {"uh", 'F'}, {"ow", 'F'},
      {"oy", 'F'}, {"w", 'F'},  {"pau", 'X'}, {"h#", 'X'},  {"brth", 'X'},
  };
  for (const auto& e : table)
    if (p == e.first) return e.second;
  return 'B';  // the other consonants and the closer vowels: teeth together, lips apart
}

std::string writeTimelineJson(const WrittenTimeline& t) {
  JsonBuilder* b = json_builder_new();
  json_builder_begin_object(b);
  json_builder_set_member_name(b, "phone-set");
  json_builder_add_string_value(b, "radio");
  json_builder_set_member_name(b, "duration-ns");
  json_builder_add_int_value(b, t.duration_ns);
  json_builder_set_member_name(b, "phones");
  json_builder_begin_array(b);
  for (const Cue& c : phoneCues(t)) {
    json_builder_begin_object(b);
    json_builder_set_member_name(b, "phone");
    json_builder_add_string_value(b, c.value.c_str());
    json_builder_set_member_name(b, "start-ns");
    json_builder_add_int_value(b, c.start);
    json_builder_set_member_name(b, "end-ns");
    json_builder_add_int_value(b, c.end);
    json_builder_end_object(b);
  }
  json_builder_end_array(b);
  json_builder_set_member_name(b, "words");
  json_builder_begin_array(b);
  for (const TimedWord& w : t.track.words) {
    json_builder_begin_object(b);
    json_builder_set_member_name(b, "text");
    json_builder_add_string_value(b, w.text.c_str());
    json_builder_set_member_name(b, "start-ns");
    json_builder_add_int_value(b, w.start_ns);
    json_builder_set_member_name(b, "end-ns");
    json_builder_add_int_value(b, endOf(w.end_ns, t));
    json_builder_end_object(b);
  }
  json_builder_end_array(b);
  json_builder_end_object(b);
  return generate(b);
}

std::string writeWebVtt(const WrittenTimeline& t) { return "WEBVTT\n\n" + wordCues(t, '.', false); }

std::string writeSrt(const WrittenTimeline& t) { return wordCues(t, ',', true); }

std::string writeRhubarbTsv(const WrittenTimeline& t) {
  // Rhubarb's own layout: each cue's start, then the end time with X.
  std::string out;
  std::vector<Cue> cues = mouthCues(t);
  for (const Cue& c : cues) out += formatSeconds(c.start, 2) + "\t" + c.value + "\n";
  if (cues.empty() || cues.back().value != "X") out += formatSeconds(t.duration_ns, 2) + "\tX\n";
  return out;
}

std::string writeRhubarbJson(const WrittenTimeline& t) {
  // Times as Rhubarb writes them: seconds with two decimals.
  std::string out = "{\n  \"metadata\": {\n    \"duration\": " + formatSeconds(t.duration_ns, 2) +
                    "\n  },\n  \"mouthCues\": [\n";
  std::vector<Cue> cues = mouthCues(t);
  for (size_t i = 0; i < cues.size(); ++i)
    out += "    { \"start\": " + formatSeconds(cues[i].start, 2) +
           ", \"end\": " + formatSeconds(cues[i].end, 2) + ", \"value\": \"" + cues[i].value + "\" }" +
           (i + 1 < cues.size() ? ",\n" : "\n");
  return out + "  ]\n}\n";
}

}  // namespace miketalk
