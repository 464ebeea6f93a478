// SPDX-License-Identifier: LGPL-2.1-or-later
#include "align/decimal_time.h"

#include <cstdio>
#include <string>

namespace miketalk {

namespace {
constexpr int64_t kMaxSeconds = kMaxLabelSeconds;
}

std::optional<int64_t> parseDecimalSeconds(std::string_view text) {
  // Digits without the point, then value = digits * 10^(exp10) seconds.
  std::string digits;
  int exp10 = 0;
  size_t i = 0;
  bool any = false, point = false;
  for (; i < text.size(); ++i) {
    char c = text[i];
    if (c >= '0' && c <= '9') {
      any = true;
      if (point) --exp10;
      if (digits.empty() && c == '0') continue;  // leading zeros
      digits.push_back(c);
    } else if (c == '.' && !point) {
      point = true;
    } else {
      break;
    }
  }
  if (!any) return std::nullopt;
  if (i < text.size() && (text[i] == 'e' || text[i] == 'E')) {
    ++i;
    bool negative = false;
    if (i < text.size() && (text[i] == '+' || text[i] == '-')) negative = text[i++] == '-';
    int e = 0;
    bool edigits = false;
    for (; i < text.size() && text[i] >= '0' && text[i] <= '9'; ++i) {
      e = e * 10 + (text[i] - '0');
      edigits = true;
      if (e > 1000) return std::nullopt;
    }
    if (!edigits) return std::nullopt;
    exp10 += negative ? -e : e;
  }
  if (i != text.size()) return std::nullopt;
  exp10 += 9;  // to ns
  // Keep 18 significant digits at most (the rest is far below a ns for any
  // time a recording has), so the products below fit in 64 bits.
  while (digits.size() > 18) {
    digits.pop_back();
    ++exp10;
  }
  __int128 value = 0;
  for (char c : digits) value = value * 10 + (c - '0');
  if (value == 0) return 0;
  for (; exp10 > 0; --exp10) {
    value *= 10;
    if (value > static_cast<__int128>(kMaxSeconds) * 1000000000) return std::nullopt;
  }
  if (exp10 < 0) {
    if (exp10 < -30) return 0;
    __int128 den = 1;
    for (int k = 0; k < -exp10; ++k) den *= 10;
    value = (value + den / 2) / den;
  }
  if (value > static_cast<__int128>(kMaxSeconds) * 1000000000) return std::nullopt;
  return static_cast<int64_t>(value);
}

std::optional<int64_t> parseDecimalInteger(std::string_view text) {
  if (text.empty()) return std::nullopt;
  int64_t v = 0;
  for (char c : text) {
    if (c < '0' || c > '9') return std::nullopt;
    // Checked before the product, which could overflow (found by fuzz_label_files).
    if (v > ((int64_t{1} << 62) - (c - '0')) / 10) return std::nullopt;
    v = v * 10 + (c - '0');
  }
  return v;
}

std::string formatSeconds(int64_t ns, int decimals) {
  if (decimals < 0) decimals = 0;
  if (decimals > 9) decimals = 9;
  int64_t unit = 1;
  for (int i = 0; i < 9 - decimals; ++i) unit *= 10;
  int64_t q = (ns + unit / 2) / unit;  // in units of 10^-decimals s
  int64_t den = 1;
  for (int i = 0; i < decimals; ++i) den *= 10;
  char buf[64];
  if (decimals == 0)
    std::snprintf(buf, sizeof buf, "%lld", static_cast<long long>(q));
  else
    std::snprintf(buf, sizeof buf, "%lld.%0*lld", static_cast<long long>(q / den), decimals,
                  static_cast<long long>(q % den));
  return buf;
}

}  // namespace miketalk
