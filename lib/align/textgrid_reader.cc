// SPDX-License-Identifier: LGPL-2.1-or-later
// Praat TextGrid, long ("ooTextFile") and short text formats. Both hold the
// same values in the same order, the long one with "key =" names between
// them, so the reader does what Praat's own text reader does: it takes the
// numbers, strings and <flags> in order and skips the names. The phone tier is
// the interval tier named like "phones" (else the first whose labels are all
// phones); a tier named like "words" gives the words.
#include <algorithm>

#include "align/decimal_time.h"
#include "align/label_formats.h"
#include "align/label_parse.h"
#include "align/label_phones.h"
#include "common/error.h"

namespace miketalk {
namespace label_parse {

namespace {

struct Token {
  enum Kind { kNumber, kString, kFlag } kind;
  std::string text;
  int line;
};

std::vector<Token> tokenize(const std::string& text, const std::string& source) {
  std::vector<Token> tokens;
  int line = 1;
  size_t i = 0;
  auto isIdent = [](char c) { return (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || c == '_'; };
  while (i < text.size()) {
    char c = text[i];
    if (c == '\n') {
      ++line;
      ++i;
    } else if (c == '"') {
      int start_line = line;
      std::string s;
      ++i;
      for (;;) {
        if (i >= text.size())
          throw Error("the file ends inside a string that starts here; the file is truncated",
                      at(source, start_line));
        if (text[i] == '"') {
          if (i + 1 < text.size() && text[i + 1] == '"') {  // "" is a quote inside a string
            s.push_back('"');
            i += 2;
            continue;
          }
          ++i;
          break;
        }
        if (text[i] == '\n') ++line;
        s.push_back(text[i++]);
      }
      tokens.push_back({Token::kString, s, start_line});
    } else if ((c >= '0' && c <= '9') || c == '-' || c == '.') {
      size_t b = i;
      while (i < text.size() && !std::isspace(static_cast<unsigned char>(text[i]))) ++i;
      tokens.push_back({Token::kNumber, text.substr(b, i - b), line});
    } else if (c == '<') {
      size_t b = i;
      while (i < text.size() && text[i] != '>' && text[i] != '\n') ++i;
      tokens.push_back({Token::kFlag, text.substr(b, i + 1 - b), line});
      ++i;
    } else if (c == '[') {  // "item [1]:": an index, not a value
      while (i < text.size() && text[i] != ']' && text[i] != '\n') ++i;
      ++i;
    } else if (c == '!') {  // comment to the end of the line
      while (i < text.size() && text[i] != '\n') ++i;
    } else if (isIdent(c)) {
      while (i < text.size() && (isIdent(text[i]) || (text[i] >= '0' && text[i] <= '9'))) ++i;
    } else {
      ++i;
    }
  }
  return tokens;
}

class Reader {
 public:
  Reader(std::vector<Token> tokens, const std::string& source)
      : tokens_(std::move(tokens)), source_(source) {}

  const Token& next(const char* what) {
    if (pos_ >= tokens_.size())
      throw Error(std::string("the file ends where ") + what + " should be; the file is truncated",
                  at(source_, tokens_.empty() ? 0 : tokens_.back().line));
    return tokens_[pos_++];
  }
  std::string string(const char* what) {
    const Token& t = next(what);
    if (t.kind != Token::kString)
      throw Error(std::string("expected ") + what + " (a quoted string), found '" + t.text + "'",
                  at(source_, t.line));
    return t.text;
  }
  int64_t time(const char* what) {
    const Token& t = next(what);
    auto v = t.kind == Token::kNumber ? parseDecimalSeconds(t.text) : std::nullopt;
    if (!v)
      throw Error(std::string("expected ") + what + " (non-negative seconds), found '" + t.text + "'",
                  at(source_, t.line));
    return *v;
  }
  int64_t count(const char* what) {
    const Token& t = next(what);
    auto v = t.kind == Token::kNumber ? parseDecimalInteger(t.text) : std::nullopt;
    if (!v || *v > 100000000)
      throw Error(std::string("expected ") + what + " (a count), found '" + t.text + "'",
                  at(source_, t.line));
    return *v;
  }
  bool flag() {
    if (pos_ < tokens_.size() && tokens_[pos_].kind == Token::kFlag)
      return tokens_[pos_++].text == "<exists>";
    return true;  // short files may leave it out
  }
  int line() const { return pos_ > 0 ? tokens_[pos_ - 1].line : 0; }

 private:
  std::vector<Token> tokens_;
  size_t pos_ = 0;
  const std::string& source_;
};

struct Tier {
  std::string name;
  bool intervals = true;
  int line = 0;
  std::vector<RawLabel> labels;
};

std::string lower(std::string s) {
  std::transform(s.begin(), s.end(), s.begin(), [](unsigned char c) { return std::tolower(c); });
  return s;
}

bool allPhones(const Tier& t) {
  if (!t.intervals) return false;
  bool any = false;
  for (const RawLabel& l : t.labels) {
    if (radioPhoneForLabel(l.label).empty()) return false;
    any = any || !l.label.empty();
  }
  return any;
}

}  // namespace

LabelTrack parseTextGrid(const std::string& text, const std::string& source) {
  Reader r(tokenize(text, source), source);
  if (r.string("the file type") != "ooTextFile")
    throw Error("this is not a Praat text file (its first string is not \"ooTextFile\")",
                at(source, r.line()));
  if (r.string("the object class") != "TextGrid")
    throw Error("this Praat file is not a TextGrid (its object class is not \"TextGrid\")",
                at(source, r.line()));
  r.time("the TextGrid's xmin");
  r.time("the TextGrid's xmax");
  std::vector<Tier> tiers;
  if (r.flag()) {
    int64_t n = r.count("the number of tiers");
    for (int64_t k = 0; k < n; ++k) {
      Tier t;
      std::string cls = r.string("a tier class");
      t.line = r.line();
      if (cls != "IntervalTier" && cls != "TextTier")
        throw Error("tier " + std::to_string(k + 1) + " has class \"" + cls +
                        "\"; a TextGrid tier is an \"IntervalTier\" or a \"TextTier\"",
                    at(source, t.line));
      t.intervals = cls == "IntervalTier";
      t.name = r.string("a tier name");
      r.time("a tier's xmin");
      r.time("a tier's xmax");
      int64_t m = r.count("a tier's size");
      for (int64_t j = 0; j < m; ++j) {
        RawLabel l;
        l.start_ns = r.time(t.intervals ? "an interval's xmin" : "a point's time");
        l.end_ns = t.intervals ? r.time("an interval's xmax") : l.start_ns;
        l.label = r.string(t.intervals ? "an interval's text" : "a point's mark");
        l.line = r.line();
        t.labels.push_back(std::move(l));
      }
      tiers.push_back(std::move(t));
    }
  }
  const Tier* phones = nullptr;
  const Tier* words = nullptr;
  for (const Tier& t : tiers) {
    std::string n = lower(t.name);
    if (!t.intervals) continue;
    if (phones == nullptr && (n.find("phone") != std::string::npos || n == "segments" || n == "phonemes"))
      phones = &t;
    if (words == nullptr && n.find("word") != std::string::npos) words = &t;
  }
  if (phones == nullptr) {
    for (const Tier& t : tiers)
      if (allPhones(t)) {
        phones = &t;
        break;
      }
  }
  if (phones == nullptr) {
    std::string names;
    for (const Tier& t : tiers) names += (names.empty() ? "'" : ", '") + t.name + "'";
    throw Error("no phone tier: none of the interval tiers (" +
                    (names.empty() ? std::string("none") : names) +
                    ") is named 'phones' or holds only phone labels; name the phone tier 'phones'",
                source);
  }
  LabelTrack track;
  track.source = source;
  track.format = labelFormatName(LabelFormat::kTextGrid);
  track.phones = finishPhones(phones->labels, source, radioPhoneForLabel, "phone");
  if (words != nullptr) {
    std::vector<RawLabel> w;
    for (const RawLabel& l : words->labels) {
      std::string n = lower(l.label);
      if (n == "sil" || n == "sp" || n == "<sil>" || n == "<eps>") continue;  // aligners' pause words
      w.push_back(l);
    }
    track.words = finishWords(w, source);
  }
  return track;
}

}  // namespace label_parse
}  // namespace miketalk
