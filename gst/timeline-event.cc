// SPDX-License-Identifier: LGPL-2.1-or-later
// The miketalk/utterance wire format (docs/timeline-event.md): one place that
// writes it and one that reads it, so that producer and consumers cannot
// drift apart. Parsing trusts nothing: every field's type, every count and
// every time is checked before *out is touched.
#include "timeline-event.h"

#include <string>
#include <vector>

#include "timeline/integer_time.h"
#include "timeline/timeline_rules.h"

namespace miketalk {

namespace {

constexpr int kVersion = 1;

void appendString(GValue* array, const std::string& s) {
  GValue v = G_VALUE_INIT;
  g_value_init(&v, G_TYPE_STRING);
  g_value_set_string(&v, s.c_str());
  gst_value_array_append_and_take_value(array, &v);
}

void appendInt64(GValue* array, int64_t x) {
  GValue v = G_VALUE_INIT;
  g_value_init(&v, G_TYPE_INT64);
  g_value_set_int64(&v, x);
  gst_value_array_append_and_take_value(array, &v);
}

void takeArray(GstStructure* s, const char* field, GValue* array) {
  gst_structure_take_value(s, field, array);
}

// Typed field readers: false and *error naming the field when it is missing
// or of another type.
bool getUint64(const GstStructure* s, const char* field, guint64* out, std::string* error) {
  const GValue* v = gst_structure_get_value(s, field);
  if (v == nullptr || !G_VALUE_HOLDS_UINT64(v)) {
    *error = std::string("field '") + field + "' is missing or not a guint64";
    return false;
  }
  *out = g_value_get_uint64(v);
  return true;
}

bool getInt64(const GstStructure* s, const char* field, gint64* out, std::string* error) {
  const GValue* v = gst_structure_get_value(s, field);
  if (v == nullptr || !G_VALUE_HOLDS_INT64(v)) {
    *error = std::string("field '") + field + "' is missing or not a gint64";
    return false;
  }
  *out = g_value_get_int64(v);
  return true;
}

bool getInt(const GstStructure* s, const char* field, int* out, std::string* error) {
  const GValue* v = gst_structure_get_value(s, field);
  if (v == nullptr || !G_VALUE_HOLDS_INT(v)) {
    *error = std::string("field '") + field + "' is missing or not a gint";
    return false;
  }
  *out = g_value_get_int(v);
  return true;
}

bool getString(const GstStructure* s, const char* field, std::string* out, std::string* error) {
  const GValue* v = gst_structure_get_value(s, field);
  if (v == nullptr || !G_VALUE_HOLDS_STRING(v) || g_value_get_string(v) == nullptr ||
      *g_value_get_string(v) == '\0') {
    *error = std::string("field '") + field + "' is missing, not a string or empty";
    return false;
  }
  *out = g_value_get_string(v);
  return true;
}

bool getStringArray(const GstStructure* s, const char* field, std::vector<std::string>* out,
                    std::string* error) {
  const GValue* v = gst_structure_get_value(s, field);
  if (v == nullptr || !GST_VALUE_HOLDS_ARRAY(v)) {
    *error = std::string("field '") + field + "' is missing or not a GstValueArray";
    return false;
  }
  guint n = gst_value_array_get_size(v);
  out->clear();
  out->reserve(n);
  for (guint i = 0; i < n; ++i) {
    const GValue* e = gst_value_array_get_value(v, i);
    if (!G_VALUE_HOLDS_STRING(e) || g_value_get_string(e) == nullptr) {
      *error = std::string("field '") + field + "': element " + std::to_string(i) + " is not a string";
      return false;
    }
    out->push_back(g_value_get_string(e));
  }
  return true;
}

bool getInt64Array(const GstStructure* s, const char* field, std::vector<int64_t>* out, std::string* error) {
  const GValue* v = gst_structure_get_value(s, field);
  if (v == nullptr || !GST_VALUE_HOLDS_ARRAY(v)) {
    *error = std::string("field '") + field + "' is missing or not a GstValueArray";
    return false;
  }
  guint n = gst_value_array_get_size(v);
  out->clear();
  out->reserve(n);
  for (guint i = 0; i < n; ++i) {
    const GValue* e = gst_value_array_get_value(v, i);
    if (!G_VALUE_HOLDS_INT64(e)) {
      *error = std::string("field '") + field + "': element " + std::to_string(i) + " is not a gint64";
      return false;
    }
    out->push_back(g_value_get_int64(e));
  }
  return true;
}

bool getIntArray(const GstStructure* s, const char* field, std::vector<int>* out, std::string* error) {
  const GValue* v = gst_structure_get_value(s, field);
  if (v == nullptr || !GST_VALUE_HOLDS_ARRAY(v)) {
    *error = std::string("field '") + field + "' is missing or not a GstValueArray";
    return false;
  }
  guint n = gst_value_array_get_size(v);
  out->clear();
  out->reserve(n);
  for (guint i = 0; i < n; ++i) {
    const GValue* e = gst_value_array_get_value(v, i);
    if (!G_VALUE_HOLDS_INT(e)) {
      *error = std::string("field '") + field + "': element " + std::to_string(i) + " is not a gint";
      return false;
    }
    out->push_back(g_value_get_int(e));
  }
  return true;
}

constexpr const char* kAccentFields[] = {"accent-labels", "accent-words", "accent-starts", "accent-ends"};

void setAccentArrays(GstStructure* s, const std::vector<TimedAccent>& accents) {
  if (accents.empty()) return;  // optional: absent when there are none
  GValue labels = G_VALUE_INIT, words = G_VALUE_INIT, starts = G_VALUE_INIT, ends = G_VALUE_INIT;
  g_value_init(&labels, GST_TYPE_ARRAY);
  g_value_init(&words, GST_TYPE_ARRAY);
  g_value_init(&starts, GST_TYPE_ARRAY);
  g_value_init(&ends, GST_TYPE_ARRAY);
  for (const TimedAccent& a : accents) {
    appendString(&labels, a.label);
    GValue w = G_VALUE_INIT;
    g_value_init(&w, G_TYPE_INT);
    g_value_set_int(&w, a.word);
    gst_value_array_append_and_take_value(&words, &w);
    appendInt64(&starts, a.start_ns);
    appendInt64(&ends, a.end_ns);
  }
  takeArray(s, kAccentFields[0], &labels);
  takeArray(s, kAccentFields[1], &words);
  takeArray(s, kAccentFields[2], &starts);
  takeArray(s, kAccentFields[3], &ends);
}

// The optional accent fields of an otherwise valid utterance `u`: all four
// or none. False with *error naming the field when they are malformed (the
// caller drops the accents, not the utterance).
bool parseAccents(const GstStructure* s, const UtteranceTimeline& u, std::vector<TimedAccent>* out,
                  std::string* error) {
  out->clear();
  int present = 0;
  for (const char* field : kAccentFields) present += gst_structure_has_field(s, field) ? 1 : 0;
  if (present == 0) return true;
  std::vector<std::string> labels;
  std::vector<int> words;
  std::vector<int64_t> starts, ends;
  if (!getStringArray(s, kAccentFields[0], &labels, error) || !getIntArray(s, kAccentFields[1], &words, error) ||
      !getInt64Array(s, kAccentFields[2], &starts, error) || !getInt64Array(s, kAccentFields[3], &ends, error))
    return false;
  if (words.size() != labels.size() || starts.size() != labels.size() || ends.size() != labels.size()) {
    *error = "fields 'accent-labels', 'accent-words', 'accent-starts' and 'accent-ends' have " +
             std::to_string(labels.size()) + ", " + std::to_string(words.size()) + ", " +
             std::to_string(starts.size()) + " and " + std::to_string(ends.size()) + " elements";
    return false;
  }
  int64_t previous_start = 0;
  for (size_t i = 0; i < labels.size(); ++i) {
    const std::string where = "accent " + std::to_string(i);
    if (words[i] < 0 || static_cast<size_t>(words[i]) >= u.words.size()) {
      *error = "field 'accent-words': " + where + " names word " + std::to_string(words[i]) + " of " +
               std::to_string(u.words.size());
      return false;
    }
    const TimedWord& w = u.words[static_cast<size_t>(words[i])];
    if (starts[i] < previous_start) {
      *error = "field 'accent-starts': " + where + " starts before the accent before it";
      return false;
    }
    if (starts[i] < w.start_ns || ends[i] < starts[i] || ends[i] > w.end_ns) {
      *error = "fields 'accent-starts'/'accent-ends': " + where + " [" + std::to_string(starts[i]) + ", " +
               std::to_string(ends[i]) + "] ns is not inside its word " + std::to_string(words[i]) + " [" +
               std::to_string(w.start_ns) + ", " + std::to_string(w.end_ns) + "] ns";
      return false;
    }
    previous_start = starts[i];
    out->push_back({labels[i], words[i], starts[i], ends[i]});
  }
  return true;
}

// Phones and words travel as three parallel arrays each: labels, starts, ends.
template <typename Timed>
void setTimedArrays(GstStructure* s, const std::vector<Timed>& items, std::string Timed::*label,
                    const char* labels_field, const char* starts_field, const char* ends_field) {
  GValue labels = G_VALUE_INIT, starts = G_VALUE_INIT, ends = G_VALUE_INIT;
  g_value_init(&labels, GST_TYPE_ARRAY);
  g_value_init(&starts, GST_TYPE_ARRAY);
  g_value_init(&ends, GST_TYPE_ARRAY);
  for (const Timed& item : items) {
    appendString(&labels, item.*label);
    appendInt64(&starts, item.start_ns);
    appendInt64(&ends, item.end_ns);
  }
  takeArray(s, labels_field, &labels);
  takeArray(s, starts_field, &starts);
  takeArray(s, ends_field, &ends);
}

}  // namespace

GstStructure* utteranceStructureNew(const UtteranceTimeline& u, GstClockTime stream_start) {
  GstStructure* s = gst_structure_new(
      kUtteranceEventName, "version", G_TYPE_INT, kVersion, "id", G_TYPE_UINT64, static_cast<guint64>(u.id),
      "stream-start", G_TYPE_UINT64, static_cast<guint64>(stream_start), "duration", G_TYPE_UINT64,
      static_cast<guint64>(u.duration_ns()), "sample-rate", G_TYPE_INT, u.sample_rate, "samples",
      G_TYPE_INT64, static_cast<gint64>(u.samples), "voice", G_TYPE_STRING, u.voice.c_str(), "phone-set",
      G_TYPE_STRING, u.phone_set.c_str(), nullptr);
  setTimedArrays(s, u.phones, &TimedPhone::name, "phone-names", "phone-starts", "phone-ends");
  setTimedArrays(s, u.words, &TimedWord::text, "word-texts", "word-starts", "word-ends");
  setAccentArrays(s, u.accents);
  return s;
}

GstEvent* utteranceEventNew(const UtteranceTimeline& utterance, GstClockTime stream_start) {
  return gst_event_new_custom(GST_EVENT_CUSTOM_DOWNSTREAM_STICKY,
                              utteranceStructureNew(utterance, stream_start));
}

bool isUtteranceEvent(GstEvent* event) {
  return event != nullptr && GST_EVENT_TYPE(event) == GST_EVENT_CUSTOM_DOWNSTREAM_STICKY &&
         gst_event_has_name(event, kUtteranceEventName);
}

bool parseUtteranceStructure(const GstStructure* s, UtteranceTimeline* out, GstClockTime* stream_start,
                             std::string* error, std::vector<std::string>* warnings) {
  std::string e;
  auto fail = [&](const std::string& why) {
    *error = std::string(kUtteranceEventName) + ": " + why;
    return false;
  };
  if (s == nullptr) return fail("no structure");
  if (!gst_structure_has_name(s, kUtteranceEventName))
    return fail(std::string("structure is named '") + gst_structure_get_name(s) + "'");

  int version = 0;
  if (!getInt(s, "version", &version, &e)) return fail(e);
  if (version != kVersion)
    return fail("version " + std::to_string(version) + " is not the supported version " +
                std::to_string(kVersion));

  UtteranceTimeline u;
  guint64 id = 0, start = 0, duration = 0;
  gint64 samples = 0;
  if (!getUint64(s, "id", &id, &e) || !getUint64(s, "stream-start", &start, &e) ||
      !getUint64(s, "duration", &duration, &e) || !getInt(s, "sample-rate", &u.sample_rate, &e) ||
      !getInt64(s, "samples", &samples, &e) || !getString(s, "voice", &u.voice, &e) ||
      !getString(s, "phone-set", &u.phone_set, &e))
    return fail(e);
  if (!GST_CLOCK_TIME_IS_VALID(start)) return fail("field 'stream-start' is GST_CLOCK_TIME_NONE");
  u.id = id;
  u.samples = samples;

  std::vector<std::string> names, texts;
  std::vector<int64_t> starts, ends, wstarts, wends;
  if (!getStringArray(s, "phone-names", &names, &e) || !getInt64Array(s, "phone-starts", &starts, &e) ||
      !getInt64Array(s, "phone-ends", &ends, &e) || !getStringArray(s, "word-texts", &texts, &e) ||
      !getInt64Array(s, "word-starts", &wstarts, &e) || !getInt64Array(s, "word-ends", &wends, &e))
    return fail(e);
  if (starts.size() != names.size() || ends.size() != names.size())
    return fail("phone-names, phone-starts and phone-ends have " + std::to_string(names.size()) + ", " +
                std::to_string(starts.size()) + " and " + std::to_string(ends.size()) + " elements");
  if (wstarts.size() != texts.size() || wends.size() != texts.size())
    return fail("word-texts, word-starts and word-ends have " + std::to_string(texts.size()) + ", " +
                std::to_string(wstarts.size()) + " and " + std::to_string(wends.size()) + " elements");
  u.phones.reserve(names.size());
  for (size_t i = 0; i < names.size(); ++i) u.phones.push_back({names[i], starts[i], ends[i]});
  u.words.reserve(texts.size());
  for (size_t i = 0; i < texts.size(); ++i) u.words.push_back({texts[i], wstarts[i], wends[i]});

  // The values: the one rule every reader of a timeline applies
  // (lib/timeline/timeline_rules.h), then the field only the wire carries.
  const std::string problem = timelineShapeProblem(u);
  if (!problem.empty()) return fail(problem);
  const int64_t expected_duration = u.duration_ns();
  if (duration != static_cast<guint64>(expected_duration))
    return fail("field 'duration' " + std::to_string(duration) +
                " ns is not samples/sample-rate = " + std::to_string(expected_duration) + " ns");

  // Optional: malformed accents cost the accents only.
  if (!parseAccents(s, u, &u.accents, &e)) {
    u.accents.clear();
    if (warnings != nullptr)
      warnings->push_back(std::string(kUtteranceEventName) + ": " + e + "; the accents are ignored");
  }

  *out = std::move(u);
  if (stream_start != nullptr) *stream_start = start;
  return true;
}

bool parseUtteranceEvent(GstEvent* event, UtteranceTimeline* out, GstClockTime* stream_start,
                         std::string* error, std::vector<std::string>* warnings) {
  if (!isUtteranceEvent(event)) {
    *error = std::string(kUtteranceEventName) + ": not a sticky custom downstream event of that name";
    return false;
  }
  return parseUtteranceStructure(gst_event_get_structure(event), out, stream_start, error, warnings);
}

}  // namespace miketalk
