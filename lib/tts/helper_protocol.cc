// SPDX-License-Identifier: LGPL-2.1-or-later
#include "tts/helper_protocol.h"

#include <unistd.h>

#include <cerrno>
#include <cstring>

#include "common/error.h"

namespace miketalk {

namespace {

void putLe(std::string& out, uint64_t v, int bytes) {
  for (int i = 0; i < bytes; ++i) out.push_back(static_cast<char>((v >> (8 * i)) & 0xff));
}

uint64_t getLe(const char* p, int bytes) {
  uint64_t v = 0;
  for (int i = 0; i < bytes; ++i) v |= static_cast<uint64_t>(static_cast<unsigned char>(p[i])) << (8 * i);
  return v;
}

bool writeAll(int fd, const char* data, size_t n) {
  while (n > 0) {
    ssize_t w = ::write(fd, data, n);
    if (w < 0 && errno == EINTR) continue;
    if (w <= 0) return false;
    data += w;
    n -= static_cast<size_t>(w);
  }
  return true;
}

bool readAll(int fd, char* data, size_t n) {
  while (n > 0) {
    ssize_t r = ::read(fd, data, n);
    if (r < 0 && errno == EINTR) continue;
    if (r <= 0) return false;
    data += r;
    n -= static_cast<size_t>(r);
  }
  return true;
}

}  // namespace

void FrameWriter::u32(uint32_t v) { putLe(bytes_, v, 4); }
void FrameWriter::u64(uint64_t v) { putLe(bytes_, v, 8); }
void FrameWriter::f64(double v) {
  uint64_t bits;
  std::memcpy(&bits, &v, sizeof bits);
  u64(bits);
}
void FrameWriter::str(const std::string& s) {
  u32(static_cast<uint32_t>(s.size()));
  bytes_ += s;
}
void FrameWriter::strings(const std::vector<std::string>& list) {
  u32(static_cast<uint32_t>(list.size()));
  for (const std::string& s : list) str(s);
}
void FrameWriter::timeline(const UtteranceTimeline& t) {
  u64(t.id);
  str(t.voice);
  str(t.phone_set);
  u32(static_cast<uint32_t>(t.sample_rate));
  i64(t.samples);
  u32(static_cast<uint32_t>(t.phones.size()));
  for (const TimedPhone& p : t.phones) {
    str(p.name);
    i64(p.start_ns);
    i64(p.end_ns);
  }
  u32(static_cast<uint32_t>(t.words.size()));
  for (const TimedWord& w : t.words) {
    str(w.text);
    i64(w.start_ns);
    i64(w.end_ns);
  }
  u32(static_cast<uint32_t>(t.accents.size()));
  for (const TimedAccent& a : t.accents) {
    str(a.label);
    u32(static_cast<uint32_t>(a.word));
    i64(a.start_ns);
    i64(a.end_ns);
  }
}
void FrameWriter::samples(const std::vector<int16_t>& s) {
  u32(static_cast<uint32_t>(s.size()));
  for (int16_t v : s) putLe(bytes_, static_cast<uint16_t>(v), 2);
}

const char* FrameReader::take(size_t n) {
  if (n > data_.size() - pos_)
    throw Error("A malformed message came from the Festival helper process.", "helper protocol");
  const char* p = data_.data() + pos_;
  pos_ += n;
  return p;
}
uint32_t FrameReader::u32() { return static_cast<uint32_t>(getLe(take(4), 4)); }
uint64_t FrameReader::u64() { return getLe(take(8), 8); }
double FrameReader::f64() {
  uint64_t bits = u64();
  double v;
  std::memcpy(&v, &bits, sizeof v);
  return v;
}
std::string FrameReader::str() {
  uint32_t n = u32();
  const char* p = take(n);
  return std::string(p, n);
}
std::vector<std::string> FrameReader::strings() {
  uint32_t n = u32();
  std::vector<std::string> out;
  // Each string takes at least its 4-byte length: no count can ask for more
  // entries than the payload could hold.
  if (n > (data_.size() - pos_) / 4) take(data_.size() + 1);
  out.reserve(n);
  for (uint32_t i = 0; i < n; ++i) out.push_back(str());
  return out;
}
UtteranceTimeline FrameReader::timeline() {
  UtteranceTimeline t;
  t.id = u64();
  t.voice = str();
  t.phone_set = str();
  t.sample_rate = static_cast<int>(u32());
  t.samples = i64();
  uint32_t phones = u32();
  if (phones > (data_.size() - pos_) / 20) take(data_.size() + 1);
  for (uint32_t i = 0; i < phones; ++i) {
    TimedPhone p;
    p.name = str();
    p.start_ns = i64();
    p.end_ns = i64();
    t.phones.push_back(std::move(p));
  }
  uint32_t words = u32();
  if (words > (data_.size() - pos_) / 20) take(data_.size() + 1);
  for (uint32_t i = 0; i < words; ++i) {
    TimedWord w;
    w.text = str();
    w.start_ns = i64();
    w.end_ns = i64();
    t.words.push_back(std::move(w));
  }
  uint32_t accents = u32();
  if (accents > (data_.size() - pos_) / 24) take(data_.size() + 1);
  for (uint32_t i = 0; i < accents; ++i) {
    TimedAccent a;
    a.label = str();
    a.word = static_cast<int>(u32());
    a.start_ns = i64();
    a.end_ns = i64();
    t.accents.push_back(std::move(a));
  }
  return t;
}
std::vector<int16_t> FrameReader::samples() {
  uint32_t n = u32();
  const char* p = take(static_cast<size_t>(n) * 2);
  std::vector<int16_t> out(n);
  for (uint32_t i = 0; i < n; ++i) out[i] = static_cast<int16_t>(getLe(p + 2 * i, 2));
  return out;
}

bool writeFrame(int fd, HelperMessage type, const std::string& payload) {
  std::string header;
  putLe(header, static_cast<uint32_t>(type), 4);
  putLe(header, static_cast<uint32_t>(payload.size()), 4);
  return writeAll(fd, header.data(), header.size()) && writeAll(fd, payload.data(), payload.size());
}

bool readFrame(int fd, Frame* out) {
  char header[8];
  if (!readAll(fd, header, sizeof header)) return false;
  const uint64_t size = getLe(header + 4, 4);
  if (size > kMaxFrameBytes) return false;
  out->type = static_cast<HelperMessage>(getLe(header, 4));
  out->payload.resize(size);
  return size == 0 || readAll(fd, &out->payload[0], size);
}

}  // namespace miketalk
