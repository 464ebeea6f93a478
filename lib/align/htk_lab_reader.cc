// SPDX-License-Identifier: LGPL-2.1-or-later
// HTK / HTS label files: "start end label [score ...]" per line, times in
// HTK's 100 ns units (integers; a file with decimal points is read as seconds,
// as WaveSurfer and some aligners write it). An HTS full-context label
// ("x^pau-hh+ax=l@...") gives its centre phone, between '-' and '+'.
#include <limits>

#include "align/decimal_time.h"
#include "align/label_formats.h"
#include "align/label_parse.h"
#include "align/label_phones.h"
#include "common/error.h"

namespace miketalk {
namespace label_parse {

namespace {

std::string centrePhone(const std::string& label) {
  size_t minus = label.find('-');
  size_t plus = label.find('+', minus == std::string::npos ? 0 : minus);
  if (minus == std::string::npos || plus == std::string::npos) return label;
  return label.substr(minus + 1, plus - minus - 1);
}

}  // namespace

LabelTrack parseHtkLab(const std::string& text, const std::string& source) {
  std::vector<RawLabel> raw;
  const bool seconds = text.find('.') != std::string::npos &&
                       text.find_first_of("^+=") == std::string::npos;  // full-context labels hold '.' too
  for (const Line& line : splitLines(text)) {
    std::vector<std::string_view> f = fields(line.text);
    if (f.empty()) continue;
    if (f[0] == "///") break;  // HTK: alternative transcriptions follow; the first is the one
    if (f.size() < 3)
      throw Error("an HTK label line is 'start end label'; this one has " + std::to_string(f.size()) +
                      " field(s) (a truncated file?)",
                  at(source, line.number));
    auto parse = [&](std::string_view s) -> int64_t {
      if (seconds) {
        auto v = parseDecimalSeconds(s);
        if (v) return *v;
      } else {
        auto v = parseDecimalInteger(s);
        if (v && *v > std::numeric_limits<int64_t>::max() / 100)
          throw Error("'" + std::string(s) + "' is too large a time (in 100 ns units)",
                      at(source, line.number));
        if (v) return *v * 100;  // 100 ns units
      }
      throw Error("'" + std::string(s) + "' is not a time (" +
                      (seconds ? "seconds" : "an integer count of 100 ns units") + ")",
                  at(source, line.number));
    };
    RawLabel l;
    l.start_ns = parse(f[0]);
    l.end_ns = parse(f[1]);
    l.label = centrePhone(std::string(f[2]));
    l.line = line.number;
    raw.push_back(std::move(l));
  }
  LabelTrack track;
  track.source = source;
  track.format = labelFormatName(LabelFormat::kHtkLab);
  track.phones = finishPhones(raw, source, radioPhoneForLabel, "phone");
  return track;
}

}  // namespace label_parse
}  // namespace miketalk
