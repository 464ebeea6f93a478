// SPDX-License-Identifier: LGPL-2.1-or-later
// Exact conversion between decimal seconds as label files write them
// ("0.287125", "2.5e-05" as Praat may write) and integer nanoseconds, so a time read
// and written again is byte-identical and no float rounding moves a boundary.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <string_view>

namespace miketalk {

// The latest time a label file may give: 31 years, far past any recording,
// and far enough below 2^63 ns that no reader's scaling to ns overflows.
constexpr int64_t kMaxLabelSeconds = 1000000000;

// "12", "0.5", ".25", "3.000000000", "1e-05": non-negative decimal seconds,
// rounded to the nearest ns (halves up). nullopt for anything else (a sign,
// empty, trailing characters, more than 10^9 s).
std::optional<int64_t> parseDecimalSeconds(std::string_view text);

// A non-negative decimal integer (HTK's 100 ns units, Azure's ticks, Polly's
// milliseconds); nullopt for anything else or past 2^62.
std::optional<int64_t> parseDecimalInteger(std::string_view text);

// ns as seconds with `decimals` (0..9) decimals, rounded half up: 287125000
// with 6 gives "0.287125".
std::string formatSeconds(int64_t ns, int decimals);

}  // namespace miketalk
