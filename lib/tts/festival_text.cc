// SPDX-License-Identifier: LGPL-2.1-or-later
#include "tts/festival_text.h"

#include <glib.h>

#include <cstring>
#include <map>
#include <set>

namespace miketalk {

namespace {

// Festival's token.punctuation and token.prepunctuation (token.scm), and the
// hyphen, which its English rules say nothing for either.
constexpr const char* kPunctuation = "\"'`.,:;!?(){}[]-";
constexpr const char* kPrePunctuation = "\"'`({[";

bool inSet(char c, const char* set) { return c != '\0' && std::strchr(set, c) != nullptr; }

bool allIn(const std::string& s, const char* set) {
  for (char c : s)
    if (!inSet(c, set)) return false;
  return true;
}

bool isAsciiSpace(char c) { return c == ' ' || c == '\t' || c == '\n' || c == '\r'; }

// One character of a word: as written and as Festival gets it.
struct Char {
  std::string original;
  std::string ascii;  // empty when it has no ASCII spelling
};

std::string asciiOf(gunichar c, const char* utf8, size_t len) {
  std::string one(utf8, len);
  gchar* t = g_str_to_ascii(one.c_str(), "C");
  std::string out = t ? t : "";
  g_free(t);
  // GLib writes '?' for a character it cannot spell.
  if (c != '?' && out.find('?') != std::string::npos) return "";
  std::string printable;
  for (char ch : out)
    if (static_cast<unsigned char>(ch) >= 0x20 && static_cast<unsigned char>(ch) < 0x7f)
      printable.push_back(ch);
  return printable;
}

std::string codepoint(gunichar c) {
  char buf[16];
  g_snprintf(buf, sizeof buf, "U+%04X", c);
  return buf;
}

// Festival's name of a token: without leading prepunctuation and trailing
// punctuation. Applied to the characters so the original is cut alike.
void stripPunctuation(const std::vector<Char>& chars, std::string* ascii, std::string* original) {
  size_t begin = 0, end = chars.size();
  while (begin < end && !chars[begin].ascii.empty() && allIn(chars[begin].ascii, kPrePunctuation)) ++begin;
  while (end > begin && !chars[end - 1].ascii.empty() && allIn(chars[end - 1].ascii, kPunctuation)) --end;
  ascii->clear();
  original->clear();
  for (size_t i = begin; i < end; ++i) {
    *ascii += chars[i].ascii;
    *original += chars[i].original;
  }
}

}  // namespace

FestivalText festivalText(const std::string& text) {
  FestivalText out;
  std::vector<gunichar> unsayable;             // in order of first appearance
  std::map<std::string, std::string> spelled;  // Festival name -> original
  std::set<std::string> ambiguous;
  std::set<std::string> plain;  // names of words written in ASCII already
  bool have_word = false;       // a word was kept before (a punctuation word can join it)
  std::string pending_space;    // white space after the last kept word, not written yet

  const char* p = text.c_str();
  const char* end = p + text.size();
  while (p < end) {
    // White space: ASCII kept as it is (two newlines end an utterance),
    // Unicode spaces as a space.
    gunichar c = g_utf8_get_char(p);
    const char* next = g_utf8_next_char(p);
    if (isAsciiSpace(*p) || g_unichar_isspace(c) || g_unichar_type(c) == G_UNICODE_SPACE_SEPARATOR) {
      pending_space += isAsciiSpace(*p) ? *p : ' ';
      p = next;
      continue;
    }
    // A word: up to the next white space.
    std::vector<Char> chars;
    size_t length = 0;
    const char* word_start = p;
    while (p < end) {
      gunichar wc = g_utf8_get_char(p);
      const char* wnext = g_utf8_next_char(p);
      if (isAsciiSpace(*p) || g_unichar_isspace(wc) || g_unichar_type(wc) == G_UNICODE_SPACE_SEPARATOR) break;
      Char ch;
      ch.original.assign(p, static_cast<size_t>(wnext - p));
      if (wc < 0x80) {
        ch.ascii = ch.original;
      } else {
        ch.ascii = asciiOf(wc, p, static_cast<size_t>(wnext - p));
        if (ch.ascii.empty()) {
          bool seen = false;
          for (gunichar u : unsayable) seen = seen || u == wc;
          if (!seen) unsayable.push_back(wc);
        }
      }
      chars.push_back(std::move(ch));
      ++length;
      p = wnext;
    }
    std::string ascii;
    for (const Char& ch : chars) ascii += ch.ascii;
    if (length > kMaxWordChars) {
      std::string head(word_start,
                       static_cast<size_t>(g_utf8_offset_to_pointer(word_start, 20) - word_start));
      out.warnings.push_back("A word of " + std::to_string(length) + " characters (\"" + head +
                             "...\") was left out: Festival speaks words of up to " +
                             std::to_string(kMaxWordChars) +
                             " characters. Put spaces in it to have it spoken.");
      continue;
    }
    if (ascii.empty()) continue;  // nothing Festival can say
    if (allIn(ascii, kPunctuation)) {
      // Says nothing alone: it goes with the word before (keeping the
      // utterance break a full stop gives), or nowhere.
      if (have_word) out.text += ascii;
      continue;
    }
    out.text += pending_space;
    pending_space.clear();
    out.text += ascii;
    have_word = true;

    std::string name, original;
    stripPunctuation(chars, &name, &original);
    if (name.empty()) continue;
    if (name == original) {
      plain.insert(name);
      continue;
    }
    auto it = spelled.find(name);
    if (it == spelled.end())
      spelled.emplace(name, original);
    else if (it->second != original)
      ambiguous.insert(name);
  }
  out.text += pending_space;

  for (const auto& entry : spelled)
    if (!ambiguous.count(entry.first) && !plain.count(entry.first)) out.spellings.push_back(entry);
  if (!unsayable.empty()) {
    std::string list;
    for (size_t i = 0; i < unsayable.size() && i < 8; ++i) {
      char utf8[8] = {0};
      g_unichar_to_utf8(unsayable[i], utf8);
      list += (list.empty() ? "" : ", ") + std::string(utf8) + " (" + codepoint(unsayable[i]) + ")";
    }
    if (unsayable.size() > 8) list += " and " + std::to_string(unsayable.size() - 8) + " more";
    out.warnings.push_back("Festival cannot say " + list + "; left out of the speech.");
  }
  return out;
}

}  // namespace miketalk
