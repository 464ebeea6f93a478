// SPDX-License-Identifier: LGPL-2.1-or-later
// What the label readers share: raw labels as a file gives them, line
// splitting, and the one place that checks order and maps names.
#pragma once

#include <cstdint>
#include <functional>
#include <string>
#include <string_view>
#include <vector>

#include "align/label_track.h"

namespace miketalk {
namespace label_parse {

// end_ns of a label that ends where the next one starts.
constexpr int64_t kUntilNext = -1;

struct RawLabel {
  std::string label;
  int64_t start_ns = 0;
  int64_t end_ns = 0;  // or kUntilNext, or kOpenEnd
  int line = 0;
};

struct Line {
  std::string_view text;  // without the line end
  int number = 0;         // 1-based
};
std::vector<Line> splitLines(std::string_view text);

// Whitespace-separated fields of a line.
std::vector<std::string_view> fields(std::string_view line);

// "<source>:<line>" for Error's where().
std::string at(const std::string& source, int line);

// Checks the labels are in time order and do not overlap (kUntilNext ends
// become the next label's start, the last one kOpenEnd), maps each label
// through `to_phone` (an empty result is an error naming the label and
// `what`, e.g. "phone" or "Polly viseme") and drops zero-length ones.
std::vector<LabelPhone> finishPhones(const std::vector<RawLabel>& raw, const std::string& source,
                                     const std::function<std::string(const std::string&)>& to_phone,
                                     const std::string& what);

// Checks word order (sorted by start, no overlap); drops empty labels.
std::vector<TimedWord> finishWords(const std::vector<RawLabel>& raw, const std::string& source);

// Format readers (label_formats.cc dispatches).
LabelTrack parseTextGrid(const std::string& text, const std::string& source);
LabelTrack parseHtkLab(const std::string& text, const std::string& source);
LabelTrack parseAudacityLabels(const std::string& text, const std::string& source);
LabelTrack parseFestivalSegs(const std::string& text, const std::string& source);
LabelTrack parsePollyMarks(const std::string& text, const std::string& source);
LabelTrack parseAzureVisemes(const std::string& text, const std::string& source);
LabelTrack parseRhubarbTsv(const std::string& text, const std::string& source);
LabelTrack parseRhubarbJson(const std::string& text, const std::string& source);

}  // namespace label_parse
}  // namespace miketalk
