// SPDX-License-Identifier: LGPL-2.1-or-later
#include "wav_file.h"

#include <glib.h>

#include <cstring>

#include "common/error.h"

namespace miketalk {
namespace {

uint32_t u32(const std::string& b, size_t at) {
  return static_cast<uint32_t>(static_cast<unsigned char>(b[at])) |
         static_cast<uint32_t>(static_cast<unsigned char>(b[at + 1])) << 8 |
         static_cast<uint32_t>(static_cast<unsigned char>(b[at + 2])) << 16 |
         static_cast<uint32_t>(static_cast<unsigned char>(b[at + 3])) << 24;
}
uint16_t u16(const std::string& b, size_t at) {
  return static_cast<uint16_t>(static_cast<unsigned char>(b[at]) | static_cast<unsigned char>(b[at + 1])
                                                                       << 8);
}
void put32(std::string& b, uint32_t v) {
  for (int i = 0; i < 4; ++i) b.push_back(static_cast<char>((v >> (8 * i)) & 0xff));
}
void put16(std::string& b, uint16_t v) {
  b.push_back(static_cast<char>(v & 0xff));
  b.push_back(static_cast<char>(v >> 8));
}

}  // namespace

std::vector<int16_t> readWav16(const std::string& path, int* sample_rate) {
  gchar* contents = nullptr;
  gsize length = 0;
  if (!g_file_get_contents(path.c_str(), &contents, &length, nullptr))
    throw Error("cannot read the wave file", path);
  const std::string b(contents, length);
  g_free(contents);
  if (b.size() < 12 || b.compare(0, 4, "RIFF") != 0 || b.compare(8, 4, "WAVE") != 0) {
    throw Error("not a RIFF WAVE file", path);
  }
  bool format_ok = false;
  for (size_t at = 12; at + 8 <= b.size();) {
    const uint32_t size = u32(b, at + 4);
    const size_t body = at + 8;
    if (body + size > b.size()) break;
    if (b.compare(at, 4, "fmt ") == 0 && size >= 16) {
      format_ok = u16(b, body) == 1 && u16(b, body + 2) == 1 && u16(b, body + 14) == 16;
      *sample_rate = static_cast<int>(u32(b, body + 4));
    } else if (b.compare(at, 4, "data") == 0) {
      if (!format_ok) throw Error("only 16-bit mono PCM wave files are supported", path);
      std::vector<int16_t> samples(size / 2);
      for (size_t i = 0; i < samples.size(); ++i) samples[i] = static_cast<int16_t>(u16(b, body + 2 * i));
      return samples;
    }
    at = body + size + (size & 1);
  }
  throw Error("the wave file has no data chunk", path);
}

void writeWav16(const std::string& path, const std::vector<int16_t>& samples, int sample_rate) {
  std::string b = "RIFF";
  const uint32_t data = static_cast<uint32_t>(samples.size() * 2);
  put32(b, 36 + data);
  b += "WAVEfmt ";
  put32(b, 16);
  put16(b, 1);
  put16(b, 1);
  put32(b, static_cast<uint32_t>(sample_rate));
  put32(b, static_cast<uint32_t>(sample_rate) * 2);
  put16(b, 2);
  put16(b, 16);
  b += "data";
  put32(b, data);
  for (int16_t s : samples) put16(b, static_cast<uint16_t>(s));
  if (!g_file_set_contents(path.c_str(), b.data(), static_cast<gssize>(b.size()), nullptr)) {
    throw Error("cannot write the wave file", path);
  }
}

}  // namespace miketalk
