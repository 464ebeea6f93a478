// SPDX-License-Identifier: LGPL-2.1-or-later
#include "timeline/timeline_text.h"

#include <cctype>
#include <limits>
#include <sstream>
#include <vector>

#include "common/error.h"
#include "timeline/integer_time.h"

namespace miketalk {
namespace {

std::vector<std::string> words(const std::string& line) {
  std::vector<std::string> out;
  std::istringstream in(line);
  std::string w;
  while (in >> w) out.push_back(w);
  return out;
}

// A non-negative decimal integer that fits int64, or -1.
int64_t parseCount(const std::string& s) {
  if (s.empty() || s.size() > 18) return -1;
  int64_t v = 0;
  for (char c : s) {
    if (!std::isdigit(static_cast<unsigned char>(c))) return -1;
    v = v * 10 + (c - '0');
  }
  return v;
}

// "0.2871" seconds -> 287100000 ns exactly; -1 when not a plain decimal with
// at most 9 fraction digits.
int64_t parseSecondsToNs(const std::string& s) {
  const size_t dot = s.find('.');
  const std::string whole = s.substr(0, dot);
  const std::string fraction = dot == std::string::npos ? "" : s.substr(dot + 1);
  if (fraction.size() > 9 || (whole.empty() && fraction.empty())) return -1;
  const int64_t w = whole.empty() ? 0 : parseCount(whole);
  if (w < 0 || w > 9000000000) return -1;
  int64_t f = 0;
  if (!fraction.empty()) {
    f = parseCount(fraction);
    if (f < 0) return -1;
    for (size_t i = fraction.size(); i < 9; ++i) f *= 10;
  }
  return w * 1000000000 + f;
}

std::string at(const std::string& source, int line) { return source + ":" + std::to_string(line); }

}  // namespace

UtteranceTimeline parseTimelineText(const std::string& text, const std::string& source) {
  UtteranceTimeline u;
  bool have_rate = false, have_samples = false;
  std::istringstream in(text);
  std::string line;
  int number = 0;
  while (std::getline(in, line)) {
    ++number;
    const size_t hash = line.find('#');
    if (hash != std::string::npos) line.resize(hash);
    const std::vector<std::string> w = words(line);
    if (w.empty()) continue;
    if (w[0] == "rate" || w[0] == "samples") {
      const int64_t v = w.size() == 2 ? parseCount(w[1]) : -1;
      if (v <= 0 || (w[0] == "rate" && v > std::numeric_limits<int>::max())) {
        throw Error("expected '" + w[0] + " <positive integer>'", at(source, number));
      }
      if (w[0] == "rate") {
        u.sample_rate = static_cast<int>(v);
        have_rate = true;
      } else {
        u.samples = v;
        have_samples = true;
      }
    } else if (w[0] == "phone-set") {
      if (w.size() != 2) throw Error("expected 'phone-set <name>'", at(source, number));
      u.phone_set = w[1];
    } else {
      if (w.size() != 3) {
        throw Error(
            "expected '<phone> <start_ns> <end_ns>', 'rate <Hz>', 'samples <count>' or 'phone-set <name>'",
            at(source, number));
      }
      const int64_t start = parseCount(w[1]), end = parseCount(w[2]);
      if (start < 0 || end < 0) {
        const bool label_like = parseSecondsToNs(w[0]) >= 0;
        throw Error("phone '" + w[0] + "' needs start and end as whole nanoseconds" +
                        (label_like ? " (is this a Festival label file? read it as labels)" : ""),
                    at(source, number));
      }
      u.phones.push_back({w[0], start, end});
    }
  }
  if (!have_rate) throw Error("no 'rate <Hz>' line; add the audio's sample rate", source);
  if (!have_samples) throw Error("no 'samples <count>' line; add the audio's length in samples", source);
  return u;
}

UtteranceTimeline parseFestivalLabels(const std::string& text, const std::string& source, int sample_rate,
                                      int64_t samples) {
  if (sample_rate <= 0)
    throw Error("a label file needs the audio's sample rate (got " + std::to_string(sample_rate) + ")",
                source);
  UtteranceTimeline u;
  u.sample_rate = sample_rate;
  std::istringstream in(text);
  std::string line;
  int number = 0;
  bool body = false;
  int64_t previous = 0;
  while (std::getline(in, line)) {
    ++number;
    const std::vector<std::string> w = words(line);
    if (!body) {
      body = w.size() == 1 && w[0] == "#";
      continue;
    }
    if (w.empty()) continue;
    if (w.size() != 3) throw Error("expected '<end seconds> <colour> <phone>'", at(source, number));
    const int64_t end = parseSecondsToNs(w[0]);
    if (end < 0) throw Error("'" + w[0] + "' is not a time in seconds", at(source, number));
    u.phones.push_back({w[2], previous, end});
    previous = end;
  }
  if (!body) throw Error("no '#' line: not a Festival label file", source);
  if (u.phones.empty()) throw Error("the label file lists no phones", source);
  const int64_t end_sample = nsToNearestSample(previous, sample_rate);
  if (samples < 0) {
    u.samples = end_sample;
  } else if (samples < end_sample) {
    throw Error("the labels run to sample " + std::to_string(end_sample) + " but the audio has " +
                    std::to_string(samples) + " samples",
                source);
  } else {
    u.samples = samples;
    u.phones.back().end_ns = u.duration_ns();
  }
  return u;
}

std::string formatTimelineText(const UtteranceTimeline& u) {
  std::ostringstream out;
  out << "rate " << u.sample_rate << "\nsamples " << u.samples << "\n";
  if (!u.phone_set.empty()) out << "phone-set " << u.phone_set << "\n";
  for (const TimedPhone& p : u.phones) out << p.name << " " << p.start_ns << " " << p.end_ns << "\n";
  return out.str();
}

}  // namespace miketalk
