// SPDX-License-Identifier: LGPL-2.1-or-later
#include "align/label_parse.h"

#include "align/decimal_time.h"
#include "common/error.h"

namespace miketalk {
namespace label_parse {

std::vector<Line> splitLines(std::string_view text) {
  std::vector<Line> lines;
  int number = 1;
  size_t begin = 0;
  while (begin < text.size()) {
    size_t end = text.find('\n', begin);
    if (end == std::string_view::npos) end = text.size();
    std::string_view l = text.substr(begin, end - begin);
    if (!l.empty() && l.back() == '\r') l.remove_suffix(1);
    lines.push_back({l, number++});
    begin = end + 1;
  }
  return lines;
}

std::vector<std::string_view> fields(std::string_view line) {
  std::vector<std::string_view> out;
  size_t i = 0;
  while (i < line.size()) {
    while (i < line.size() && (line[i] == ' ' || line[i] == '\t')) ++i;
    size_t b = i;
    while (i < line.size() && line[i] != ' ' && line[i] != '\t') ++i;
    if (i > b) out.push_back(line.substr(b, i - b));
  }
  return out;
}

std::string at(const std::string& source, int line) {
  return line > 0 ? source + ":" + std::to_string(line) : source;
}

namespace {

std::string seconds(int64_t ns) { return ns == kOpenEnd ? "the end" : formatSeconds(ns, 6) + " s"; }

// The raw labels with every kUntilNext end resolved, checked for order.
std::vector<RawLabel> ordered(const std::vector<RawLabel>& raw, const std::string& source) {
  std::vector<RawLabel> out = raw;
  for (size_t i = 0; i < out.size(); ++i) {
    if (out[i].end_ns == kUntilNext) out[i].end_ns = i + 1 < out.size() ? out[i + 1].start_ns : kOpenEnd;
  }
  for (size_t i = 0; i < out.size(); ++i) {
    const RawLabel& l = out[i];
    if (l.end_ns < l.start_ns)
      throw Error("the label '" + l.label + "' ends (" + seconds(l.end_ns) + ") before it starts (" +
                      seconds(l.start_ns) + "); fix its times",
                  at(source, l.line));
    if (i == 0) continue;
    const RawLabel& p = out[i - 1];
    if (l.start_ns < p.start_ns)
      throw Error("the label '" + l.label + "' starts at " + seconds(l.start_ns) + ", before the label '" +
                      p.label + "' of line " + std::to_string(p.line) + " (" + seconds(p.start_ns) +
                      "); labels must be sorted by time",
                  at(source, l.line));
    if (l.start_ns < p.end_ns)
      throw Error("the label '" + l.label + "' starts at " + seconds(l.start_ns) + ", before the label '" +
                      p.label + "' of line " + std::to_string(p.line) + " ends (" + seconds(p.end_ns) +
                      "); labels must not overlap",
                  at(source, l.line));
  }
  return out;
}

}  // namespace

std::vector<LabelPhone> finishPhones(const std::vector<RawLabel>& raw, const std::string& source,
                                     const std::function<std::string(const std::string&)>& to_phone,
                                     const std::string& what) {
  std::vector<LabelPhone> out;
  for (const RawLabel& l : ordered(raw, source)) {
    std::string phone = to_phone(l.label);
    if (phone.empty())
      throw Error("'" + l.label + "' is not a " + what +
                      " speechalign knows; docs/speechalign.md lists the names it maps",
                  at(source, l.line));
    if (l.end_ns == l.start_ns) continue;  // shows nothing
    out.push_back({phone, l.start_ns, l.end_ns, l.line});
  }
  return out;
}

std::vector<TimedWord> finishWords(const std::vector<RawLabel>& raw, const std::string& source) {
  std::vector<TimedWord> out;
  for (const RawLabel& l : ordered(raw, source)) {
    if (l.label.empty()) continue;
    out.push_back({l.label, l.start_ns, l.end_ns});
  }
  return out;
}

}  // namespace label_parse
}  // namespace miketalk
