// SPDX-License-Identifier: LGPL-2.1-or-later
#include "align/label_formats.h"

#include <glib.h>
#include <glib/gstdio.h>

#include <algorithm>
#include <cerrno>
#include <sys/stat.h>
#include <cstdio>
#include <memory>

#include "align/label_parse.h"
#include "common/error.h"

namespace miketalk {

namespace {

struct Named {
  LabelFormat format;
  const char* name;
};
constexpr Named kNames[] = {
    {LabelFormat::kAuto, "auto"},
    {LabelFormat::kTextGrid, "textgrid"},
    {LabelFormat::kHtkLab, "htk"},
    {LabelFormat::kAudacity, "audacity"},
    {LabelFormat::kFestivalSegs, "festival-segs"},
    {LabelFormat::kPollyMarks, "polly"},
    {LabelFormat::kAzureVisemes, "azure"},
    {LabelFormat::kRhubarbTsv, "rhubarb-tsv"},
    {LabelFormat::kRhubarbJson, "rhubarb-json"},
};

bool endsWith(const std::string& s, const std::string& tail) {
  if (s.size() < tail.size()) return false;
  return std::equal(tail.rbegin(), tail.rend(), s.rbegin(),
                    [](char a, char b) { return std::tolower(a) == std::tolower(b); });
}

// Each non-empty line matches `pred` (and there is at least one).
template <typename Pred>
bool everyLine(const std::string& text, Pred pred) {
  bool any = false;
  for (const auto& line : label_parse::splitLines(text)) {
    if (label_parse::fields(line.text).empty()) continue;
    if (!pred(line.text)) return false;
    any = true;
  }
  return any;
}

bool isNumber(std::string_view s) {
  return !s.empty() && s.find_first_not_of("0123456789.") == std::string_view::npos;
}

// Text in UTF-8: UTF-16 with a BOM (what Praat writes for non-ASCII labels)
// is converted, a UTF-8 BOM dropped; invalid UTF-8 is an error naming the line.
std::string asUtf8(const std::string& bytes, const std::string& source) {
  if (bytes.size() >= 2 &&
      ((bytes[0] == '\xFF' && bytes[1] == '\xFE') || (bytes[0] == '\xFE' && bytes[1] == '\xFF'))) {
    const char* from = bytes[0] == '\xFF' ? "UTF-16LE" : "UTF-16BE";
    gsize written = 0;
    GError* error = nullptr;
    gchar* out = g_convert(bytes.data() + 2, static_cast<gssize>(bytes.size() - 2), "UTF-8", from, nullptr,
                           &written, &error);
    if (out == nullptr) {
      std::string why = error != nullptr ? error->message : "conversion failed";
      g_clear_error(&error);
      throw Error("the file starts with a UTF-16 byte-order mark but is not valid UTF-16 (" + why + ")",
                  source);
    }
    std::string s(out, written);
    g_free(out);
    return s;
  }
  std::string s = bytes.compare(0, 3, "\xEF\xBB\xBF") == 0 ? bytes.substr(3) : bytes;
  const gchar* bad = nullptr;
  if (!g_utf8_validate(s.data(), static_cast<gssize>(s.size()), &bad)) {
    int line = 1 + static_cast<int>(std::count(static_cast<const char*>(s.data()), bad, '\n'));
    throw Error(
        "the text is not valid UTF-8 (byte " + std::to_string(bad - s.data()) + "); save the file as UTF-8",
        label_parse::at(source, line));
  }
  return s;
}

}  // namespace

const char* labelFormatName(LabelFormat format) {
  for (const Named& n : kNames)
    if (n.format == format) return n.name;
  return "?";
}

std::optional<LabelFormat> labelFormatFromName(const std::string& name) {
  for (const Named& n : kNames)
    if (name == n.name) return n.format;
  return std::nullopt;
}

std::string labelFormatNames() {
  std::string s;
  for (const Named& n : kNames) s += (s.empty() ? "" : ", ") + std::string(n.name);
  return s;
}

LabelFormat detectLabelFormat(const std::string& text, const std::string& source) {
  size_t first = text.find_first_not_of(" \t\r\n");
  std::string head = first == std::string::npos ? std::string() : text.substr(first, 4096);
  if (head.find("ooTextFile") != std::string::npos && head.find("TextGrid") != std::string::npos)
    return LabelFormat::kTextGrid;
  if (!head.empty() && (head[0] == '{' || head[0] == '[')) {
    if (head.find("\"mouthCues\"") != std::string::npos) return LabelFormat::kRhubarbJson;
    if (head.find("isemeId\"") != std::string::npos) return LabelFormat::kAzureVisemes;
    if (head.find("\"type\"") != std::string::npos && head.find("\"time\"") != std::string::npos)
      return LabelFormat::kPollyMarks;
  }
  bool header_end = false;
  for (const auto& line : label_parse::splitLines(head))
    if (label_parse::fields(line.text) == std::vector<std::string_view>{"#"}) header_end = true;
  if (header_end &&
      (head.find("separator") != std::string::npos || head.find("nfields") != std::string::npos))
    return LabelFormat::kFestivalSegs;
  if (everyLine(text, [](std::string_view l) {
        auto f = label_parse::fields(l);
        return f.size() == 2 && isNumber(f[0]) && f[1].size() == 1 &&
               std::string("ABCDEFGHX").find(f[1][0]) != std::string::npos;
      }))
    return LabelFormat::kRhubarbTsv;
  if (everyLine(text,
                [](std::string_view l) {
                  if (l[0] == '\\') return true;
                  size_t t1 = l.find('\t');
                  if (t1 == std::string_view::npos) return false;
                  size_t t2 = l.find('\t', t1 + 1);
                  return t2 != std::string_view::npos && isNumber(l.substr(0, t1)) &&
                         isNumber(l.substr(t1 + 1, t2 - t1 - 1));
                }) &&
      text.find('.') != std::string::npos)
    return LabelFormat::kAudacity;
  if (everyLine(text, [](std::string_view l) {
        auto f = label_parse::fields(l);
        return (f.size() >= 3 && isNumber(f[0]) && isNumber(f[1])) || (!f.empty() && f[0] == "///");
      }))
    return LabelFormat::kHtkLab;
  // The content did not tell (an empty file, say): the extension may.
  if (endsWith(source, ".textgrid")) return LabelFormat::kTextGrid;
  if (endsWith(source, ".lab")) return LabelFormat::kHtkLab;
  if (endsWith(source, ".segs")) return LabelFormat::kFestivalSegs;
  if (endsWith(source, ".marks")) return LabelFormat::kPollyMarks;
  throw Error("speechalign could not tell the format of this label file; set labels-format to one of " +
                  labelFormatNames(),
              source);
}

LabelTrack parseLabels(const std::string& bytes, const std::string& source, LabelFormat format) {
  const std::string text = asUtf8(bytes, source);
  if (format == LabelFormat::kAuto) format = detectLabelFormat(text, source);
  LabelTrack t;
  switch (format) {
    case LabelFormat::kTextGrid:
      t = label_parse::parseTextGrid(text, source);
      break;
    case LabelFormat::kHtkLab:
      t = label_parse::parseHtkLab(text, source);
      break;
    case LabelFormat::kAudacity:
      t = label_parse::parseAudacityLabels(text, source);
      break;
    case LabelFormat::kFestivalSegs:
      t = label_parse::parseFestivalSegs(text, source);
      break;
    case LabelFormat::kPollyMarks:
      t = label_parse::parsePollyMarks(text, source);
      break;
    case LabelFormat::kAzureVisemes:
      t = label_parse::parseAzureVisemes(text, source);
      break;
    case LabelFormat::kRhubarbTsv:
      t = label_parse::parseRhubarbTsv(text, source);
      break;
    case LabelFormat::kRhubarbJson:
      t = label_parse::parseRhubarbJson(text, source);
      break;
    case LabelFormat::kAuto:
      break;
  }
  if (t.phones.empty())
    throw Error("the label file has no phone or viseme labels (is it empty, or the wrong format?)", source);
  return t;
}

LabelTrack readLabelFile(const std::string& path, LabelFormat format) {
  GStatBuf st;
  if (g_stat(path.c_str(), &st) != 0)
    throw Error(
        "the label file cannot be opened (" + std::string(g_strerror(errno)) + "); check labels-location",
        path);
  if (!S_ISREG(st.st_mode)) throw Error("the label file is not a regular file; check labels-location", path);
  if (static_cast<int64_t>(st.st_size) > kMaxLabelFileBytes)
    throw Error("the label file is " + std::to_string(static_cast<int64_t>(st.st_size)) +
                    " bytes; label files over " + std::to_string(kMaxLabelFileBytes >> 20) +
                    " MiB are refused (is this the audio rather than its labels?)",
                path);
  std::unique_ptr<FILE, int (*)(FILE*)> f(std::fopen(path.c_str(), "rb"), &std::fclose);
  if (!f) throw Error("the label file cannot be opened (" + std::string(g_strerror(errno)) + ")", path);
  std::string bytes;
  char buf[65536];
  size_t n;
  while ((n = std::fread(buf, 1, sizeof buf, f.get())) > 0) {
    bytes.append(buf, n);
    if (static_cast<int64_t>(bytes.size()) > kMaxLabelFileBytes)  // grew while we read it
      throw Error("the label file grew past " + std::to_string(kMaxLabelFileBytes >> 20) + " MiB while read",
                  path);
  }
  if (std::ferror(f.get())) throw Error("the label file could not be read", path);
  return parseLabels(bytes, path, format);
}

}  // namespace miketalk
