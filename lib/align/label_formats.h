// SPDX-License-Identifier: LGPL-2.1-or-later
// Label-file readers: Praat TextGrid (phone tier), HTK/HTS .lab, Audacity
// label tracks, Festival .segs, Amazon Polly speech marks, Azure Speech
// viseme events as JSON, Rhubarb Lip Sync TSV and JSON. docs/speechalign.md
// gives each format's fields and its phone or viseme table.
#pragma once

#include <cstdint>
#include <optional>
#include <string>

#include "align/label_track.h"

namespace miketalk {

enum class LabelFormat {
  kAuto,  // detect from the content (then the file name)
  kTextGrid,
  kHtkLab,
  kAudacity,
  kFestivalSegs,
  kPollyMarks,
  kAzureVisemes,
  kRhubarbTsv,
  kRhubarbJson,
};

// "textgrid", "htk", "audacity", "festival-segs", "polly", "azure",
// "rhubarb-tsv", "rhubarb-json" ("auto" for kAuto).
const char* labelFormatName(LabelFormat format);
std::optional<LabelFormat> labelFormatFromName(const std::string& name);
// All names, comma-separated, for messages and property blurbs.
std::string labelFormatNames();

// Label files larger than this are refused before a byte is read: the biggest
// real one (an hour of phones) is a few MB.
constexpr int64_t kMaxLabelFileBytes = int64_t{64} << 20;

// The format of `text` by its content, else by the extension of `source`.
// Throws miketalk::Error (where = source) when neither tells.
LabelFormat detectLabelFormat(const std::string& text, const std::string& source);

// Parses `text` (named `source` in messages). Throws miketalk::Error whose
// where() names the source and line: unsorted or overlapping labels, a
// phone or viseme not in the format's table, a truncated file, bad UTF-8.
LabelTrack parseLabels(const std::string& text, const std::string& source, LabelFormat format);

// Reads `path` (refusing files over kMaxLabelFileBytes) and parses it.
LabelTrack readLabelFile(const std::string& path, LabelFormat format);

}  // namespace miketalk
