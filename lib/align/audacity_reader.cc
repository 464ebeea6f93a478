// SPDX-License-Identifier: LGPL-2.1-or-later
// Audacity label tracks (File > Export > Labels): "start<TAB>end<TAB>label"
// per line in seconds; a line starting with '\' holds the spectral selection
// of the label above it and is skipped. Labels are phones (radio, ARPAbet or
// IPA; docs/speechalign.md); a point label (start == end) shows nothing.
#include "align/decimal_time.h"
#include "align/label_formats.h"
#include "align/label_parse.h"
#include "align/label_phones.h"
#include "common/error.h"

namespace miketalk {
namespace label_parse {

LabelTrack parseAudacityLabels(const std::string& text, const std::string& source) {
  std::vector<RawLabel> raw;
  for (const Line& line : splitLines(text)) {
    if (line.text.empty() || line.text[0] == '\\') continue;
    std::string_view rest = line.text;
    std::string_view parts[2];
    for (auto& part : parts) {
      size_t tab = rest.find('\t');
      if (tab == std::string_view::npos)
        throw Error(
            "an Audacity label line is 'start<TAB>end<TAB>label'; this one is not (a truncated file?)",
            at(source, line.number));
      part = rest.substr(0, tab);
      rest = rest.substr(tab + 1);
    }
    auto start = parseDecimalSeconds(parts[0]);
    auto end = parseDecimalSeconds(parts[1]);
    if (!start || !end)
      throw Error("'" + std::string(!start ? parts[0] : parts[1]) + "' is not a time in seconds",
                  at(source, line.number));
    raw.push_back({std::string(rest), *start, *end, line.number});
  }
  LabelTrack track;
  track.source = source;
  track.format = labelFormatName(LabelFormat::kAudacity);
  track.phones = finishPhones(raw, source, radioPhoneForLabel, "phone");
  return track;
}

}  // namespace label_parse
}  // namespace miketalk
