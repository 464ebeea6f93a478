// SPDX-License-Identifier: LGPL-2.1-or-later
// Festival's .segs (ESPS xlabel, as `utt.save.segs` writes it): a header
// ending with a line "#", then "end colour label" per line; each segment
// starts where the one before ends, the first at 0.
#include "align/decimal_time.h"
#include "align/label_formats.h"
#include "align/label_parse.h"
#include "align/label_phones.h"
#include "common/error.h"

namespace miketalk {
namespace label_parse {

LabelTrack parseFestivalSegs(const std::string& text, const std::string& source) {
  std::vector<Line> lines = splitLines(text);
  size_t i = 0;
  while (i < lines.size() && fields(lines[i].text) != std::vector<std::string_view>{"#"}) ++i;
  if (i == lines.size())
    throw Error("no line '#' ends the xlabel header; this is not a Festival .segs file, or it is truncated",
                source);
  std::vector<RawLabel> raw;
  int64_t previous_end = 0;
  for (++i; i < lines.size(); ++i) {
    std::vector<std::string_view> f = fields(lines[i].text);
    if (f.empty()) continue;
    if (f.size() < 2)
      throw Error("a .segs line is 'end colour label'; this one has 1 field (a truncated file?)",
                  at(source, lines[i].number));
    auto end = parseDecimalSeconds(f[0]);
    if (!end)
      throw Error("'" + std::string(f[0]) + "' is not a time in seconds", at(source, lines[i].number));
    std::string label;
    for (size_t k = 2; k < f.size(); ++k) label += (k > 2 ? " " : "") + std::string(f[k]);
    raw.push_back({label, previous_end, *end, lines[i].number});
    previous_end = *end;
  }
  LabelTrack track;
  track.source = source;
  track.format = labelFormatName(LabelFormat::kFestivalSegs);
  track.phones = finishPhones(raw, source, radioPhoneForLabel, "phone");
  return track;
}

}  // namespace label_parse
}  // namespace miketalk
