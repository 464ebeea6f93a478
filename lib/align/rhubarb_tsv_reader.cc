// SPDX-License-Identifier: LGPL-2.1-or-later
// Rhubarb Lip Sync's TSV output: "time<TAB>shape" per line, each mouth shape
// (A-H, X) held until the next line's time; the last line (Rhubarb writes X)
// lasts to the audio's end.
#include "align/decimal_time.h"
#include "align/label_formats.h"
#include "align/label_parse.h"
#include "align/label_phones.h"
#include "common/error.h"

namespace miketalk {
namespace label_parse {

LabelTrack parseRhubarbTsv(const std::string& text, const std::string& source) {
  std::vector<RawLabel> raw;
  for (const Line& line : splitLines(text)) {
    std::vector<std::string_view> f = fields(line.text);
    if (f.empty()) continue;
    if (f.size() != 2)
      throw Error("a Rhubarb TSV line is 'time<TAB>shape'; this one has " + std::to_string(f.size()) +
                      " field(s) (a truncated file?)",
                  at(source, line.number));
    auto t = parseDecimalSeconds(f[0]);
    if (!t) throw Error("'" + std::string(f[0]) + "' is not a time in seconds", at(source, line.number));
    raw.push_back({std::string(f[1]), *t, kUntilNext, line.number});
  }
  LabelTrack track;
  track.source = source;
  track.format = labelFormatName(LabelFormat::kRhubarbTsv);
  track.phones = finishPhones(raw, source, radioPhoneForRhubarbShape, "Rhubarb mouth shape (A-H, X)");
  return track;
}

}  // namespace label_parse
}  // namespace miketalk
