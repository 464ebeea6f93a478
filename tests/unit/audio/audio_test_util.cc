// SPDX-License-Identifier: LGPL-2.1-or-later
#include "audio_test_util.h"

#include <cmath>
#include <cstdio>
#include <cstring>

namespace audio_test {

std::vector<int16_t> harmonicVowel(int rate, double f0, double seconds, double peak) {
  const size_t n = static_cast<size_t>(rate * seconds);
  const double formants[3][2] = {{700, 130}, {1200, 70}, {2600, 160}};  // centre, bandwidth
  std::vector<double> amp;
  for (double f = f0; f < rate / 2.0 - 100; f += f0) {
    double gain = 0.0;
    for (const auto& fm : formants) gain += 1.0 / (1.0 + std::pow((f - fm[0]) / fm[1], 2));
    amp.push_back(gain / std::sqrt(f / f0));
  }
  std::vector<double> v(n);
  double top = 0.0;
  for (size_t i = 0; i < n; ++i) {
    const double t = static_cast<double>(i) / rate;
    double s = 0.0;
    for (size_t h = 0; h < amp.size(); ++h) s += amp[h] * std::sin(2 * M_PI * f0 * (h + 1) * t + 0.3 * h * h);
    s *= 0.75 + 0.25 * std::sin(2 * M_PI * 3.0 * t);
    v[i] = s;
    top = std::max(top, std::abs(s));
  }
  std::vector<int16_t> x(n);
  for (size_t i = 0; i < n; ++i) x[i] = static_cast<int16_t>(std::lround(v[i] / top * peak));
  return x;
}

int largestStep(const std::vector<int16_t>& x, size_t begin, size_t end) {
  int step = 0;
  for (size_t i = begin; i + 1 < end && i + 1 < x.size(); ++i) {
    step = std::max(step, std::abs(static_cast<int>(x[i + 1]) - static_cast<int>(x[i])));
  }
  return step;
}

double estimatePitch(const std::vector<int16_t>& x, size_t begin, size_t end, int rate) {
  const int min_lag = rate / 400, max_lag = rate / 60;
  if (end <= begin || end - begin < static_cast<size_t>(2 * max_lag)) return 0.0;
  const size_t length = end - begin - static_cast<size_t>(max_lag) - 1;
  // r[lag] for lag in [min_lag - 1, max_lag + 1], neighbours included for the parabola.
  std::vector<double> r(static_cast<size_t>(max_lag) + 2, 0.0);
  for (int lag = min_lag - 1; lag <= max_lag + 1; ++lag) {
    double cross = 0.0, e0 = 0.0, e1 = 0.0;
    for (size_t i = 0; i < length; ++i) {
      const double a = x[begin + i], b = x[begin + i + static_cast<size_t>(lag)];
      cross += a * b;
      e0 += a * a;
      e1 += b * b;
    }
    r[static_cast<size_t>(lag)] = e0 > 0 && e1 > 0 ? cross / std::sqrt(e0 * e1) : 0.0;
  }
  double best = 0.0;
  for (int lag = min_lag; lag <= max_lag; ++lag) best = std::max(best, r[static_cast<size_t>(lag)]);
  if (best < 0.5) return 0.0;
  for (int lag = min_lag; lag <= max_lag; ++lag) {
    const double c = r[static_cast<size_t>(lag)];
    if (c >= 0.95 * best && c >= r[static_cast<size_t>(lag - 1)] && c >= r[static_cast<size_t>(lag + 1)]) {
      const double l = r[static_cast<size_t>(lag - 1)], h = r[static_cast<size_t>(lag + 1)];
      const double denom = l - 2 * c + h;
      const double shift = denom != 0.0 ? 0.5 * (l - h) / denom : 0.0;
      return rate / (lag + shift);
    }
  }
  return 0.0;
}

std::vector<int16_t> readWav16(const std::string& path, int* rate) {
  std::vector<int16_t> samples;
  FILE* f = std::fopen(path.c_str(), "rb");
  if (f == nullptr) return samples;
  std::vector<unsigned char> bytes;
  unsigned char buffer[65536];
  size_t got;
  while ((got = std::fread(buffer, 1, sizeof buffer, f)) > 0) bytes.insert(bytes.end(), buffer, buffer + got);
  std::fclose(f);
  auto u32 = [&](size_t at) {
    return static_cast<uint32_t>(bytes[at]) | static_cast<uint32_t>(bytes[at + 1]) << 8 |
           static_cast<uint32_t>(bytes[at + 2]) << 16 | static_cast<uint32_t>(bytes[at + 3]) << 24;
  };
  auto u16 = [&](size_t at) { return static_cast<uint16_t>(bytes[at] | bytes[at + 1] << 8); };
  if (bytes.size() < 12 || std::memcmp(bytes.data(), "RIFF", 4) != 0 ||
      std::memcmp(&bytes[8], "WAVE", 4) != 0) {
    return samples;
  }
  bool format_ok = false;
  for (size_t at = 12; at + 8 <= bytes.size();) {
    const uint32_t size = u32(at + 4);
    const size_t body = at + 8;
    if (body + size > bytes.size()) break;
    if (std::memcmp(&bytes[at], "fmt ", 4) == 0 && size >= 16) {
      format_ok = u16(body) == 1 && u16(body + 2) == 1 && u16(body + 14) == 16;
      *rate = static_cast<int>(u32(body + 4));
    } else if (std::memcmp(&bytes[at], "data", 4) == 0 && format_ok) {
      for (size_t i = 0; i + 1 < size; i += 2) samples.push_back(static_cast<int16_t>(u16(body + i)));
      return samples;
    }
    at = body + size + (size & 1);
  }
  return samples;
}

}  // namespace audio_test
